"""Fleet-scale planning by decomposition: split the goals among the robots, plan each robot's
part with the real planner, merge the plans and validate the merge against the whole problem.

A temporal planner's search grows with the fleet (the default portfolio plans 16 warehouse
robots in 2.5 s and no 32); a robot's own part of a warehouse mission is tiny. So:

1. **Split** (``find_split``): the goal must be a conjunction of atoms; each atom needs one robot
   (the domain's robot type, read through pddl/vocabulary.py). An atom naming one robot is
   pinned to it; atoms sharing an object that is neither a robot nor a waypoint (an item to
   carry) form one group; an atom naming a door, two robots, no place at all, or a place no
   robot can reach over the initial connections (it needs a door opened) is *coupled*: the
   coupled atoms are planned together, by the robots nearest to them (the central door
   subproblem: the doors, the places behind them and the places their facts and goals name).
   Robots are otherwise independent: the other robots' parts hold no door, so nobody else opens
   or closes one.
2. **Allocate** (``allocate``): list scheduling on estimated finish times: the robot that is
   free earliest takes the group nearest to it, the estimate being the drive's duration in the
   problem (its distance function values) over the initial connections; then groups move from
   the robot that finishes last while that shortens the estimated makespan.
3. **Plan** (``plan_decomposed``): each robot's (or the coupled group's) subproblem, its own
   objects and the initial facts among them, its goals, is written and planned by the caller's
   ``plan_group`` (planning/planner.py passes its validated planner runs), at most ``workers``
   at a time. The plans all start at 0, so the merge is their union by start time; the merge is
   validated against the whole problem with the project's validator (pddl/validate.py). An
   interaction no split foresaw (a shared resource of the user's domain) makes it invalid: then
   the caller plans the whole problem with the portfolio, and says why.

Pure: no ROS; the clock and the planner come from the caller.
"""
from __future__ import annotations

import heapq
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from itertools import product
from typing import Callable, Dict, FrozenSet, Iterable, List, Mapping, Optional, Sequence, Set, Tuple, Union

from rosplan_multirobot.pddl import Domain, PddlError, PlanStep, Problem, State, validate_plan
from rosplan_multirobot.pddl.model import And, Atom, Condition, UndefinedFluent
from rosplan_multirobot.pddl.parser import parse_problem
from rosplan_multirobot.pddl.state import AtomKey, number_text
from rosplan_multirobot.pddl.vocabulary import Vocabulary, VocabularyError, resolve
from rosplan_multirobot.pddl.writer import write_problem

DECOMPOSE = "decompose"            # the planner name (~planner_command decompose)
# Kairos's first plan of a one-robot part takes 30 ms; LPG's first plan is the second try.
GROUP_TEMPLATES = ("kairos_first", "lpg_first")
# One planner process per core of the 2-core machines the project runs on.
WORKERS = 2
UNREACHABLE = float("inf")


@dataclass(frozen=True)
class GoalGroup:
    """Goal atoms one robot achieves: ``places`` are the waypoints it must reach (in the order
    the estimate drives them), ``robot`` the robot they name ('' when any robot may)."""
    goals: Tuple[AtomKey, ...]
    places: Tuple[str, ...]
    objects: FrozenSet[str] = frozenset()       # items: neither robots nor waypoints
    robot: str = ""


@dataclass(frozen=True)
class Split:
    """How a problem's goals split among its robots."""
    vocabulary: Vocabulary
    robots: Tuple[str, ...]
    start: Mapping[str, str]                    # robot -> its initial waypoint
    groups: Tuple[GoalGroup, ...]               # one robot each
    coupled: Tuple[AtomKey, ...] = ()           # planned together (doors, unreachable places)
    coupled_places: Tuple[str, ...] = ()        # where the coupled goals' work is
    graph: Mapping[str, Set[str]] = field(default_factory=dict)   # the initial connections
    reachable: FrozenSet[str] = frozenset()     # what the robots reach over them


@dataclass(frozen=True)
class Allocation:
    """Groups per robot, the robots of the coupled part, and the estimated makespan."""
    per_robot: Mapping[str, Tuple[GoalGroup, ...]]
    coupled_robots: Tuple[str, ...]
    estimate: float
    coupled_groups: Tuple[GoalGroup, ...] = ()   # planned by the coupled part besides its goals


