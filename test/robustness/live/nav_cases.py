"""Live cases for nav_multirobot (grid backend, doors world): PlanPath requests with absurd
values, cancels and door changes for unknown names, sub-goal reports that are not on a path. The
state compared is the serialised ~reservations answer."""
import rospy
from probe import Case, Target, serialised

from rosplan_multirobot.msg import SubGoalAchieved
from rosplan_multirobot.srv import CancelPath, GetReservations, PlanPath, SetDoor

NODE = "nav_multirobot"
INT32_MAX = 2**31 - 1

# Cases whose fix is not on main yet: run and reported, not asserted.
PENDING: set = set()


class NavClient:
    def __init__(self, ns: str = "/nav_multirobot/") -> None:
        for name in ("plan_path", "reservations", "cancel", "set_door"):
            rospy.wait_for_service(ns + name, timeout=30)
        self.plan = rospy.ServiceProxy(ns + "plan_path", PlanPath)
        self.reservations = rospy.ServiceProxy(ns + "reservations", GetReservations)
        self.cancel = rospy.ServiceProxy(ns + "cancel", CancelPath)
        self.set_door = rospy.ServiceProxy(ns + "set_door", SetDoor)
        self.sub_goal = rospy.Publisher("/sub_goal_achieved", SubGoalAchieved, queue_size=10)

    def snapshot(self) -> bytes:
        return serialised(self.reservations())

    def alive(self) -> bool:
        self.reservations()
        return True


def nav_target(nav: NavClient) -> Target:
    t = Target(node=NODE, snapshot=nav.snapshot, alive=nav.alive)

    def plan(robot, start, heading, goal, earliest=-1):
        return lambda: nav.plan(robot, start[0], start[1], heading, goal[0], goal[1], earliest)

    def bad(name, send, reason):
        t.cases.append(Case(name, "nav", send, lambda r: not r.success, reason, reason_in=lambda r: r.message))

    def good(name, send, check=None):
        t.cases.append(Case(name, "nav", send, lambda r: not r.success, accept=True, check=check))

    bad("start off the map", plan("robot1", (99, 1), 0, (4, 5)), "off the")
    bad("goal off the map", plan("robot1", (1, 2), 0, (-1, 5)), "off the")
    bad("start on a wall", plan("robot1", (0, 0), 0, (4, 5)), "wall")
    bad("heading 7", plan("robot1", (1, 2), 7, (4, 5)), "heading 7")
    bad("heading -1", plan("robot1", (1, 2), -1, (4, 5)), "heading -1")
    bad("empty robot name", plan("", (1, 2), 0, (4, 5)), "empty robot name")
    bad("cells at the int32 limit", plan("robot1", (INT32_MAX, INT32_MAX), 0, (4, 5)), "off the")
    # in room B, away from what the cases below plan
    bad("an unknown robot name", plan("robot99", (13, 3), 0, (10, 2)), "unknown robot")
    bad("cancel an unknown robot", lambda: nav.cancel("robot98"), "unknown robot")
    bad("cancel a megabyte name", lambda: nav.cancel("r" * 1_000_000), "characters")
    bad("open an unknown door", lambda: nav.set_door("zz", True), "unknown door 'zz'")
    good("robot1 plans wp0 -> wp1", plan("robot1", (1, 2), 0, (4, 5)),
         lambda r: "" if (r.steps[0].x, r.steps[0].y, r.steps[-1].x, r.steps[-1].y) == (1, 2, 4, 5) else "wrong path")

    def publish_future():
        res = nav.reservations()
        i = res.robots.index("robot1")
        steps = [s for s, k in zip(res.step, res.robot_index, strict=True) if k == i]
        cells = [(x, y) for x, y, k in zip(res.x, res.y, res.robot_index, strict=True) if k == i]
        j = min(4, len(steps) - 1)
        nav.sub_goal.publish(SubGoalAchieved(robot_name="robot1", x=cells[j][0], y=cells[j][1], step=steps[j]))
        rospy.sleep(0.5)
        return nav.reservations()

    # a report of a step still in the future must not release anything
    t.cases.append(Case("a future sub_goal_achieved", "nav", publish_future,
                        lambda r: True, "in the future"))
    def publish(report):
        def send():
            nav.sub_goal.publish(report)
            rospy.sleep(0.5)
            return nav.reservations()
        return send

    # topic messages get no answer: refused means the state is unchanged and the log says why
    t.cases.append(Case("sub_goal off robot1's path", "nav", publish(SubGoalAchieved(
        robot_name="robot1", x=14, y=9, step=1)), lambda r: True, "is not on its reserved path"))
    t.cases.append(Case("sub_goal of a robot with no path", "nav", publish(SubGoalAchieved(
        robot_name="robot77", x=1, y=2, step=0)), lambda r: True, "holds no reservations"))
    good("cancel robot1", lambda: nav.cancel("robot1"))
    # last: an accepted step past int32 breaks every later ~reservations answer
    bad("earliest_start_step near the int32 limit", plan("robot1", (1, 2), 0, (4, 5), INT32_MAX - 3), "int32")
    bad("earliest_start_step at the int32 limit", plan("robot1", (1, 2), 0, (1, 3), INT32_MAX), "int32")
    return t
