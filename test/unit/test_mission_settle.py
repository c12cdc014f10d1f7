"""Before a replan the mission leaves out of the problem the robots it cannot plan for (issue 26
item 5): those whose interfaces died and those at no waypoint, and names them in the attempt."""
import pytest

from rosplan_multirobot.dispatch.mission_loop import MissionLoop

FAILED = "action_failed: action 2 (goto_waypoint robot16 corr_w door_n): action failed (stopped)"


def test_what_settle_left_out_is_named_in_the_next_attempt():
    answers = iter([(False, False, FAILED), (True, True, "")])
    notes = iter(["planned without robot16: at no waypoint"])
    ok = lambda: (True, "")
    loop = MissionLoop(ok, ok, ok, lambda: next(answers), max_replans=2,
                       settle=lambda: next(notes))
    result = loop.run()
    assert result.succeeded and result.replans == 1
    assert result.attempts[0].changes == []
    assert result.attempts[1].changes == ["planned without robot16: at no waypoint"]
    assert result.attempts[1].detail.startswith("planned without robot16: at no waypoint; ")


class Knowledge:
    def __init__(self, robots, facts, broken=False):
        self.robots, self.located, self.broken = robots, facts, broken

    def instances_of(self, type_name):
        assert type_name == "robot"
        if self.broken:
            from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseError
            raise KnowledgeBaseError("/kb/state/instances", "no answer")
        return list(self.robots)

    def facts(self, predicate):
        assert predicate == "robot_at"
        return [("robot_at",) + f for f in self.located]


@pytest.fixture
def node(monkeypatch):
    import rospy

    from rosplan_multirobot.ros.adapters.mission_replan import ReplanChanges
    params = {}
    monkeypatch.setattr(rospy, "set_param", lambda k, v: params.__setitem__(k, v))
    monkeypatch.setattr(rospy, "logwarn", lambda *a: None)
    monkeypatch.setattr(rospy, "is_shutdown", lambda: False)
    n = ReplanChanges(None, "/rosplan_problem_interface", cancel_wait=0.0)
    n.params = params
    return n


def test_robots_at_no_waypoint_and_dead_ones_are_left_out_of_the_problem(node):
    node.knowledge = Knowledge(["robot1", "robot15", "robot16"], [("robot1", "a1")])
    note = node.settle({"robot15"})
    assert node.params["/rosplan_problem_interface/excluded_objects"] == ["robot15", "robot16"]
    assert note == ("planned without robot15 (their action interfaces are dead); planned "
                    "without robot16: at no waypoint (no robot_at fact; the failed goto could "
                    "not drive it to one)")


def test_every_robot_placed_or_a_knowledge_base_that_cannot_tell_leaves_nobody_out(node):
    node.knowledge = Knowledge(["robot1", "robot2"], [("robot1", "a1"), ("robot2", "b")])
    assert node.settle(set()) == ""
    assert node.params["/rosplan_problem_interface/excluded_objects"] == []
    node.knowledge = Knowledge(["robot1"], [], broken=True)
    assert node.settle(set()) == ""
    # a domain without location facts at all is not this vocabulary: nobody is left out
    node.knowledge = Knowledge(["r1", "r2"], [])
    assert node.settle(set()) == ""


def test_robots_named_by_the_scenario_are_the_ones_checked(node):
    # an untyped domain's robot type is `object`: its instances include the waypoints, which no
    # location fact places; ~robots (the scenario's robot names) keeps them out of the check
    node.knowledge = Knowledge(["robot1", "robot2", "wp1", "wp2"], [("robot1", "wp1")])
    node.robot_names = ["robot1", "robot2"]
    node.settle(set())
    assert node.params["/rosplan_problem_interface/excluded_objects"] == ["robot2"]
