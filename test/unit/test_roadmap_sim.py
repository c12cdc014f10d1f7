"""The roadmap backend's timed poses driven in the Bullet simulator core: simulation 2 of the
seed (8 robots, four corridors) runs without a single contact."""
import os

import pytest

pytest.importorskip("pybullet")

from test_roadmap import SAFETY, SIM2, plan_sim2  # noqa: E402

from rosplan_multirobot.bench.trajectory_drive import drive_in_simulator  # noqa: E402
from rosplan_multirobot.nav.roadmap import RoadmapCache, RoadmapNavigator  # noqa: E402
from rosplan_multirobot.world import load_world  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_simulation_2_in_the_simulator_has_no_contact(tmp_path):
    world = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
    nav = RoadmapNavigator(world, cache=RoadmapCache(str(tmp_path)), safety_distance=SAFETY)
    answers = plan_sim2(nav, world)
    assert all(a.success for a in answers.values())
    report = drive_in_simulator(world, nav.trajectories())
    assert report.contacts == 0, report
    assert report.min_robot_gap >= SAFETY - 2 * 0.18 - 0.02
    assert report.max_tracking_error < 0.05
    assert report.sim_time >= max(t.end_time for t in nav.trajectories().values())
    assert len(nav.trajectories()) == len(SIM2)


def test_driving_two_robots_into_each_other_is_counted(tmp_path):
    """The metric can fail: timed poses that ignore each other collide in the simulator."""
    from rosplan_multirobot.nav.roadmap import TimedPose, Trajectory
    world = load_world(os.path.join(ROOT, "worlds", "corridors.yaml"))
    a = Trajectory([TimedPose(0, 0.75, 0.75, 0.0), TimedPose(8, 4.75, 0.75, 0.0)])
    b = Trajectory([TimedPose(0, 4.75, 0.75, 3.14159), TimedPose(8, 0.75, 0.75, 3.14159)])
    report = drive_in_simulator(world, {"a": a, "b": b})
    assert report.robot_robot >= 1
