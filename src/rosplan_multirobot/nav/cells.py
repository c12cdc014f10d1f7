"""Occupancy grid for path planning: cells (x, y), flat cell ids y * width + x."""
from __future__ import annotations

from typing import TYPE_CHECKING, Iterable, Optional, Tuple

if TYPE_CHECKING:
    from ..world import World

Cell = Tuple[int, int]

# The four moves between cells, indexed by heading: 0 east, 1 north, 2 west, 3 south.
NEIGHBOURS: Tuple[Cell, ...] = ((1, 0), (0, 1), (-1, 0), (0, -1))


class Grid:
    """A static grid; `free` is a bytearray over cell ids (1 = a robot may stand there)."""

    def __init__(self, width: int, height: int, blocked: Iterable[Cell], name: str = "grid"):
        if width <= 0 or height <= 0:
            raise ValueError("grid %s: size %dx%d is empty" % (name, width, height))
        self.width = width
        self.height = height
        self.name = name
        self.free = bytearray(b"\x01") * (width * height)
        for x, y in blocked:
            if 0 <= x < width and 0 <= y < height:
                self.free[y * width + x] = 0

    @classmethod
    def from_world(cls, world: World, open_doors: Optional[Iterable[str]] = None,
                   doors_passable: bool = False) -> "Grid":
        """Walls plus closed doors are blocked; doors_passable=True treats every door as open."""
        if doors_passable:
            open_doors = list(world.doors)
        return cls(world.width, world.height, world.blocked(open_doors), name=world.name)

    @property
    def num_cells(self) -> int:
        return self.width * self.height

    def in_bounds(self, cell: Cell) -> bool:
        return 0 <= cell[0] < self.width and 0 <= cell[1] < self.height

    def is_free(self, cell: Cell) -> bool:
        return self.in_bounds(cell) and bool(self.free[self.cell_id(cell)])

    def cell_id(self, cell: Cell) -> int:
        return cell[1] * self.width + cell[0]

    def cell_of(self, cell_id: int) -> Cell:
        return (cell_id % self.width, cell_id // self.width)
