"""The seed's simulation 2 on worlds/corridors.yaml (seed-scenarios.md), shared by the grid
and roadmap tests."""

# robot: (start cell, goal cell); the request order of the thesis is the priority order
SIM2 = {
    "robot1": ((1, 1), (9, 8)), "robot2": ((1, 3), (9, 6)), "robot3": ((1, 4), (9, 4)),
    "robot4": ((1, 7), (9, 2)), "robot5": ((9, 1), (1, 6)), "robot6": ((9, 3), (1, 8)),
    "robot7": ((9, 5), (1, 4)), "robot8": ((9, 7), (1, 2)),
}
SIM2_ORDER = ["robot3", "robot4", "robot1", "robot5", "robot7", "robot6", "robot2", "robot8"]