@dataclass(frozen=True)
class Subproblem:
    name: str
    robots: Tuple[str, ...]
    goals: Tuple[AtomKey, ...]
    text: str


@dataclass
class GroupPlan:
    """What planning one subproblem gave: a plan valid for it, or why none."""
    ok: bool
    steps: List[PlanStep] = field(default_factory=list)
    reason: str = ""
    command: str = ""
    epsilon: float = 0.001                      # the separation its plan was validated with


@dataclass
class Decomposition:
    """The outcome of plan_decomposed: a merged plan valid for the whole problem (ok), or why
    decomposition gave none (``reason``; the caller then plans the whole problem)."""
    ok: bool
    reason: str = ""
    steps: List[PlanStep] = field(default_factory=list)
    groups: int = 0
    robots: int = 0
    coupled_robots: int = 0
    estimate: float = 0.0
    commands: Mapping[str, int] = field(default_factory=dict)   # template -> groups it planned

    @property
    def summary(self) -> str:
        """One line on the path that produced (or did not produce) the plan."""
        if not self.groups:
            return "not decomposed: %s" % self.reason
        used = ", ".join("%s %d" % (c, n) for c, n in sorted(self.commands.items()))
        text = "decomposed: %d groups for %d robots%s, planned by %s" % (
            self.groups, self.robots,
            " (one coupled group of %d robot%s)" % (self.coupled_robots,
                                                     "" if self.coupled_robots == 1 else "s")
            if self.coupled_robots
            else "", used or "no planner")
        return text if self.ok else text + "; merged plan refused: %s" % self.reason


# ---------------------------------------------------------------- 1. split detection
def _starts(problem: Problem, vocab: Vocabulary, robots: Sequence[str]) -> Union[Dict[str, str], str]:
    """robot -> its one initial place, or why a robot has none or two."""
    start: Dict[str, str] = {}
    for fact in problem.init.facts:
        if fact[0] == vocab.at and len(fact) == 3 and fact[1] in robots:
            if fact[1] in start:
                return "robot %s is at two places initially" % fact[1]
            start[fact[1]] = fact[2]
    missing = [r for r in robots if r not in start]
    if missing:
        return "robot(s) %s have no initial %s" % (", ".join(missing), vocab.at)
    return start


