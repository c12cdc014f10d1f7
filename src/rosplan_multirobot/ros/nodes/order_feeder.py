"""Node order_feeder: a scenario's order stream fed to rosplan_mission while the fleet works
(issue 30; the scenario tool writes it into the launch in place of mission_runner when the
scenario has `orders`, scenario/order_spec.py).

At each order's arrival (sim seconds from the start) it adds a new item to the knowledge base
(an instance of the item type and its location fact at the pickup, one update_array) and the
order's goal, the item at its drop, through /rosplan_mission/add_goals. It follows the orders
on /rosplan_mission/status and the robots' actions on the dispatch and feedback topics. It ends
once every order is achieved or failed, or ~drain sim seconds after the last arrival, or after
~max_wall wall seconds. It then writes ~result_file (scenario/order_feed.py's figures) and exits,
which ends the launch (the node is required).

Params: ~orders_file (JSON written by the scenario tool), ~result_file, ~wait_for (services),
~robot_key, ~robots, ~drain (default 600 sim s), ~max_wall (default 3600 s),
~start_wall_delay.
"""
import json
import threading
import time
from typing import Any, Dict, List, Tuple

import rospy
from rosplan_dispatch_msgs.msg import ActionDispatch, ActionFeedback

from rosplan_multirobot.actions import feedback as fb
from rosplan_multirobot.knowledge.base import KnowledgeKind, Update, UpdateOp, fact_update
from rosplan_multirobot.msg import MissionStatus
from rosplan_multirobot.pddl.vocabulary import DEFAULT as DEFAULT_VOCABULARY
from rosplan_multirobot.ros.adapters.kb_client import KnowledgeBaseClient, KnowledgeBaseError
from rosplan_multirobot.scenario.order_feed import OrderRecord, due, order_metrics, summary_line
from rosplan_multirobot.srv import AddGoals

CLOSED = ("achieved", "failed", "refused")


class OrderFeeder:
    def __init__(self) -> None:
        with open(rospy.get_param("~orders_file")) as f:
            spec = json.load(f)
        self.item_type, self.item_at = spec["item_type"], spec["item_at"]
        self.window = spec.get("duration")
        self.records = [OrderRecord(o["item"], float(o["arrival"])) for o in spec["orders"]]
        self.places = {o["item"]: (o["pickup"], o["drop"]) for o in spec["orders"]}
        self.robot_key = rospy.get_param("~robot_key", DEFAULT_VOCABULARY.robot_key)
        self.robots = str(rospy.get_param("~robots", "")).split()
        self.lock = threading.Lock()
        self.by_id: Dict[int, OrderRecord] = {}
        self.running: Dict[Tuple[int, int], Tuple[str, float]] = {}    # action -> (robot, since)
        self.intervals: Dict[str, List[Tuple[float, float]]] = {r: [] for r in self.robots}
        self.t0 = 0.0
        self.kb = KnowledgeBaseClient("/rosplan_knowledge_base", timeout=10.0)
        self.add = rospy.ServiceProxy("/rosplan_mission/add_goals", AddGoals)
        rospy.Subscriber("/rosplan_mission/status", MissionStatus, self.on_status, queue_size=50)
        rospy.Subscriber("/kcl_rosplan/action_dispatch", ActionDispatch, self.on_dispatch, queue_size=500)
        rospy.Subscriber("/kcl_rosplan/action_feedback", ActionFeedback, self.on_feedback, queue_size=500)

    # ------------------------------------------------------------ what happens
    def on_status(self, msg: Any) -> None:
        with self.lock:
            for g in msg.goals:
                r = self.by_id.get(g.id)
                if r is not None and r.state not in CLOSED:
                    r.state, r.reason = g.state, g.reason
                    if g.state in CLOSED:
                        r.finished = (g.finished or rospy.get_time()) - self.t0

    def on_dispatch(self, msg: Any) -> None:
        robot = {kv.key: kv.value for kv in msg.parameters}.get(self.robot_key)
        if robot is not None and msg.name != "cancel_action":
            with self.lock:
                self.running[(msg.plan_id, msg.action_id)] = (robot, rospy.get_time() - self.t0)

    def on_feedback(self, msg: Any) -> None:
        if fb.status_code(msg.status) in (fb.SUCCEEDED, fb.FAILED, fb.PRECONDITION_FALSE):
            with self.lock:
                started = self.running.pop((msg.plan_id, msg.action_id), None)
                if started is not None:
                    self.intervals.setdefault(started[0], []).append((started[1], rospy.get_time() - self.t0))

    # ------------------------------------------------------------ feeding
    def feed(self, record: OrderRecord) -> None:
        pickup, drop = self.places[record.name]
        keys = self.kb.predicate_parameters(self.item_at)
        try:
            self.kb.apply_all([Update(op=UpdateOp.ADD_KNOWLEDGE, kind=KnowledgeKind.INSTANCE,
                                      instance_type=self.item_type, instance_name=record.name),
                               fact_update(UpdateOp.ADD_KNOWLEDGE, (self.item_at, record.name, pickup), keys)])
            answer = self.add(["(%s %s %s)" % (self.item_at, record.name, drop)], 0, 0.0)
        except (KnowledgeBaseError, rospy.ServiceException) as e:
            answer = None
            why = str(e)
        with self.lock:
            record.added = rospy.get_time() - self.t0
            if answer is not None and answer.accepted:
                record.order_id, record.state = answer.id, "queued"
                self.by_id[answer.id] = record
            else:
                record.state, record.finished = "refused", record.added
                record.reason = answer.detail if answer is not None else why
        rospy.loginfo("order_feeder: %s (%s -> %s) at %.1f s: %s", record.name, pickup, drop,
                      record.added, record.state if not record.reason else record.reason)

    def run(self) -> Dict[str, Any]:
        for name in ["/rosplan_mission/add_goals", "/rosplan_knowledge_base/update_array"] + \
                str(rospy.get_param("~wait_for", "")).split():
            rospy.wait_for_service(name, timeout=120.0)
        time.sleep(float(rospy.get_param("~start_wall_delay", 0.0)))
        drain = float(rospy.get_param("~drain", 600.0))
        wall_end = time.monotonic() + float(rospy.get_param("~max_wall", 3600.0))
        self.t0 = rospy.get_time()
        last_arrival = max((r.arrival for r in self.records), default=0.0)
        rospy.loginfo("order_feeder: %d orders over %.0f s of sim time", len(self.records), last_arrival)
        while not rospy.is_shutdown() and time.monotonic() < wall_end:
            now = rospy.get_time() - self.t0
            with self.lock:
                waiting = due(self.records, now)
                done = all(r.state in CLOSED for r in self.records)
            for record in waiting:
                self.feed(record)
            if done or now > last_arrival + drain:
                break
            time.sleep(0.05)
        span = rospy.get_time() - self.t0
        with self.lock:
            metrics = order_metrics(self.records, span, len(self.robots), self.intervals, self.window)
        line = summary_line(metrics)
        rospy.loginfo("order_feeder: %s", line)
        return {"success": metrics["achieved"] == len(self.records),
                "goal_achieved": metrics["achieved"] == len(self.records),
                "replans": 0, "detail": line, "orders": metrics}


def main() -> None:
    rospy.init_node("order_feeder")
    result = OrderFeeder().run()
    path = rospy.get_param("~result_file", "")
    if path:
        with open(path, "w") as f:
            json.dump(result, f, indent=2)
