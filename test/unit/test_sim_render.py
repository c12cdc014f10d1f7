"""Pictures: a world with robots renders to a PNG; a recorded run renders to frames."""

import matplotlib.image as mpimg

from rosplan_multirobot.sim import RobotSpec, Simulator
from rosplan_multirobot.sim.render import main, render_frames
from rosplan_multirobot.world import load_world


def test_cli_draws_the_doors_world(tmp_path):
    out = tmp_path / "doors.png"
    assert main(["worlds/doors.yaml", str(out), "--robots",
                 "[{name: robot1, waypoint: wp1}]", "--open", "b"]) == 0
    image = mpimg.imread(str(out))
    assert image.shape[0] > 300 and image.shape[1] > 400


def test_cli_reports_a_bad_robot_entry(tmp_path, capsys):
    assert main(["worlds/doors.yaml", str(tmp_path / "x.png"), "--robots",
                 "[{name: robot1, waypoint: nowhere}]"]) == 2
    assert "unknown waypoint 'nowhere'" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_frames_of_a_run(tmp_path):
    world = load_world("worlds/corridors.yaml")
    sim = Simulator(world, [RobotSpec("robot1", *world.cell_center((1, 1)), 0.0)])
    sim.record(every_steps=50)
    sim.set_command("robot1", 0.4, 0.0)
    sim.step(200)
    assert len(sim.history) == 5
    paths = render_frames(world, sim.names, sim.history, str(tmp_path), every=2)
    assert [p.rsplit("/", 1)[1] for p in paths] == ["frame_0000.png", "frame_0001.png",
                                                    "frame_0002.png"]
    sim.close()
