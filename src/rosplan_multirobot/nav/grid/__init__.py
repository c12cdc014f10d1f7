"""nav.grid: the grid backend of nav_multirobot (pure Python, no rospy).

The world's cells (nav/cells.py) -> motion model (motion.py: states, moves and per-goal exact
heuristics) -> ReservationTable (reservations.py) -> SpaceTimeAStar (astar.py: prioritized
space-time A*) -> GridNavigator (navigator.py: the request core behind plan_path), with the
complete search's bridge (complete_bridge.py), batch planning with restarts (batch.py) and an
independent conflict checker (checker.py).
"""
