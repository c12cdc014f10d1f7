"""Doors: which of the world's doors are open, and when one may close (never while a robot is
planned through it or stands in it, unless doors never block)."""
from __future__ import annotations

from typing import Any, Dict, Iterable, List, Optional, Set

from .backend import Backend
from .navigator import Ack, clip


class DoorRules(Backend):
    @property
    def open_doors(self) -> List[str]:
        return sorted(self._open)

    def set_door(self, door: str, is_open: bool) -> Ack:
        """Open or close a door of the world. Closing is refused (nothing changes) while a
        robot is planned through the door or stands in it, unless doors never block
        (doors_passable)."""
        with self._lock:
            if door not in self._doors:
                return Ack(False, "unknown door '%s' (known: %s)"
                           % (clip(door), ", ".join(sorted(self._doors)) or "none"))
            if not is_open and not self.doors_passable:
                users = self._door_users(door)
                if users:
                    return Ack(False, "door %s cannot close: %s planned through it or standing "
                               "in it" % (door, ", ".join(sorted(users))))
            (self._open.add if is_open else self._open.discard)(door)
            self._doors_changed()
            return Ack(True, "door %s %s" % (door, "open" if is_open else "closed"))

    def _init_doors(self, doors: Dict[str, Any], open_doors: Optional[Iterable[str]],
                    doors_passable: bool) -> None:
        """The world's doors (name -> Door); open_doors: those open now (None: each door's
        initial state); doors_passable: doors never block, whatever set_door says."""
        self._doors = dict(doors)
        if open_doors is None:
            open_doors = [d.name for d in self._doors.values() if d.initially_open]
        self._open: Set[str] = set(open_doors)
        self.doors_passable = doors_passable
