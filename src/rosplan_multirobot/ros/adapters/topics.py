"""Topic and node names from parameters, resolved the way ROSPlan's nodes resolve them."""
import rospy


def private_name(param: str, default: str) -> str:
    """The name in ~param (default when unset), resolved as a roscpp NodeHandle("~") resolves
    it: an absolute name stays, a relative one lives in this node's private namespace (ROSPlan's
    launch files pass action_dispatch_topic "action_dispatch" to mean
    /rosplan_plan_dispatcher/action_dispatch)."""
    name = str(rospy.get_param("~" + param, default)).strip() or default
    if not name.startswith(("/", "~")):
        name = "~" + name
    return str(rospy.resolve_name(name))


def sibling(topic: str, name: str) -> str:
    """The topic `name` in the namespace of `topic` (/kcl_rosplan/action_dispatch ->
    /kcl_rosplan/<name>)."""
    return str(rospy.names.ns_join(rospy.names.namespace(topic), name))


def absolute_name(name: str) -> str:
    """A node name parameter as an absolute name (rosplan_knowledge_base -> /rosplan_knowledge_base)."""
    name = str(name).strip().rstrip("/")
    return name if name.startswith("/") else "/" + name


LAST_PLAN_ID = "last_plan_id"    # the parsing interface's parameter beside its plan topic


def plan_id_param(plan_topic: str) -> str:
    """The parameter holding the id of the last plan parsed onto plan_topic (the parsing
    interface sets it, the dispatcher reads it)."""
    return sibling(plan_topic, LAST_PLAN_ID)
