"""The bag a run records (launch/record.launch) fits the budget of issue 27 item 7 with the analysis
unchanged: it is written in lz4-compressed chunks, which the analysis reads to the same figures
as an uncompressed bag of the same messages, and its topic filter keeps every topic the analysis
reads (analysis/bag.py)."""
import re
import shlex
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

pytest.importorskip("rosbags")
import test_analysis_robots  # noqa: E402
from rosbags.rosbag1 import Writer  # noqa: E402

from rosplan_multirobot.analysis.bag import read_bag  # noqa: E402
from rosplan_multirobot.analysis.metrics import compute_metrics  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
# One topic of each kind read_bag takes (its tests of topic and type names), as a run names them.
ANALYSED = ["/kcl_rosplan/action_dispatch", "/kcl_rosplan/action_feedback", "/robot1/ground_truth",
            "/robot12/odom", "/carrier_2/ground_truth", "/robot_paths", "/contacts",
            "/min_robot_distance", "/rosplan_mission/status",
            "/rosplan_plan_dispatcher/robot_param_key", "/door_states"]


def recorder_args():
    root = ET.parse(str(ROOT / "launch" / "record.launch")).getroot()
    (node,) = [n for n in root.findall("node") if n.get("pkg") == "rosbag"]
    return shlex.split(node.get("args"))


def test_the_recorder_compresses_and_keeps_every_topic_the_analysis_reads():
    args = recorder_args()
    assert "--lz4" in args
    pattern = re.compile(args[args.index("-e") + 1])
    # rosbag record -e keeps a topic its regex matches from the start
    assert [t for t in ANALYSED if not pattern.match(t)] == []
    assert not pattern.match("/robot1/cmd_vel") and not pattern.match("/tf")


def test_the_analysis_of_an_lz4_bag_is_the_uncompressed_ones(tmp_path, monkeypatch):
    plain, packed = str(tmp_path / "plain.bag"), str(tmp_path / "lz4.bag")
    world = test_analysis_robots.sim1_bag(plain)

    def lz4_writer(path):
        writer = Writer(path)
        writer.set_compression(Writer.CompressionFormat.LZ4)
        return writer
    monkeypatch.setattr(test_analysis_robots, "Writer", lz4_writer)
    test_analysis_robots.sim1_bag(packed)
    assert b"compression=lz4" in Path(packed).read_bytes()     # the chunks are lz4 indeed
    assert b"compression=lz4" not in Path(plain).read_bytes()
    want = compute_metrics(read_bag(plain), world=world)
    got = compute_metrics(read_bag(packed), world=world)
    assert got == want
    assert (got["contacts"], got["robots_arrived"]) == (3, 1)
    assert got["arrivals"]["robot1"]["goal"] == "wp6"
