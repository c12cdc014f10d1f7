"""Live cases for rosplan_knowledge_base (doors domain, seed simulation 1 loaded): bad updates
and queries that must be refused with their reason and leave the state byte-identical, and the
good requests around them that must still work."""
from typing import List, Optional

import rospy
from diagnostic_msgs.msg import KeyValue
from probe import Case, RosoutWatch, Target, serialised
from rosplan_knowledge_msgs.msg import ExprBase, KnowledgeItem
from rosplan_knowledge_msgs.srv import (
    GetAttributeService,
    GetInstanceService,
    GetMetricService,
    KnowledgeQueryService,
    KnowledgeUpdateService,
    KnowledgeUpdateServiceArray,
)

NODE = "rosplan_knowledge_base"
U = KnowledgeUpdateService._request_class
LABEL = "TODO THE LABEL"


def fact(name, *args, keys=None, negative=False):
    keys = keys or [""] * len(args)
    return KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name=name, is_negative=negative,
                         values=[KeyValue(key=k, value=v) for k, v in zip(keys, args, strict=True)])


def named(name, **values):
    return KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name=name,
                         values=[KeyValue(key=k, value=v) for k, v in values.items()])


def instance(name, type_name="waypoint"):
    return KnowledgeItem(knowledge_type=KnowledgeItem.INSTANCE, instance_name=name, instance_type=type_name)


def distance(value, op=0, a="wp0", b="wp1"):
    return KnowledgeItem(knowledge_type=KnowledgeItem.FUNCTION, attribute_name="distance", function_value=value,
                         assign_op=op, values=[KeyValue(key="from", value=a), KeyValue(key="to", value=b)])


def metric(tokens, direction="minimize"):
    item = KnowledgeItem(knowledge_type=KnowledgeItem.EXPRESSION, optimization=direction)
    item.expr.tokens = tokens
    return item


def const(v):
    return ExprBase(expr_type=ExprBase.CONSTANT, constant=v)


def op(o):
    return ExprBase(expr_type=ExprBase.OPERATOR, op=o)


def dist_token(a="wp0", b="wp1"):
    t = ExprBase(expr_type=ExprBase.FUNCTION)
    t.function.name = "distance"
    t.function.typed_parameters = [KeyValue(key="from", value=a), KeyValue(key="to", value=b)]
    return t


class KnowledgeBaseClient:
    def __init__(self, ns: str = "/rosplan_knowledge_base/") -> None:
        def proxy(name, kind):
            rospy.wait_for_service(ns + name, timeout=30)
            return rospy.ServiceProxy(ns + name, kind)
        self.update = proxy("update", KnowledgeUpdateService)
        self.update_array = proxy("update_array", KnowledgeUpdateServiceArray)
        self.query = proxy("query_state", KnowledgeQueryService)
        self.instances = proxy("state/instances", GetInstanceService)
        self.props = proxy("state/propositions", GetAttributeService)
        self.funcs = proxy("state/functions", GetAttributeService)
        self.goals = proxy("state/goals", GetAttributeService)
        self.metric = proxy("state/metric", GetMetricService)

    def snapshot(self) -> bytes:
        return serialised(self.all_instances(), self.props(""), self.funcs(""), self.goals(""), self.metric())

    def all_instances(self, type_name: str = ""):
        return self.instances(type_name=type_name, include_constants=True, include_subtypes=True)

    def alive(self) -> bool:
        return self.query([fact("robot_at", "robot2")]).results == [True]

    def holds(self, *items) -> bool:
        return bool(self.query(list(items)).all_true)


