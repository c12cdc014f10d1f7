"""The plan dispatcher's ~dispatch_report (DispatchReport): how the last plan ended, or why it was
not dispatched, with its lines in the log."""
from typing import Any, Optional, Sequence

import rospy

from rosplan_multirobot.dispatch import SUCCEEDED, FailureKind, PlanDispatcher, PlanOutcome
from rosplan_multirobot.srv import DispatchReportResponse


def refused_report(why: str, kind: FailureKind, plan_id: int = 0) -> Any:
    """A plan not dispatched (plan_id 0: none could be built)."""
    rospy.logerr("dispatch_plan: %s%s", "plan %d not dispatched: " % plan_id if plan_id else "", why)
    return DispatchReportResponse(plan_id=plan_id, outcome=PlanOutcome.FAILED.value,
                                  failure_kind=kind.value, reason=why)


def running_report(plan_id: int) -> Any:
    return DispatchReportResponse(plan_id=plan_id, outcome=PlanOutcome.RUNNING.value)


def ended_report(core: PlanDispatcher, lost_robots: Sequence[str], latency: Optional[str]) -> Any:
    """A finished plan: its outcome, whether the goal holds, why it failed, the robots lost."""
    rospy.loginfo("dispatch_plan: %s%s", core.outcome.value, (" (%s)" % core.failure) if core.failure else "")
    if latency:
        rospy.loginfo("plan %d: %s", core.plan_id, latency)
    ok = core.outcome == SUCCEEDED
    return DispatchReportResponse(plan_id=core.plan_id, outcome=core.outcome.value,
                                  goal_achieved=bool(ok and core.goal_achieved),
                                  failure_kind=core.failure_kind.value if core.failure_kind else "",
                                  reason=core.failure, lost_robots=list(lost_robots))
