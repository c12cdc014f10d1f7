"""nav: central multi-robot path planning in space and time (pure Python, no rospy).

navigator.py is the contract every backend answers (PlanRequest -> NavAnswer), cells.py the
world's cells both plan on, and core.py the rules they share (NavigatorCore: validation, batches, shared-waypoint slots, yield moves,
parking); the backends supply the geometry:
- grid/: a heading or four-connected motion model on the cells, ReservationTable and SpaceTimeAStar;
- roadmap/: an OMPL PRM roadmap, timed trajectories and a roadmap A*.
When prioritized planning leaves a batch without paths, both fall back to complete/ (LaCAM with
PIBT over configurations) through their complete_bridge.py.
"""
