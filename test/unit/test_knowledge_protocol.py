"""Every KnowledgeBase (knowledge/protocol.py) has the protocol's methods with its parameters and
types: the core knowledge base, the ROS client, the dispatcher's cached view of it and a bare
State's knowledge. A method renamed on one side (the client's `metric` against the core's
`metric_expression`) or a parameter that differs fails here, not in a node at run time."""
import inspect
import os
import typing
from typing import List, Optional, Sequence, Tuple

import pytest

from rosplan_multirobot.knowledge.base import KnowledgeBase as CoreKnowledgeBase
from rosplan_multirobot.knowledge.protocol import KnowledgeBase, KnowledgeUnavailable, StateKnowledge
from rosplan_multirobot.pddl import State, load_domain, load_problem
from rosplan_multirobot.ros.adapters.kb_cache import CachedKnowledgeBase
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseClient, KnowledgeBaseError

DOORS = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                     "domains", "doors")
IMPLEMENTATIONS = [CoreKnowledgeBase, KnowledgeBaseClient, CachedKnowledgeBase, StateKnowledge]


def protocol_methods() -> List[str]:
    return sorted(name for name, value in vars(KnowledgeBase).items()
                  if callable(value) and not name.startswith("_"))


def mismatches(cls: type) -> List[str]:
    """How cls differs from the protocol: a method missing, a parameter of the protocol's missing
    or of another kind, default or type, a return type that differs, a parameter of its own
    without a default (a protocol caller would not pass it)."""
    found = []
    for name in protocol_methods():
        wanted = getattr(KnowledgeBase, name)
        have = getattr(cls, name, None)
        if not callable(have):
            found.append("%s: no method %s" % (cls.__name__, name))
            continue
        w_sig, h_sig = inspect.signature(wanted), inspect.signature(have)
        w_types, h_types = typing.get_type_hints(wanted), typing.get_type_hints(have)
        for param in list(w_sig.parameters.values())[1:]:
            other = h_sig.parameters.get(param.name)
            if other is None:
                found.append("%s.%s: no parameter %s" % (cls.__name__, name, param.name))
            elif (other.kind, other.default) != (param.kind, param.default):
                found.append("%s.%s(%s): %s default %r, the protocol's %s default %r" % (
                    cls.__name__, name, param.name, other.kind, other.default, param.kind, param.default))
            elif h_types.get(param.name) != w_types.get(param.name):
                found.append("%s.%s(%s): type %s, the protocol's %s" % (
                    cls.__name__, name, param.name, h_types.get(param.name), w_types.get(param.name)))
        for param in list(h_sig.parameters.values())[1:]:
            if param.name not in w_sig.parameters and param.default is inspect.Parameter.empty \
                    and param.kind not in (param.VAR_POSITIONAL, param.VAR_KEYWORD):
                found.append("%s.%s: parameter %s of its own has no default" % (cls.__name__, name, param.name))
        if h_types.get("return") != w_types.get("return"):
            found.append("%s.%s: returns %s, the protocol's %s" % (
                cls.__name__, name, h_types.get("return"), w_types.get("return")))
    return found


def test_the_protocol_is_the_reading_and_update_surface() -> None:
    assert protocol_methods() == ["apply_all", "facts", "function_values", "goal", "goal_literals",
                                  "instances_of", "literals_hold", "metric", "state"]


@pytest.mark.parametrize("cls", IMPLEMENTATIONS, ids=lambda c: c.__name__)
def test_each_implementation_matches_the_protocol(cls: type) -> None:
    assert mismatches(cls) == []


def test_the_check_names_what_differs() -> None:
    class Drifted(StateKnowledge):
        def metric_expression(self) -> Optional[Tuple[str, str]]:
            return None

        def facts(self, name: str = "") -> List[Tuple[str, ...]]:   # type: ignore[override]
            return []

        def literals_hold(self, literals: Sequence[Tuple[bool, Tuple[str, ...]]], strict: bool) -> List[bool]:
            return []

        def goal_literals(self, predicate: str = "x") -> List[Tuple[bool, Tuple[str, ...]]]:
            return []

        def instances_of(self, type_name: str = "", include_subtypes: bool = True,   # type: ignore[override]
                         include_constants: bool = True) -> Tuple[str, ...]:
            return ()
    Drifted.metric = None   # type: ignore[assignment]
    assert sorted(mismatches(Drifted)) == sorted([
        "Drifted: no method metric",
        "Drifted.facts: no parameter predicate",
        "Drifted.literals_hold: parameter strict of its own has no default",
        "Drifted.goal_literals(predicate): POSITIONAL_OR_KEYWORD default 'x', the protocol's "
        "POSITIONAL_OR_KEYWORD default ''",
        "Drifted.instances_of: returns typing.Tuple[str, ...], the protocol's typing.List[str]",
    ])


def test_the_implementations_pass_the_runtime_check() -> None:
    domain = load_domain(os.path.join(DOORS, "domain.pddl"))
    core = CoreKnowledgeBase(domain, load_problem(os.path.join(DOORS, "sim1.pddl"), domain))
    client = KnowledgeBaseClient("/kb", proxy_factory=lambda name, srv: None)
    for kb in (core, StateKnowledge(State()), client, CachedKnowledgeBase(client, subscribe=False)):
        assert isinstance(kb, KnowledgeBase)
    assert not isinstance(object(), KnowledgeBase)


def test_the_core_and_a_state_answer_alike() -> None:
    domain = load_domain(os.path.join(DOORS, "domain.pddl"))
    problem = load_problem(os.path.join(DOORS, "sim1.pddl"), domain)
    core = CoreKnowledgeBase(domain, problem)
    bare = StateKnowledge(problem.init.copy(), goal=core.goal_literals())
    for kb in (core, bare):
        assert kb.state() == problem.init
        fact = kb.facts("robot_at")[0]
        assert kb.literals_hold([(True, fact), (False, fact)]) == [True, False]
        assert kb.goal_literals() == core.goal_literals()
    assert core.metric() is None or core.metric()[0] in ("minimize", "maximize")


def test_a_client_error_is_knowledge_unavailable() -> None:
    # the dispatcher core and the action lifecycle catch KnowledgeUnavailable from any KnowledgeBase
    assert issubclass(KnowledgeBaseError, KnowledgeUnavailable)