def find_split(domain: Domain, problem: Problem) -> Tuple[Optional[Split], str]:
    """(the split, '') or (None, why the problem does not split)."""
    robot_types = _robot_types(domain, problem)
    if not robot_types:
        return None, "no object of a robot type the domain's drive moves"
    try:
        vocab = resolve(domain, robot_types=robot_types, doors=False)
    except VocabularyError as error:
        return None, "the domain's drive is not known (%s)" % error
    robots = tuple(sorted(o for o, t in problem.objects.items()
                          if domain.is_subtype(t, vocab.robot_type)))
    if len(robots) < 2:
        return None, "fewer than two robots"
    atoms = _goal_atoms(problem.goal)
    if atoms is None:
        return None, "the goal is not a conjunction of atoms"
    waypoint = vocab.waypoint_type
    start = _starts(problem, vocab, robots)
    if isinstance(start, str):
        return None, start
    graph = _connections(problem, vocab)
    reachable = _reachable(graph, start.values())
    # a goal that holds already is left alone, unless it names a robot (its robot must be back
    # there at the end, whatever else it is given) or a door (the coupled part may open it)
    pending = [a for a in atoms if a not in problem.init.facts
               or any(_kind(domain, problem, vocab, arg, robots, waypoint) in ("robot", "door")
                      for arg in a[1:])]
    coupled: List[AtomKey] = []
    pinned: Dict[str, List[AtomKey]] = {}
    loose: List[AtomKey] = []
    reach: Dict[str, Set[str]] = {}
    for atom in pending:
        kinds = [_kind(domain, problem, vocab, arg, robots, waypoint) for arg in atom[1:]]
        named_robots = {arg for arg, k in zip(atom[1:], kinds, strict=True) if k == "robot"}
        places = [arg for arg, k in zip(atom[1:], kinds, strict=True) if k == "place"]
        if ("door" in kinds or len(named_robots) > 1 or (not places and not named_robots)
                or any(p not in reachable for p in places)):
            coupled.append(atom)
        elif named_robots:
            robot = next(iter(named_robots))
            if robot not in reach:
                reach[robot] = _reachable(graph, [start[robot]])
            if any(p not in reach[robot] for p in places):
                coupled.append(atom)
            else:
                pinned.setdefault(robot, []).append(atom)
        else:
            loose.append(atom)
    if not pinned and not loose:
        return None, "every goal is coupled (doors, two robots or unreachable places)"
    things = _thing_facts(domain, problem, vocab, robots)
    groups = [GoalGroup(tuple(goals), _places(goals, robots, problem, domain, vocab, things),
                        robot=robot)
              for robot, goals in sorted(pinned.items())]
    groups += _item_groups(loose, domain, problem, vocab, robots, things)
    work = [p for atom in coupled
            for p in _work_places(atom, problem, domain, vocab, robots, things)]
    if any(p not in reachable for atom in coupled for p in atom[1:]
           if _kind(domain, problem, vocab, p, robots, waypoint) == "place"):
        # a place behind a door: the work starts where a door is opened
        work += [p for thing, facts in sorted(things.items())
                 if _kind(domain, problem, vocab, thing, robots, waypoint) == "door"
                 for fact in facts for p in fact[1:] if p in reachable]
    coupled_places = tuple(dict.fromkeys(p for p in work if p in reachable))
    return Split(vocab, robots, start, tuple(groups), tuple(coupled), coupled_places, graph,
                 frozenset(reachable)), ""


def _robot_types(domain: Domain, problem: Problem) -> Tuple[str, ...]:
    """The declared types of the problem's objects that some operator moves (delete (P ?r ?a),
    add (P ?r ?b)): the robots' types, whatever the user's domain calls them."""
    # in an untyped domain every object is an `object`: robots cannot be told from the rest
    types = sorted(set(problem.objects.values()) - {"object"})
    found = []
    for t in types:
        try:
            resolve(domain, robot_types=(t,), doors=False)
        except VocabularyError:
            continue
        found.append(t)
    return tuple(found)


def _goal_atoms(goal: Condition) -> Optional[List[AtomKey]]:
    if isinstance(goal, Atom):
        return [goal.atom]
    if isinstance(goal, And):
        out: List[AtomKey] = []
        for part in goal.parts:
            inner = _goal_atoms(part)
            if inner is None:
                return None
            out.extend(inner)
        return out
    return None


def _kind(domain: Domain, problem: Problem, vocab: Vocabulary, name: str,
          robots: Sequence[str], waypoint: str) -> str:
    if name in robots:
        return "robot"
    kind = problem.objects.get(name, domain.constants.get(name))
    if kind is not None and domain.is_subtype(kind, waypoint):
        return "place"
    if kind is not None and vocab.door_type in domain.types and domain.is_subtype(kind, vocab.door_type):
        return "door"
    return "item"


def _connections(problem: Problem, vocab: Vocabulary) -> Dict[str, Set[str]]:
    graph: Dict[str, Set[str]] = {}
    connected = vocab.connected
    for fact in problem.init.facts:
        if fact[0] == connected and len(fact) == 3:
            if fact[1] in graph:
                graph[fact[1]].add(fact[2])
            else:
                graph[fact[1]] = {fact[2]}
    return graph


def _reachable(graph: Mapping[str, Set[str]], sources: Iterable[str]) -> Set[str]:
    seen = set(sources)
    todo = list(seen)
    while todo:
        for nxt in graph.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def _thing_facts(domain: Domain, problem: Problem, vocab: Vocabulary,
                 robots: Sequence[str]) -> Dict[str, List[AtomKey]]:
    """The initial facts naming each item or door (one pass over the state), sorted."""
    things = {o for o in problem.objects
              if _kind(domain, problem, vocab, o, robots, vocab.waypoint_type) in ("item", "door")}
    out: Dict[str, List[AtomKey]] = {}
    if things:
        for fact in problem.init.facts:
            for arg in set(fact[1:]) & things:
                out.setdefault(arg, []).append(fact)
    return {thing: sorted(facts) for thing, facts in out.items()}


