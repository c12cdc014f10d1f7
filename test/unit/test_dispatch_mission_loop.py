"""The mission loop's replanning logic with scripted stages."""
from rosplan_multirobot.dispatch.mission_loop import MissionLoop


def scripted(results):
    results = list(results)
    calls = []

    def call():
        calls.append(1)
        return results.pop(0) if len(results) > 1 else results[0]
    return call, calls


def test_replans_after_a_dispatch_failure_and_reports_every_attempt():
    reports = []
    dispatch, calls = scripted([(False, False, "timeout: action 3"), (True, True, "")])
    ok = lambda: (True, "")
    result = MissionLoop(ok, ok, ok, dispatch, max_replans=3,
                         report=lambda a, final: reports.append((a.number, a.ok, final))).run()
    assert result.succeeded and result.replans == 1
    assert reports == [(0, False, False), (1, True, True)]
    assert "timeout" in result.attempts[0].detail


def test_gives_up_after_max_replans():
    dispatch, calls = scripted([(False, False, "action failed")])
    ok = lambda: (True, "")
    result = MissionLoop(ok, ok, ok, dispatch, max_replans=2).run()
    assert not result.succeeded and len(calls) == 3 and result.replans == 2


def test_no_plan_stops_the_mission_without_dispatching():
    dispatch, calls = scripted([(True, True, "")])
    result = MissionLoop(lambda: (True, ""), lambda: (False, "no plan found"),
                         lambda: (True, ""), dispatch, max_replans=5).run()
    assert not result.succeeded and not calls
    assert result.last.stage == "planning" and "no plan found" in result.last.detail


def test_plan_done_but_goal_false_replans():
    dispatch, calls = scripted([(True, False, ""), (True, True, "")])
    ok = lambda: (True, "")
    result = MissionLoop(ok, ok, ok, dispatch, max_replans=3).run()
    assert result.succeeded and len(calls) == 2
    assert "goal does not hold" in result.attempts[0].detail


def test_settles_between_a_failed_dispatch_and_the_next_problem():
    events = []
    dispatch, _ = scripted([(False, False, "action failed"), (True, True, "")])

    def problem():
        events.append("problem")
        return True, ""

    def dispatching():
        events.append("dispatch")
        return dispatch()
    ok = lambda: (True, "")
    result = MissionLoop(problem, ok, ok, dispatching, max_replans=3,
                         settle=lambda: events.append("settle")).run()
    assert result.succeeded
    assert events == ["problem", "dispatch", "settle", "problem", "dispatch"]


def test_no_settle_after_the_final_attempt_or_a_planning_failure():
    settled = []
    ok = lambda: (True, "")
    MissionLoop(ok, lambda: (False, "no plan"), ok, lambda: (True, True, ""),
                settle=lambda: settled.append(1)).run()
    MissionLoop(ok, ok, ok, lambda: (False, False, "failed"), max_replans=0,
                settle=lambda: settled.append(1)).run()
    assert settled == []


def test_a_goal_that_already_holds_succeeds_without_calling_the_planner():
    never = lambda: (_ for _ in ()).throw(AssertionError("called"))   # noqa: E731
    result = MissionLoop(never, never, never, never, max_replans=3,
                         goal_holds=lambda: (True, "")).run()
    assert result.succeeded and result.goal_achieved and result.replans == 0
    assert result.last.stage == "goal" and "already holds" in result.last.detail


def test_the_goal_is_asked_again_before_a_replan():
    holds = iter([(False, ""), (True, "")])
    dispatch, calls = scripted([(False, False, "action_failed: action 2")])
    ok = lambda: (True, "")
    result = MissionLoop(ok, ok, ok, dispatch, max_replans=3, goal_holds=lambda: next(holds)).run()
    assert result.succeeded and len(calls) == 1 and result.replans == 1


def test_stop_ends_the_mission_after_a_failed_dispatch_with_its_reason():
    """Issue 31: with the simulator dead the dispatcher dispatches no plan; replanning only
    replaced the dispatcher's reason with an unrelated planning failure."""
    reports, asked = [], []
    dispatch, calls = scripted([(False, False, "node_lost: required node /bullet_sim is dead: refused")])
    ok = lambda: (True, "")

    def stop(attempt):
        asked.append(attempt.number)
        return "required node /bullet_sim is dead"
    result = MissionLoop(ok, ok, ok, dispatch, max_replans=3, stop=stop,
                         report=lambda a, final: reports.append((a.number, final))).run()
    assert not result.succeeded and len(calls) == 1 and result.replans == 0
    assert asked == [0] and reports == [(0, True)]
    assert result.last.detail == ("node_lost: required node /bullet_sim is dead: refused; not replanning: "
                                  "required node /bullet_sim is dead")


def test_stop_is_not_asked_after_success_a_planning_failure_or_the_last_attempt():
    asked = []
    ok = lambda: (True, "")
    stop = lambda a: asked.append(a.number) or ""   # noqa: E731
    MissionLoop(ok, ok, ok, lambda: (True, True, ""), stop=stop).run()
    MissionLoop(ok, lambda: (False, "no plan"), ok, lambda: (True, True, ""), stop=stop).run()
    dispatch, calls = scripted([(False, False, "action failed")])
    result = MissionLoop(ok, ok, ok, dispatch, max_replans=1, stop=stop).run()
    assert asked == [0] and len(calls) == 2 and result.replans == 1      # '' goes on replanning
