"""nav: prioritized space-time path planning for many robots on a grid (pure Python).

Grid (grid.py) -> motion model (motion.py, states and moves) -> per-goal exact heuristic
(motion.py) -> ReservationTable (reservations.py) -> SpaceTimeAStar (planner.py).
Batch planning with recovery (batch.py), the online request core used by the ROS node
(online.py), an independent conflict checker (checker.py), MovingAI readers (movingai.py).
"""