def _places(goals: Sequence[AtomKey], robots: Sequence[str], problem: Problem, domain: Domain,
            vocab: Vocabulary, things: Mapping[str, List[AtomKey]]) -> Tuple[str, ...]:
    return tuple(dict.fromkeys(p for atom in goals
                               for p in _work_places(atom, problem, domain, vocab, robots, things)))


def _work_places(atom: AtomKey, problem: Problem, domain: Domain, vocab: Vocabulary,
                 robots: Sequence[str], things: Mapping[str, List[AtomKey]]) -> List[str]:
    """Where a robot works for the atom: where its items (or doors) are in the initial state,
    then the places the atom names."""
    places: List[str] = []
    for arg in dict.fromkeys(atom[1:]):
        for fact in things.get(arg, ()):
            places += [p for p in fact[1:] if _kind(domain, problem, vocab, p, robots,
                                                    vocab.waypoint_type) == "place"]
    places += [arg for arg in atom[1:]
               if _kind(domain, problem, vocab, arg, robots, vocab.waypoint_type) == "place"]
    return list(dict.fromkeys(places))


def _item_groups(atoms: Sequence[AtomKey], domain: Domain, problem: Problem, vocab: Vocabulary,
                 robots: Sequence[str], things: Mapping[str, List[AtomKey]]) -> List[GoalGroup]:
    """One group per set of atoms that share an item (a union of atoms over their items); an
    atom without items is a group of its own."""
    parent = list(range(len(atoms)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    owner: Dict[str, int] = {}
    items: List[Set[str]] = []
    for index, atom in enumerate(atoms):
        mine = {a for a in atom[1:] if _kind(domain, problem, vocab, a, robots,
                                             vocab.waypoint_type) == "item"}
        items.append(mine)
        for item in mine:
            if item in owner:
                parent[root(index)] = root(owner[item])
            else:
                owner[item] = index
    members: Dict[int, List[int]] = {}
    for index in range(len(atoms)):
        members.setdefault(root(index), []).append(index)
    groups = []
    for indices in members.values():
        goals = [atoms[i] for i in indices]
        groups.append(GoalGroup(tuple(goals), _places(goals, robots, problem, domain, vocab,
                                                      things),
                                frozenset(set().union(*(items[i] for i in indices)))))
    return groups


# ---------------------------------------------------------------- 2. allocation
class Travel:
    """Estimated drive times between waypoints: the drive's duration in the problem (its
    distance values) over a direct connection, else the quickest chain of connections."""

    def __init__(self, domain: Domain, problem: Problem, vocab: Vocabulary,
                 graph: Optional[Mapping[str, Set[str]]] = None) -> None:
        self.problem = problem
        self.vocab = vocab
        self.graph = graph if graph is not None else _connections(problem, vocab)
        action = domain.actions[vocab.drive]
        self.expressions = [expr for op, expr in action.duration_constraints if op in ("=", ">=")]
        self.names = {p.lstrip("?") for p, _t in action.parameters}
        self.cache: Dict[Tuple[str, str], float] = {}
        self.chains: Dict[str, Dict[str, Tuple[float, str]]] = {}

    def leg(self, a: str, b: str) -> float:
        """One drive from a to b (UNREACHABLE without a direct connection)."""
        key = (a, b)
        known = self.cache.get(key)
        if known is not None:
            return known
        if a == b:
            return 0.0
        if b not in self.graph.get(a, ()):
            self.cache[key] = UNREACHABLE
            return UNREACHABLE
        binding = {"?" + self.vocab.from_key: a, "?" + self.vocab.to_key: b}
        value = 0.0
        for expr in self.expressions:
            try:
                value = max(value, expr.ground(binding).value(self.problem.init))
            except UndefinedFluent:
                continue            # a robot-dependent or unknown duration: no estimate
        self.cache[key] = value if value > 0 else 1.0
        return self.cache[key]

    def distance(self, a: str, b: str) -> float:
        """The problem's distance value from a to b (0 without one: only a tie-break)."""
        if not self.vocab.distance or a == b:
            return 0.0
        return self.problem.init.fluents.get((self.vocab.distance, a, b), 0.0)

    def time(self, a: str, b: str) -> float:
        if a == b:
            return 0.0
        direct = self.leg(a, b)
        if direct < UNREACHABLE:
            return direct
        return self._chain(a).get(b, (UNREACHABLE, ""))[0]

    def path(self, a: str, b: str) -> List[str]:
        """The waypoints strictly between a and b on the quickest chain ([] when direct)."""
        if a == b or self.leg(a, b) < UNREACHABLE:
            return []
        chain = self._chain(a)
        if b not in chain:
            return []
        out = []
        node = chain[b][1]
        while node and node != a:
            out.append(node)
            node = chain[node][1]
        return list(reversed(out))

    def _chain(self, a: str) -> Dict[str, Tuple[float, str]]:
        """Dijkstra from a: waypoint -> (time, previous waypoint)."""
        if a in self.chains:
            return self.chains[a]
        best: Dict[str, Tuple[float, str]] = {a: (0.0, "")}
        heap = [(0.0, a)]
        done: Set[str] = set()
        while heap:
            t, node = heapq.heappop(heap)
            if node in done:
                continue
            done.add(node)
            for nxt in self.graph.get(node, ()):
                cost = t + self.leg(node, nxt)
                if cost < best.get(nxt, (UNREACHABLE, ""))[0]:
                    best[nxt] = (cost, node)
                    heapq.heappush(heap, (cost, nxt))
        self.chains[a] = best
        return best


def _route_time(travel: Travel, position: str, places: Sequence[str]) -> Tuple[float, str]:
    """(time to drive through places in order from position, where it ends)."""
    total = 0.0
    for place in places:
        total += travel.time(position, place)
        position = place
    return total, position


def allocate(split: Split, travel: Travel) -> Allocation:
    """Groups to robots, minimising the estimated makespan (module docstring, step 2)."""
    coupled_robots: List[str] = []
    for place in split.coupled_places:
        if len(coupled_robots) >= len(split.coupled):
            break                                  # one robot per coupled goal at most
        nearest = min((r for r in split.robots if r not in coupled_robots),
                      key=lambda r: (travel.time(split.start[r], place),
                                     travel.distance(split.start[r], place), r), default="")
        if nearest and travel.time(split.start[nearest], place) < UNREACHABLE:
            coupled_robots.append(nearest)
    if split.coupled and not coupled_robots:
        coupled_robots.append(split.robots[0])
    free = [r for r in split.robots if r not in coupled_robots]
    per_robot: Dict[str, List[GoalGroup]] = {r: [] for r in free}
    finish = {r: 0.0 for r in free}
    position = {r: split.start[r] for r in free}
    coupled_groups: List[GoalGroup] = []
    loose: List[GoalGroup] = []
    for group in split.groups:
        if group.robot in coupled_robots:
            coupled_groups.append(group)          # pinned to a robot of the coupled part
        elif group.robot:
            took, position[group.robot] = _route_time(travel, position[group.robot], group.places)
            per_robot[group.robot].append(group)
            finish[group.robot] += took
        else:
            loose.append(group)
    order = {r: i for i, r in enumerate(split.robots)}
    heap = [(finish[r], order[r], r) for r in free]
    heapq.heapify(heap)
    # a group's own route (after its first place) does not depend on the robot
    inner = {id(g): _route_cost(travel, g.places[0], g.places[1:]) if g.places else (0.0, 0.0)
             for g in loose}
    while loose and heap:
        ends, _i, robot = heapq.heappop(heap)
        here = position[robot]
        # the quickest group for the robot free first; equal times go to the shortest distance
        took, _metres, k = min(
            (travel.time(here, g.places[0]) + inner[id(g)][0] if g.places else 0.0,
             travel.distance(here, g.places[0]) + inner[id(g)][1] if g.places else 0.0, k)
            for k, g in enumerate(loose))
        if took >= UNREACHABLE:
            continue                               # this robot reaches none of what is left
        group = loose.pop(k)
        per_robot[robot].append(group)
        _took, position[robot] = _route_time(travel, position[robot], group.places)
        finish[robot] = ends + took
        heapq.heappush(heap, (finish[robot], order[robot], robot))
    if loose and not coupled_robots:
        # no free robot reaches them: the first robot plans them with its own, together
        coupled_robots.append(split.robots[0])
        coupled_groups += per_robot.pop(split.robots[0])
        finish.pop(split.robots[0])
    coupled_groups += loose
    _balance(split, travel, per_robot, finish)
    return Allocation({r: tuple(g) for r, g in per_robot.items() if g and r not in coupled_robots},
                      tuple(coupled_robots), max(finish.values(), default=0.0),
                      tuple(coupled_groups))


def _route_cost(travel: Travel, position: str, places: Sequence[str]) -> Tuple[float, float]:
    """(drive time, distance) through places in order from position."""
    total, metres = 0.0, 0.0
    for place in places:
        total += travel.time(position, place)
        metres += travel.distance(position, place)
        position = place
    return total, metres


def _balance(split: Split, travel: Travel, per_robot: Dict[str, List[GoalGroup]],
             finish: Dict[str, float]) -> None:
    """Move a loose group from the robot that finishes last to the robot it finishes earliest
    on, as long as that shortens the estimated makespan (a group moved goes last)."""
    for _round in range(sum(len(g) for g in per_robot.values())):
        if not finish:
            return
        worst = max(finish, key=lambda r: (finish[r], r))
        movable = [g for g in per_robot[worst] if not g.robot]
        if not movable:
            return
        best: Optional[Tuple[float, str, GoalGroup]] = None
        for group in movable:
            for robot in per_robot:
                if robot == worst:
                    continue
                ends = _robot_time(split, travel, robot, per_robot[robot] + [group])
                if best is None or ends < best[0]:
                    best = (ends, robot, group)
        if best is None:
            return
        ends, robot, group = best
        remaining = [g for g in per_robot[worst] if g is not group]
        worst_after = _robot_time(split, travel, worst, remaining)
        if max(ends, worst_after) >= finish[worst] - 1e-9:
            return
        per_robot[worst] = remaining
        per_robot[robot].append(group)
        finish[worst], finish[robot] = worst_after, ends


def _robot_time(split: Split, travel: Travel, robot: str, groups: Sequence[GoalGroup]) -> float:
    return _route_time(travel, split.start[robot], [p for g in groups for p in g.places])[0]


# ---------------------------------------------------------------- 3. subproblems
def subproblems(domain: Domain, problem: Problem, split: Split, allocation: Allocation,
                travel: Travel) -> List[Subproblem]:
    """One subproblem per robot with groups, and one for the coupled part (if any)."""
    out: List[Subproblem] = []
    robots = set(split.robots)
    index = _FactIndex(domain, problem)
    for robot, groups in sorted(allocation.per_robot.items(), key=lambda kv: split.robots.index(kv[0])):
        places = [split.start[robot]] + [p for g in groups for p in g.places]
        keep = {robot} | set(places)
        for a, b in zip(places, places[1:], strict=False):
            keep |= set(travel.path(a, b))
        for group in groups:
            keep |= _with_item_places(group.objects, problem, robots)
        goals = tuple(a for g in groups for a in g.goals)
        out.append(_subproblem(domain, problem, index, "%s_%s" % (problem.name, robot), (robot,),
                               keep, goals))
    if allocation.coupled_robots:
        team = tuple(r for r in split.robots if r in allocation.coupled_robots)
        goals = split.coupled + tuple(a for g in allocation.coupled_groups for a in g.goals)
        keep = _coupled_objects(domain, problem, split, allocation, travel, team, goals)
        out.append(_subproblem(domain, problem, index, "%s_coupled" % problem.name, team, keep,
                               goals))
    return out


# Over this many places the coupled part keeps every object (the paths between each pair of
# places would be as many as the whole problem's connections).
MAX_COUPLED_PLACES = 40


def _coupled_objects(domain: Domain, problem: Problem, split: Split, allocation: Allocation,
                     travel: Travel, team: Sequence[str], goals: Sequence[AtomKey]) -> Set[str]:
    """What the coupled part plans with: its robots and their starts, every door and the places
    its facts name, every place behind a door (not reachable initially), the places and items
    of its goals, and the waypoints on the quickest initial chains between all of those; every
    object but the other robots when that is too many places."""
    vocab = split.vocabulary
    robots = set(split.robots)
    everything = {o for o in problem.objects if o not in robots or o in team}

    def kind(name: str) -> str:
        return _kind(domain, problem, vocab, name, split.robots, vocab.waypoint_type)

    doors = {o for o in problem.objects if kind(o) == "door"}
    behind = {o for o in problem.objects if kind(o) == "place" and o not in split.reachable}
    door_places = {a for fact in problem.init.facts if doors.intersection(fact[1:])
                   for a in fact[1:] if kind(a) == "place"}
    goal_places = {a for atom in goals for a in atom[1:] if kind(a) == "place"}
    items = {a for atom in goals for a in atom[1:] if kind(a) == "item"}
    items |= {o for g in allocation.coupled_groups for o in g.objects}
    places = sorted((door_places | goal_places | {split.start[r] for r in team}
                     | set(_with_item_places(items, problem, robots))) & split.reachable)
    if len(places) > MAX_COUPLED_PLACES:
        return everything
    keep = set(team) | doors | behind | set(places) | _with_item_places(items, problem, robots)
    for a in places:
        for b in places:
            keep.update(travel.path(a, b))
    return keep & everything


def _with_item_places(items: Iterable[str], problem: Problem, robots: Set[str]) -> Set[str]:
    """The items and the objects their initial facts name (where they lie), robots aside."""
    items = set(items)
    keep: Set[str] = set(items)
    if items:
        for fact in problem.init.facts:
            if items.intersection(fact[1:]):
                keep |= {a for a in fact[1:] if a in problem.objects and a not in robots}
    return keep


class _FactIndex:
    """The initial facts and fluents among a set of objects. A robot's part has a handful of
    objects: its facts are looked up by every argument tuple of each predicate (a few hundred
    lookups), not found by a scan of the whole state (90,000 connections at 100 robots); a
    predicate with too many tuples over a larger part (the coupled one) is read from an index of
    the state by first argument, built once."""

    def __init__(self, domain: Domain, problem: Problem) -> None:
        self.problem = problem
        self.predicates = [(name, len(sig)) for name, sig in domain.predicates.items()]
        self.functions = [(name, len(sig)) for name, sig in domain.functions.items()]
        self.constants = set(domain.constants)
        self.by_first: Optional[Dict[Tuple[str, str], List[AtomKey]]] = None

    def _first(self, name: str, argument: str) -> List[AtomKey]:
        if self.by_first is None:
            self.by_first = {}
            init = self.problem.init
            for key in list(init.facts) + list(init.fluents):
                if len(key) > 1:
                    self.by_first.setdefault((key[0], key[1]), []).append(key)
        return self.by_first.get((name, argument), [])

    def within(self, names: Set[str]) -> Tuple[Set[AtomKey], Set[AtomKey]]:
        """(facts, fluent keys) whose arguments are all among names and the constants."""
        allowed = names | self.constants
        ordered = sorted(allowed)
        init = self.problem.init
        found: List[Set[AtomKey]] = []
        for signatures, table in ((self.predicates, init.facts), (self.functions, init.fluents)):
            keys: Set[AtomKey] = set()
            for name, arity in signatures:
                if len(ordered) ** arity <= ENUMERATED_TUPLES:
                    keys.update(key for key in ((name,) + args
                                                for args in product(ordered, repeat=arity))
                                if key in table)
                else:
                    keys.update(key for first in ordered for key in self._first(name, first)
                                if key in table and all(a in allowed for a in key[2:]))
            found.append(keys)
        return found[0], found[1]


# A predicate whose argument tuples over a part's objects are more than this many is read from
# the index by first argument instead of looked up tuple by tuple.
ENUMERATED_TUPLES = 20000


def _subproblem(domain: Domain, problem: Problem, index: _FactIndex, name: str,
                robots: Tuple[str, ...], keep: Set[str], goals: Tuple[AtomKey, ...]) -> Subproblem:
    objects = {o: problem.objects[o] for o in keep if o in problem.objects}
    facts, fluent_keys = index.within(set(objects))
    fluents = {k: problem.init.fluents[k] for k in fluent_keys}
    metric = (problem.metric[0].value, problem.metric[1]) if problem.metric else None
    text = write_problem(domain, _pddl_name(name), objects, State(facts, fluents), list(goals),
                         metric=metric)
    return Subproblem(name, robots, goals, text)


def _pddl_name(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


# ---------------------------------------------------------------- 4. merge and validate
def merge_steps(plans: Sequence[Sequence[PlanStep]]) -> List[PlanStep]:
    """The plans run side by side from time 0: their steps by start time (ties: plan order)."""
    indexed = [(step.start, p, i, step) for p, plan in enumerate(plans)
               for i, step in enumerate(plan)]
    return [step for *_key, step in sorted(indexed, key=lambda item: item[:3])]


def plan_text(steps: Sequence[PlanStep], header: str = "") -> str:
    """The merged plan in the POPF dialect the plan readers and the dispatcher take."""
    lines = ["; %s" % header] if header else []
    lines += ["%s: (%s) [%s]" % (number_text(round(s.start, 6)), " ".join((s.name,) + s.args),
                                 number_text(round(s.duration, 6))) for s in steps]
    return "\n".join(lines) + "\n"


# (the part, its parsed problem, its file, the plan file name to use) -> its plan
PlanGroup = Callable[[Subproblem, Problem, str, str], GroupPlan]


def plan_decomposed(domain: Domain, problem: Problem, plan_group: PlanGroup, work_dir: str,
                    workers: int = WORKERS, epsilon: Optional[float] = None) -> Decomposition:
    """Split, allocate, plan each part with ``plan_group`` (in ``workers`` threads, each waiting
    on its planner), merge and validate (module docstring). ``work_dir`` receives the
    subproblem files. Never raises on a problem that does not split: ``ok`` False says why."""
    split, why = find_split(domain, problem)
    if split is None:
        return Decomposition(False, why)
    travel = Travel(domain, problem, split.vocabulary, split.graph)
    allocation = allocate(split, travel)
    parts = subproblems(domain, problem, split, allocation, travel)
    if len(parts) < 2:
        return Decomposition(False, "the goals fall to one group: nothing to decompose")
    parsed: List[Tuple[Subproblem, Problem, str]] = []
    for index, part in enumerate(parts):
        path = os.path.join(work_dir, "subproblem_%d.pddl" % index)
        with open(path, "w") as stream:
            stream.write(part.text)
        try:
            parsed.append((part, parse_problem(part.text, domain, path), path))
        except PddlError as error:
            return Decomposition(False, "subproblem %s does not parse: %s" % (part.name, error))
    with ThreadPoolExecutor(max_workers=max(1, min(workers, len(parsed)))) as pool:
        plans = list(pool.map(lambda item: plan_group(item[1][0], item[1][1], item[1][2],
                                                      "subplan_%d.txt" % item[0]),
                              enumerate(parsed)))
    outcome = Decomposition(False, groups=len(parts), robots=len(split.robots),
                            coupled_robots=len(allocation.coupled_robots),
                            estimate=allocation.estimate)
    commands: Dict[str, int] = {}
    for part, plan in zip(parts, plans, strict=True):
        if not plan.ok:
            outcome.reason = "no plan for %s (robots %s): %s" % (part.name, ", ".join(part.robots),
                                                                  plan.reason)
            return outcome
        commands[plan.command] = commands.get(plan.command, 0) + 1
    outcome.commands = commands
    steps = merge_steps([plan.steps for plan in plans])
    separation = epsilon if epsilon is not None else min(plan.epsilon for plan in plans)
    verdict = validate_plan(domain, problem, steps, epsilon=separation)
    if not verdict.ok:
        outcome.reason = "invalid for the whole problem: %s" % verdict.reason
        return outcome
    outcome.ok, outcome.steps = True, steps
    return outcome
