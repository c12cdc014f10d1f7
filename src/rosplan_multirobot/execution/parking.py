"""Where a new path may start in plan time, given robots that already stand on their goals.

nav_multirobot plans a request from the base time of its reservation table (the earliest step
still reserved), and a robot parked on its goal holds that cell only from its arrival step on. A
robot that has arrived stands there physically, though, while the base time can lag behind its
arrival (pinned by slower robots): a path planned from the base time may then cross the parked
robot's cell "before" it arrived, and the plan-order synchronisation cannot hold it back (nobody
is planned there earlier). A new path therefore starts no earlier than the latest arrival step
of the robots that have reached the end of their paths.
"""
from typing import Optional

from .sync import PlanBoard


def earliest_start_step(board: PlanBoard, robot: str) -> Optional[int]:
    """The latest arrival step among the other robots that have reached their path's last step,
    or None when none has (then the base time of the reservations is right)."""
    arrivals = [path[-1].step for other, path in board.paths.items()
                if other != robot and path and board.progress.get(other, -1) >= path[-1].step]
    return max(arrivals) if arrivals else None
