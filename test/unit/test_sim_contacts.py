"""Contacts, walls and doors in the simulator core."""
import json
import math

import pytest

from rosplan_multirobot.sim import RobotSpec, Simulator
from rosplan_multirobot.sim.contacts import ContactMonitor
from rosplan_multirobot.sim.geometry import merge_cells
from rosplan_multirobot.world import load_world, open_world, parse_world

R = 0.18


def test_head_on_robots_make_one_robot_robot_contact():
    s = Simulator(open_world(12, 12), [RobotSpec("robot2", 4.0, 3.0, math.pi),
                                       RobotSpec("robot1", 2.0, 3.0, 0.0)])
    s.set_command("robot1", 0.3, 0.0)
    s.set_command("robot2", 0.3, 0.0)
    s.step(500)
    events = s.contacts.drain()
    assert [(e.body_a, e.body_b) for e in events] == [("robot1", "robot2")]
    # closing speed 0.6 m/s over a 2 m - 2R gap, after the 0.3 s ramps
    assert events[0].stamp == pytest.approx((2.0 - 2 * R + 0.09) / 0.6, abs=0.05)
    assert events[0].position[0] == pytest.approx(3.0, abs=0.02)
    summary = json.loads(s.contacts.summary_json())
    assert summary["contacts"] == 1 and summary["robot_robot"] == 1
    assert summary["min_robot_distance"] <= 0.0
    assert summary["min_robot_distance_pair"] == ["robot2", "robot1"]
    assert 0.0 < summary["worst_penetration"] < 0.02      # pushing, not passing through
    assert s.contacts.drain() == []                       # published once, not every step
    x1, x2 = s.pose("robot1")[0], s.pose("robot2")[0]
    assert x2 - x1 > 2 * R - 0.02
    s.close()


def test_robots_that_pass_each_other_make_no_contact_but_a_minimum_distance():
    s = Simulator(open_world(12, 12), [RobotSpec("robot1", 1.0, 3.0, 0.0),
                                       RobotSpec("robot2", 5.0, 3.5, math.pi)])
    s.set_command("robot1", 0.5, 0.0)
    s.set_command("robot2", 0.5, 0.0)
    s.step(800)
    summary = s.contacts.summary()
    assert summary["contacts"] == 0
    assert summary["min_robot_distance"] == pytest.approx(0.5 - 2 * R, abs=0.005)
    s.close()


