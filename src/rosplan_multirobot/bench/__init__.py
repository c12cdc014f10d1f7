"""Tooling the benchmarks in bench/ share, kept out of the core packages: MovingAI instance
readers and batch runs (movingai, mapf_batch), planner runs on the shipped problems
(planner_runs), plan-graph build sizes and times beside the pairwise baseline (plan_graph),
planned trajectories driven in the simulator to count contacts (trajectory_drive)."""
