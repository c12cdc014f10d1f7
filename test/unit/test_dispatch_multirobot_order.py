"""The multirobot mode's order (issue 32): a robot's next action goes in the step that handles its
predecessor's success, whatever robots listed before it still do, and never ahead of an
action the plan graph orders before it."""
import os

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.dispatch import SUCCEEDED, ManualClock, PlanDispatcher, StateKnowledge, make_items
from rosplan_multirobot.pddl import PlanStep, ground_action, load_domain, parse_problem
from rosplan_multirobot.planning.graph import build_plan_graph

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOMAIN = load_domain(os.path.join(ROOT, "domains", "doors", "domain.pddl"))

# two robots, each from its bay to its station and back (the fleet-live bench's mission)
FLEET = """(define (problem two_lanes) (:domain turtlebot_doors)
  (:objects r1 r2 - robot b1 b2 s1 s2 - waypoint)
  (:init (robot_at r1 b1) (robot_at r2 b2)
         (connected b1 s1) (connected s1 b1) (connected b2 s2) (connected s2 b2))
  (:goal (and (visited s1) (visited s2) (robot_at r1 b1) (robot_at r2 b2))))"""
FLEET_PLAN = [PlanStep(0.0, "goto_waypoint", ("r1", "b1", "s1"), 10.0),
              PlanStep(0.0, "goto_waypoint", ("r2", "b2", "s2"), 10.0),
              PlanStep(10.001, "goto_waypoint", ("r1", "s1", "b1"), 10.0),
              PlanStep(10.001, "goto_waypoint", ("r2", "s2", "b2"), 10.0)]

# r1 reaches x, then drives x -> y; r2 closes the door between x and y once r1 is through:
# r2's close_door could start at once, but the plan orders it after r1's drive
DOOR = """(define (problem door_after_drive) (:domain turtlebot_doors)
  (:objects r1 r2 - robot z x y w - waypoint d - door)
  (:init (robot_at r1 z) (robot_at r2 w) (connected z x) (connected x y) (connected y x)
         (open d) (lock d w x y))
  (:goal (and (robot_at r1 y) (close d))))"""
DOOR_PLAN = [PlanStep(0.0, "goto_waypoint", ("r1", "z", "x"), 10.0),
             PlanStep(10.001, "goto_waypoint", ("r1", "x", "y"), 10.0),
             PlanStep(20.002, "close_door", ("r2", "d", "w", "x", "y"), 5.0)]


def make(problem_text, steps, with_graph=True):
    problem = parse_problem(problem_text, DOMAIN)
    state = problem.init.copy()
    sent, clock = [], ManualClock()
    graph = build_plan_graph(DOMAIN, problem, steps) if with_graph else None
    d = PlanDispatcher(make_items(DOMAIN, problem, steps, ground_action), "multirobot",
                       StateKnowledge(state), sent.append, clock, goal=problem.goal, graph=graph)
    return d, sent, clock, state


def enable(d, state, item):
    """An action interface starting the action: its at-start effects, then ACTION_ENABLED."""
    item.action.apply("at_start", state, item.step.duration)
    assert d.feedback(item.action_id, fb.ENABLED)


def succeed(d, state, item):
    item.action.apply("at_end", state, item.step.duration)
    assert d.feedback(item.action_id, fb.SUCCEEDED)


def ids(sent):
    return [item.action_id for item in sent]


def test_a_robot_s_next_action_goes_in_the_step_of_its_success_while_robots_listed_before_it_drive():
    d, sent, clock, state = make(FLEET, FLEET_PLAN)
    d.start()
    assert ids(sent) == [0, 1]
    enable(d, state, sent[0])
    enable(d, state, sent[1])
    clock.t = 8.0
    succeed(d, state, sent[1])             # r2 arrives first; r1 is still on its way
    assert ids(sent) == [0, 1, 3]          # r2's return at once, not after r1's return
    assert d.records[3].dispatch_time == 8.0
    clock.t = 11.0
    succeed(d, state, sent[0])
    assert ids(sent) == [0, 1, 3, 2]
    for item in sent[2:]:
        enable(d, state, item)
        succeed(d, state, item)
    assert d.outcome == SUCCEEDED and d.goal_achieved


def test_without_a_plan_graph_the_actions_keep_the_plan_s_order():
    d, sent, clock, state = make(FLEET, FLEET_PLAN, with_graph=False)
    d.start()
    enable(d, state, sent[0])
    enable(d, state, sent[1])
    succeed(d, state, sent[1])
    assert ids(sent) == [0, 1]             # nothing says r2's return is independent of r1's
    succeed(d, state, sent[0])
    assert ids(sent) == [0, 1, 2, 3]


def test_an_action_the_graph_orders_after_a_waiting_one_does_not_overtake_it():
    d, sent, clock, state = make(DOOR, DOOR_PLAN)
    d.start()
    # close_door's own conditions hold from the start, but r1's drive through the door,
    # still waiting for r1 to reach x, comes first
    assert ids(sent) == [0]
    enable(d, state, sent[0])
    clock.t = 10.0
    d.tick()
    assert ids(sent) == [0]
    succeed(d, state, sent[0])
    assert ids(sent) == [0, 1]             # the drive; the door stays open while it runs
    enable(d, state, sent[1])
    d.tick()
    assert ids(sent) == [0, 1]
    succeed(d, state, sent[1])
    assert ids(sent) == [0, 1, 2]
    enable(d, state, sent[2])
    succeed(d, state, sent[2])
    assert d.outcome == SUCCEEDED and d.goal_achieved
