"""A batch is never handed out stale (NavigatorCore.plan_batch_current): robot1 drives along a
corridor while nav plans robot2 across it. Planned from the reservations alone, robot2 crosses
first; robot1's reports, which arrived while nav planned, say it is already at the crossing. The
batch is undone and planned again from the reports, so robot2 crosses after robot1 and every
report is accepted; without late reports the batch is what plan_batch gives."""
import os

import pytest

from rosplan_multirobot.nav.grid.navigator import GridNavigator
from rosplan_multirobot.nav.navigator import PlanRequest
from rosplan_multirobot.nav.roadmap import RoadmapCache, RoadmapNavigator
from rosplan_multirobot.world import load_world

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORRIDORS = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
CROSSING = (8, 4)
CROSS = PlanRequest("robot2", (8, 2), 1, (8, 5))        # north through (8, 3), (8, 4)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return RoadmapCache(str(tmp_path_factory.mktemp("roadmap_cache")))


def driving(backend, cache):
    """robot1 planned east along row 4 through the crossing; its reports up to the crossing."""
    if backend == "grid":
        nav = GridNavigator.from_world(CORRIDORS, robots=["robot1", "robot2"])
    else:
        nav = RoadmapNavigator(CORRIDORS, cache=cache, safety_distance=0.46,
                               robots=["robot1", "robot2"])
    assert nav.park_on("robot1", (1, 4), 0).success
    assert nav.park_on("robot2", (8, 2), 1).success
    path = nav.plan(PlanRequest("robot1", (1, 4), 0, (9, 4)))
    assert path.success, path.message
    at_crossing = min(s.step for s in path.steps if s.cell == CROSSING)
    reports = [("robot1", s.cell, s.step) for s in path.steps[1:] if s.step <= at_crossing]
    return nav, reports, at_crossing


def once(reports):
    calls = []

    def late():
        calls.append(1)
        return reports if len(calls) == 1 else []
    return late


def crossing_step(answer):
    return min(s.step for s in answer.steps if s.cell == CROSSING)


@pytest.mark.parametrize("backend", ["grid", "roadmap"])
def test_reports_missed_while_planning_make_the_batch_planned_again(backend, cache):
    nav, reports, at_crossing = driving(backend, cache)
    stale = nav.plan_batch([CROSS])[0]
    assert stale.success and crossing_step(stale) < at_crossing
    refused = [nav.progress(*r) for r in reports]
    assert not refused[-1].ok and "robot2" in refused[-1].message   # what a stale batch does

    nav, reports, at_crossing = driving(backend, cache)
    answer = nav.plan_batch_current([CROSS], once(reports))[0]
    assert answer.success, answer.message
    assert nav.late_replans == 1
    assert crossing_step(answer) > at_crossing          # robot2 now crosses after robot1
    assert answer.steps[0].step >= reports[-1][2]        # planned from the reports' base time
    # robot1's reports were accepted: it holds nothing from before its last one
    assert nav.reservations()["robot1"][0][2] >= reports[-1][2] - 1
    assert nav.progress(*reports[-1]).ok


@pytest.mark.parametrize("backend", ["grid", "roadmap"])
def test_without_late_reports_the_batch_is_plan_batch(backend, cache):
    nav, _, _ = driving(backend, cache)
    plain = nav.plan_batch([CROSS])[0]
    nav, _, _ = driving(backend, cache)
    current = nav.plan_batch_current([CROSS], lambda: [])[0]
    assert nav.late_replans == 0
    assert [(s.step, s.cell) for s in current.steps] == [(s.step, s.cell) for s in plain.steps]


def test_late_reports_that_agree_with_the_batch_are_applied_once(cache):
    nav, reports, _ = driving("grid", cache)
    early = reports[:2]                           # robot1 is still far from the crossing
    answer = nav.plan_batch_current([CROSS], once(early))[0]
    assert answer.success and nav.late_replans == 0
    assert nav.reservations()["robot1"][0][2] == early[-1][2]   # released up to its report
