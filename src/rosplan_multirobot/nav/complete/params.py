"""The complete search's budget, as both backends' bridges take it (nav/grid/complete_bridge.py,
nav/roadmap/complete_bridge.py) and nav_multirobot sets it (~complete_time_limit)."""
from dataclasses import dataclass


@dataclass
class CompleteParams:
    """The fallback's budget: seconds of the injected clock and configurations explored."""
    enabled: bool = True
    time_limit: float = 2.0
    max_nodes: int = 200_000
    seed: int = 0