def test_minimum_robot_distance_is_the_closest_any_pair_came_at_any_step():
    # a crowd that keeps touching (the record is near, so the check runs on most steps) next to
    # robots far from everyone: the record, its pair and its time are those of a check of
    # every pair after every step
    specs = [RobotSpec("robot%d" % (k + 1), 1.0 + 0.6 * (k % 4), 1.0 + 0.6 * (k // 4), 0.7 * k)
             for k in range(12)]
    specs += [RobotSpec("robot13", 11.0, 11.0, 0.0), RobotSpec("robot14", 11.0, 2.0, math.pi)]
    s = Simulator(open_world(26, 26), specs)
    best, pair, when = math.inf, None, None
    for step in range(900):
        if step % 10 == 0:
            for k, name in enumerate(s.names):
                s.set_command(name, 0.6, 1.5 * math.sin(0.02 * step + k))
        s.step()
        poses = s.poses()
        for i in range(len(specs)):
            for j in range(i + 1, len(specs)):
                dx, dy = poses[i][0] - poses[j][0], poses[i][1] - poses[j][1]
                gap = math.sqrt(dx * dx + dy * dy) - 2 * R
                if gap < best:
                    best, pair, when = gap, (s.names[i], s.names[j]), s.time
    assert s.contacts.summary()["robot_robot"] > 3
    assert (s.contacts.min_robot_gap, s.contacts.min_robot_gap_pair) == (best, pair)
    assert s.contacts.min_robot_gap_time == when
    s.close()


def test_wall_stops_a_robot_and_counts_one_contact():
    world = open_world(10, 10)      # inner face of the east wall at x = 4.5
    s = Simulator(world, [RobotSpec("robot1", 2.0, 2.5, 0.0)])
    s.set_command("robot1", 0.5, 0.0)
    s.step(1000)
    x = s.pose("robot1")[0]
    assert x == pytest.approx(4.5 - R, abs=0.01)
    events = s.contacts.drain()
    assert [(e.body_a, e.body_b) for e in events] == [("robot1", "wall")]
    assert s.contacts.summary()["robot_wall"] == 1
    s.close()


def test_contact_monitor_counts_a_new_contact_after_release():
    m = ContactMonitor(release_time=0.2)
    touch = lambda t: [("robot1", "wall", (0, 0, 0), 0.001)]
    m.observe(0.0, touch(0.0))
    m.observe(0.1, touch(0.1))      # same contact continues
    m.observe(0.25, touch(0.25))    # flicker shorter than release: still the same
    m.observe(1.0, touch(1.0))      # apart 0.75 s: a new contact
    assert [c.stamp for c in m.events] == [0.0, 1.0]


DOOR_WORLD = parse_world({
    "resolution": 0.5,
    "grid": ["#######",
             "#..D..#",
             "#######"],
    "waypoints": {"w1": [1, 1], "w2": [5, 1]},
    "doors": {"d": {"cells": [[3, 1]], "between": ["w1", "w2"]}},
}, "door-test")


def test_closed_door_blocks_and_open_door_lets_through():
    s = Simulator(DOOR_WORLD, [RobotSpec("robot1", 0.75, 0.75, 0.0)])
    assert s.door_states_text() == "d=closed"
    s.set_command("robot1", 0.4, 0.0)
    s.step(500)
    assert s.pose("robot1")[0] == pytest.approx(1.5 - R, abs=0.01)
    assert [e.body_b for e in s.contacts.drain()] == ["door_d"]
    assert s.set_door("d", True) == (True, "door d opened")
    s.step(100)
    assert s.pose("robot1")[0] == pytest.approx(1.32 + 0.4, abs=0.02)   # in the doorway
    assert s.set_door("d", False) == (False, "robot1 is in door d")
    assert s.door_states_text() == "d=open"
    s.step(300)
    assert s.set_door("d", False) == (True, "door d closed")
    assert s.set_door("d", False) == (True, "door d already closed")
    assert s.set_door("x", True) == (False, "unknown door 'x' (known: d)")
    s.close()


def test_seed_world_doors_start_closed_and_walls_are_merged():
    world = load_world("worlds/doors.yaml")
    s = Simulator(world, [])
    assert s.door_states_text() == "a=closed,b=closed"
    assert len(s.wall_rects) < len(world.walls) / 4
    s.close()


@pytest.mark.parametrize("cells", [
    {(0, 0)},
    {(x, y) for x in range(5) for y in range(3)},
    {(0, 0), (1, 0), (2, 0), (0, 1), (0, 2), (2, 1), (2, 2), (5, 5)},
])
def test_merged_rectangles_cover_exactly_the_cells(cells):
    rects = merge_cells(cells)
    covered = [(x, y) for x0, y0, x1, y1 in rects
               for x in range(x0, x1 + 1) for y in range(y0, y1 + 1)]
    assert sorted(covered) == sorted(cells)         # no gaps, no overlaps


def test_gui_without_a_display_falls_back_to_headless(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    s = Simulator(open_world(5, 5), [RobotSpec("robot1", 1.25, 1.25)], gui=True)
    assert s.gui is False
    s.step(10)
    assert s.time == pytest.approx(0.1)
    s.close()


def test_contact_summary_counts_and_pending_contacts():
    m = ContactMonitor(release_time=0.2)
    assert not m.has_pending
    m.observe(0.0, [("robot1", "robot2", (1.0, 2.0, 0.2), 0.002), ("robot1", "wall", (0, 0, 0), 0.0)])
    m.observe(1.0, [("robot1", "door_d", (0, 0, 0), 0.0)])
    assert m.has_pending
    summary = m.summary()
    assert (summary["contacts"], summary["robot_robot"], summary["robot_wall"]) == (3, 1, 2)
    assert m.drain()[0].describe() == ("contact at t=0.00 s: robot1 - robot2 at (1.00, 2.00), "
                                       "penetration 0.0020 m")
    assert not m.has_pending