def target(kb: KnowledgeBaseClient, watch: Optional[RosoutWatch] = None) -> Target:
    """The corpus; with `watch` (the node's /rosout) the warnings of accepted requests are checked too."""
    t = Target(node=NODE, snapshot=kb.snapshot, alive=kb.alive)

    def bad(name, send, reason):
        t.cases.append(Case(name, "kb", send, lambda r: not r.success, reason))

    def good(name, send, check=None):
        t.cases.append(Case(name, "kb", send, lambda r: not r.success, accept=True, check=check))

    def one(update_type, item):
        return lambda: kb.update(update_type, item)

    def array(types, items):
        return lambda: kb.update_array(types, items)

    A, R, G, RG, M = U.ADD_KNOWLEDGE, U.REMOVE_KNOWLEDGE, U.ADD_GOAL, U.REMOVE_GOAL, U.ADD_METRIC
    # --- facts: names, arity, types, keys
    bad("unknown predicate", one(A, named("robot-at", v="robot1", wp="wp3")), "unknown predicate 'robot-at'")
    bad("missing parameter", one(A, named("robot_at", v="robot1")), "missing parameter 'wp'")
    bad("wrong type", one(A, named("robot_at", v="wp1", wp="wp3")), "object 'wp1' is a waypoint")
    bad("unknown object", one(A, named("robot_at", v="robot9", wp="wp3")), "unknown object 'robot9'")
    bad("extra key", one(A, named("robot_at", v="robot1", wp="wp3", x="a")), "takes 2 arguments, got 3")
    bad("key twice", one(A, fact("robot_at", "robot1", "wp3", keys=["v", "v"])), "given twice")
    bad("labels, too few", one(A, fact("robot_at", "robot1", keys=[LABEL])), "takes 2 arguments, got 1")
    bad("labels, wrong type", one(A, fact("robot_at", "wp3", "robot1", keys=[LABEL, LABEL])),
        "object 'wp3' is a waypoint")
    bad("labels, ambiguous", one(A, fact("robot_at", "robot1", "wp3", keys=["wp", LABEL])),
        "keyed 'wp', which is parameter 2")
    bad("megabyte predicate", one(A, fact("v" * 1_000_000, "wp1")), "unknown predicate 'vvvv")
    bad("megabyte object", one(A, fact("visited", "w" * 1_000_000)), "(1000000 characters)")
    bad("update type 9", one(9, fact("visited", "wp3")), "unknown update_type 9")
    bad("knowledge type 7", one(A, KnowledgeItem(knowledge_type=7, attribute_name="visited")),
        "unknown knowledge_type 7")
    bad("assign_cts", one(A, distance(1.0, op=5)), "unsupported assign_op 5")
    bad("assign op 17", one(A, distance(1.0, op=17)), "unsupported assign_op 17")
    bad("expression update", one(A, KnowledgeItem(knowledge_type=KnowledgeItem.EXPRESSION)),
        "expression updates are not supported")
    bad("inequality update", one(A, KnowledgeItem(knowledge_type=KnowledgeItem.INEQUALITY)),
        "inequality updates are not supported")
    bad("goal of an unknown object", one(G, fact("visited", "wp99")), "unknown object 'wp99'")
    bad("function as a goal", one(G, distance(1.0)), "cannot be goals")
    bad("instance as a goal", one(G, instance("wp3")), "an instance cannot be a goal")
    bad("remove goal, unknown predicate", one(RG, fact("visit", "wp3")), "unknown predicate 'visit'")
    # --- arrays
    bad("array lengths differ", lambda: kb.update_array([R], [fact("visited", "wp3"), fact("visited", "wp4")]),
        "1 update types for 2 knowledge items")
    moves = [fact("robot_at", "robot1", "wp1"), fact("robot_at", "robot1", "wp3")]
    bad("array, bad last item", array([R, A, A], moves + [fact("robot_at", "robot1", "nowhere")]),
        "update 3 of 3")
    many = [instance("x%d" % i) for i in range(300)]
    bad("array of 301, bad last", array([A] * 301, many + [instance("bad name")]), "update 301 of 301")
    # issue 31: 150,000 items held every query 6.9 s (the dispatcher gives up after 5 s)
    over = [instance("y%d" % i) for i in range(10_001)]
    bad("array of 10,001 (over ~max_update_array)", array([A] * len(over), over),
        "10001 knowledge items, more than ~max_update_array 10000")
    half = ["z%d" % i for i in range(5_000)]
    good("array of 10,000 (the limit)", array([A] * 10_000, [instance(z) for z in half] + [fact("visited", z) for z in half]),
         lambda r: "" if len(kb.props("visited").attributes) >= 5_000 else "the 5,000 visited facts are missing")
    good("remove the 5,000 again", array([R] * 5_000, [instance(z) for z in half]),
         lambda r: "" if not any(n.startswith("z") for n in kb.all_instances("waypoint").instances) else "z* left")
    # --- instances
    bad("instance of an unknown type", one(A, instance("d1", "drone")), "unknown type 'drone'")
    bad("instance retyped", one(A, instance("robot1", "waypoint")), "already exists as a robot")
    bad("remove an unknown instance", one(R, instance("wp99")), "unknown instance 'wp99'")
    bad("remove with no name or type", one(R, instance("", "")), "needs instance_name or instance_type")
    for label, name in (("injection", "evil) (:init (robot_at robot1 wp9"), ("dash", "-"), ("variable", "?x"),
                        ("comment", "a;comment"), ("two words", "two words"), ("digit first", "9wp"),
                        ("paren", "wp(")):
        bad("instance name: " + label, one(A, instance(name)), "is not a PDDL name")
    # issue 31: a name holding terminal escapes or line breaks reaches the log escaped, one record
    # (names are lower-cased, as PDDL reads them)
    for label, name, shown in (("clear screen", "wp\x1b[2J", "wp\\x1b[2J"),
                               ("CRLF, forged record", "wp\r\n[ INFO] [1.0]: goal achieved", "wp\\r\\n[ INFO]"),
                               ("OSC title", "wp\x1b]0;owned\x07", "wp\\x1b]0;owned\\x07"),
                               ("one-byte CSI", "wp\x9b2J", "wp\\x9b2J"),
                               ("NUL", "wp\x00x", "wp\\x00x"),
                               ("backspaces", "evil\x08\x08\x08\x08wp", "evil\\x08\\x08"),
                               ("line separator", "wp\u2028[ INFO] x", "wp\\u2028[ INFO]"),
                               ("right-to-left override", "wp\u202etxt", "wp\\u202etxt")):
        bad("instance name: " + label, one(A, instance(name)), shown.lower())
    for label, name, shown in (("predicate, clear screen", "robot_at\x1b[2J", "robot_at\\x1b[2J"),
                               ("predicate, CR over the line", "robot_at\rgoal achieved", "robot_at\\x0dgoal"),
                               ("predicate, LF and a record", "robot_at\n[ERROR] [1.0]: x", "robot_at\n    [ERROR]"),
                               ("predicate, C1 NEL", "robot_at\x85x", "robot_at\\x85x")):
        bad(label, one(A, fact(name, "robot1", "wp3")), shown.lower())
    for label, name, shown in (("object, erase line", "robot1\x1b[2K", "robot1\\x1b[2K"),
                               ("object, CRLF", "robot1\r\n[ INFO] x", "robot1\\x0d\n    [ INFO] x"),
                               ("object, bidi isolate", "robot\u20661\u2069", "robot\\u20661")):
        bad(label, one(A, fact("robot_at", name, "wp3")), shown.lower())
    bad("function name, clear screen", one(A, KnowledgeItem(
        knowledge_type=KnowledgeItem.FUNCTION, attribute_name="distance\x1b[2J", function_value=1.0,
        values=[KeyValue(key="from", value="wp0"), KeyValue(key="to", value="wp1")])), "\\x1b[2")
    bad("goal predicate, CRLF and a record", one(G, fact("visited\r\n[ INFO] goal achieved", "wp3")),
        "\\x0d")
    bad("instance type, clear screen", one(A, instance("wp77", "waypoint\x1b[2J")), "\\x1b[2")
    bad("remove an instance named with escapes", one(R, instance("wp\x1b[2J")), "\\x1b[2")
    bad("array, last name clears the screen", array([A, A], [instance("wp50"), instance("wp\x1b[2J")]),
        "\\x1b[2")
    bad("instance name: empty", one(A, instance("  ")), "instance_name is empty")
    bad("instance name: 201 characters", one(A, instance("w" * 201)), "201 characters long")
    bad("instance name: a megabyte", one(A, instance("w" * 1_000_000)), "1000000 characters long")
    # --- function values
    bad("inf value", one(A, distance(float("inf"))), "must be finite")
    bad("nan value", one(A, distance(float("nan"))), "must be finite")
    bad("increase overflow", array([A, A], [distance(1e308), distance(1e308, op=1)]), "overflows")
    bad("scale-up overflow", array([A, A], [distance(1e200), distance(1e200, op=3)]), "overflows")
    bad("scale-down by 0", one(A, distance(0.0, op=4)), "scale-down (distance wp0 wp1) by 0")
    bad("increase with no value", one(A, distance(1.0, op=1, b="wp7")), "has no value yet")
    # --- metric
    bad("metric direction", one(M, metric([const(1.0)], "minimise")), "'minimize' or 'maximize'")
    bad("metric ends early", one(M, metric([op(ExprBase.ADD), const(1.0)])), "ends early")
    bad("metric tokens left over", one(M, metric([const(1.0), const(2.0)])), "left after a complete expression")
    bad("metric of 10001 tokens", one(M, metric([const(1.0)] * 10001)), "at most 10000")
    deep = [t for _ in range(600) for t in (op(ExprBase.SUB), const(1.0))] + [const(2.0)]
    bad("metric nested 600 deep", one(M, metric(deep)), "nested deeper than 100 levels")
    bad("metric with ?duration", one(M, metric([ExprBase(expr_type=ExprBase.SPECIAL,
                                                         special_type=ExprBase.DURATION)])), "not allowed in a metric")
    bad("metric of an unknown object", one(M, metric([dist_token("wp0", "wp77")])), "unknown object 'wp77'")
    # --- good requests between the bad ones: what is answered is what is stored
    good("upstream labels move robot1", array([R, A], [fact("robot_at", "robot1", "wp1", keys=[LABEL, LABEL]),
                                                       fact("robot_at", "robot1", "wp2", keys=[LABEL, LABEL])]),
         lambda r: "" if kb.holds(fact("robot_at", "robot1", "wp2")) and not kb.holds(
             fact("robot_at", "robot1", "wp1")) else "robot1 is not at wp2 alone")
    # issue 31: keys of which none names a parameter are still read by position, but logged
    marks = []

    def mistyped():
        marks.append(watch.mark() if watch else 0)
        return kb.update(A, fact("robot_at", "robot1", "wp4", keys=["robot", "place"]))

    def stored_and_warned(r):
        if not kb.holds(fact("robot_at", "robot1", "wp4")):
            return "robot1 is not at wp4"
        if watch and watch.wait_for(marks[-1], "no key of 'robot', 'place' names a parameter", NODE) is None:
            return "no warning naming the keys 'robot', 'place'"
        return ""
    good("keys naming no parameter: read by position, warned", mistyped, stored_and_warned)
    good("remove that robot_at again", one(R, fact("robot_at", "robot1", "wp4")),
         lambda r: "" if not kb.holds(fact("robot_at", "robot1", "wp4")) else "robot1 still at wp4")
    sum_tokens = [op(ExprBase.ADD)] * 1999 + [dist_token()] * 2000
    good("a 3,999-token sum metric", one(M, metric(sum_tokens)),
         lambda r: "" if kb.metric().metric.optimization == "minimize" else "metric not stored")
    bad("remove an instance the metric names", one(R, instance("wp1")), "is used by the metric")
    bad("remove the type the metric names", one(R, instance("", "waypoint")), "is used by the metric")
    good("remove the metric", one(U.REMOVE_METRIC, KnowledgeItem(knowledge_type=KnowledgeItem.EXPRESSION)),
         lambda r: "" if kb.metric().metric.optimization == "" else "metric still there")
    good("add a dashed instance", one(A, instance("wp-12")),
         lambda r: "" if "wp-12" in kb.all_instances("waypoint").instances else "wp-12 missing")
    good("remove it again, with its facts", array([A, R], [fact("visited", "wp-12"), instance("wp-12")]),
         lambda r: "" if "wp-12" not in kb.all_instances().instances and not any(
             a.values[0].value == "wp-12" for a in kb.props("visited").attributes) else "wp-12 left behind")
    return t


def query_cases(kb: KnowledgeBaseClient) -> List[Case]:
    """Bad queries answer all_true False with every item false, and say why in the log."""
    def q(name, items, reason):
        return Case(name, "kb", lambda: kb.query(items), lambda r: not r.all_true and not any(r.results), reason)
    return [
        q("query: unknown predicate", [fact("robot-at", "robot1", "wp1")], "unknown predicate 'robot-at'"),
        q("query: knowledge type 9", [KnowledgeItem(knowledge_type=9)], "unknown knowledge_type 9"),
        q("query: expression", [KnowledgeItem(knowledge_type=KnowledgeItem.EXPRESSION)], "not supported"),
        q("query: too many values", [fact("visited", "wp1", "wp2")], "takes 1 argument, got 2"),
        q("query: one bad item among good ones", [fact("robot_at", "robot2", "wp0"), fact("visited", "wp99")],
          "unknown object 'wp99'"),
    ]
