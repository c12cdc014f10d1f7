"""The names a per-robot node reads and serves, whichever process runs it.

A per-robot node (an action interface, a path executor) reads its private parameters `~name`
and resolves relative topic names in its namespace. In its own process that is rospy's node
name; inside the fleet host (one process serving many robots) it is the name the node would have
had alone, e.g. /robot1/goto_waypoint_interface: its `~max_linear_speed` is
/robot1/goto_waypoint_interface/max_linear_speed and its `odom` is /robot1/odom either way, so
launch files set the same parameters and every topic and service keeps its name.
"""
from typing import Any, Dict, Optional, Protocol

import rospy
import rospy.names

_MISSING = object()


class ParamSource(Protocol):
    """Where parameters are read and written (the parameter server, or a dict in tests)."""

    def get(self, name: str, default: Any = _MISSING) -> Any: ...

    def has(self, name: str) -> bool: ...

    def set(self, name: str, value: Any) -> None: ...


class ParameterServer:
    """The ROS parameter server, through rospy."""

    def get(self, name: str, default: Any = _MISSING) -> Any:
        if default is _MISSING:
            return rospy.get_param(name)
        return rospy.get_param(name, default)

    def has(self, name: str) -> bool:
        return bool(rospy.has_param(name))

    def set(self, name: str, value: Any) -> None:
        rospy.set_param(name, value)


class DictParams:
    """Parameters held in a dict of absolute names (tests, offline wiring checks)."""

    def __init__(self, values: Optional[Dict[str, Any]] = None) -> None:
        self.values: Dict[str, Any] = dict(values or {})

    def get(self, name: str, default: Any = _MISSING) -> Any:
        if name in self.values:
            return self.values[name]
        if default is _MISSING:
            raise KeyError(name)
        return default

    def has(self, name: str) -> bool:
        return name in self.values

    def set(self, name: str, value: Any) -> None:
        self.values[name] = value


class NodeContext:
    """One per-robot node's name: resolves `~param`, relative and absolute names as rospy does
    for a node of that name, and reads parameters through `params`."""

    def __init__(self, name: str, params: Optional[ParamSource] = None) -> None:
        name = "/" + name.strip("/")
        if name == "/":
            raise ValueError("a node name is required, got %r" % name)
        self.name = name
        self.params: ParamSource = params if params is not None else ParameterServer()

    @classmethod
    def of_this_process(cls) -> "NodeContext":
        """The context of the node this process was started as (rospy.init_node's name)."""
        return cls(rospy.get_name())

    @property
    def namespace(self) -> str:
        """The node's namespace, with a trailing slash (/robot1/)."""
        return str(rospy.names.namespace(self.name))

    def resolve(self, name: str) -> str:
        """`name` resolved for this node: absolute stays, `~x` is private, `x` in its namespace
        (remappings given to this process apply, as rospy.resolve_name applies them)."""
        return str(rospy.names.resolve_name(name, self.name))

    def param_name(self, param: str) -> str:
        """The absolute name of a private parameter (`robot_name` or `~robot_name`)."""
        return self.resolve("~" + param.lstrip("~"))

    def get_param(self, param: str, default: Any = _MISSING) -> Any:
        """A private parameter; KeyError when it is unset and no default is given."""
        return self.params.get(self.param_name(param), default)

    def has_param(self, param: str) -> bool:
        return self.params.has(self.param_name(param))

    def set_param(self, param: str, value: Any) -> None:
        self.params.set(self.param_name(param), value)

    def private_name(self, param: str, default: str) -> str:
        """The name in ~param (default when unset), resolved as a roscpp NodeHandle("~")
        resolves it: an absolute name stays, a relative one lives in this node's private
        namespace (ROSPlan's launch files pass action_dispatch_topic "action_dispatch" to mean
        /rosplan_plan_dispatcher/action_dispatch)."""
        name = str(self.get_param(param, default)).strip() or default
        if not name.startswith(("/", "~")):
            name = "~" + name
        return self.resolve(name)
