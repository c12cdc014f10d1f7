"""The dispatcher's splice services (issue 30; the rules are dispatch/splice.py's).

- ~projection (PlanProjection): the state the plan being dispatched leaves, as facts added and
  deleted, and the robots still busy with it;
- ~splice_plan (SplicePlan): the plan the parsing interface published last, appended to the plan
  being dispatched. It waits for that plan's message as dispatch_plan does (~new_plan_wait).
"""
from typing import Any

import rospy

from rosplan_multirobot.dispatch.splice import fact_texts, state_delta
from rosplan_multirobot.srv import PlanProjection, PlanProjectionResponse, SplicePlan, SplicePlanResponse


class SpliceServices:
    def __init__(self, node: Any) -> None:
        self.node = node      # the DispatcherNode: its lock, core, intake, knowledge and books
        rospy.Service("~projection", PlanProjection, self.projection)
        rospy.Service("~splice_plan", SplicePlan, self.splice_plan)

    def projection(self, _req: Any) -> Any:
        node = self.node
        with node.lock:
            core = node.core
            why = core.splice_refusal() if core is not None else "no plan is being dispatched"
            if why:
                return PlanProjectionResponse(running=False, plan_id=getattr(core, "plan_id", 0), detail=why)
            try:
                now, after, busy = core.projection()
            except Exception as e:    # unreadable knowledge, an effect that cannot be applied
                return PlanProjectionResponse(running=False, plan_id=core.plan_id,
                                              detail="cannot project plan %d: %s" % (core.plan_id, e))
            added, deleted = state_delta(now, after)
            return PlanProjectionResponse(running=True, plan_id=core.plan_id, added=fact_texts(added),
                                          deleted=fact_texts(deleted), busy_robots=busy)

    def splice_plan(self, _req: Any) -> Any:
        node = self.node
        with node.lock:
            if node.core is None or node.core.splice_refusal():
                return self._refused(node.core.splice_refusal() if node.core is not None
                                     else "no plan is being dispatched")
        node.intake.wait_for_new_plan()
        last_parsed = node.intake.last_parsed_plan_id()
        with node.lock:
            core = node.core
            if core is None:
                return self._refused("no plan is being dispatched")
            plan, why = node.intake.build_plan(node.knowledge, last_parsed)
            if plan is None:
                return self._refused("plan not usable: %s" % why)
            try:
                added = core.extend(plan.items, plan.graph, plan.goal)
            except ValueError as e:
                return self._refused(str(e))
            node.intake.last_dispatched_seq = node.intake.plan_seq
            node.latency.add(added)
            node.output.dot(core)
            detail = "plan %d's %d actions spliced into plan %d as actions %d..%d" % (
                plan.plan_id, len(added), core.plan_id, added[0].action_id if added else 0,
                added[-1].action_id if added else 0)
            rospy.loginfo("splice_plan: %s", detail)
            return SplicePlanResponse(success=True, plan_id=core.plan_id,
                                      first_action=added[0].action_id if added else len(core.items),
                                      actions=len(added), detail=detail)

    @staticmethod
    def _refused(why: str) -> Any:
        rospy.logwarn("splice_plan refused: %s", why)
        return SplicePlanResponse(success=False, detail=why)
