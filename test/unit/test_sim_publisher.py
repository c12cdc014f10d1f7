"""bullet_sim's state streams (ros/adapters/sim_publisher.py) on fake rospy publishers over socket pairs:
publications closer than max_delay go out together, every message in order and none lost;
publications further apart go out at once; nobody subscribed, nothing is packed."""
import socket
import struct

import numpy as np
import pytest

pytest.importorskip("nav_msgs.msg")
from nav_msgs.msg import Odometry  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from tf2_msgs.msg import TFMessage  # noqa: E402

from rosplan_multirobot.ros.adapters import sim_publisher  # noqa: E402
from rosplan_multirobot.sim import RobotStates, Stream  # noqa: E402

ROBOTS = ["robot1", "robot2", "robot3"]
ALL = frozenset({Stream.CLOCK, Stream.ODOM, Stream.TF})


class Transport:
    def __init__(self, sock):
        self.socket, self.done, self.stat_bytes, self.stat_num_msg = sock, False, 0, 0


class Impl:
    def __init__(self, connections):
        self.connections, self.message_data_sent = connections, 0


class FakePublisher:
    def __init__(self, topic, subscribed):
        self.topic, self.impl, self.reader = topic, Impl([]), None
        if subscribed:
            writer, self.reader = socket.socketpair()
            self.reader.setblocking(False)
            self.impl.connections = [Transport(writer)]

    def messages(self, msg_type):
        data = b""
        while True:
            try:
                chunk = self.reader.recv(1 << 20)
            except BlockingIOError:
                break
            data += chunk
        out, i = [], 0
        while i < len(data):
            (length,) = struct.unpack("<I", data[i:i + 4])
            out.append(msg_type().deserialize(data[i + 4:i + 4 + length]))
            i += 4 + length
        return out


class FakeSim:
    def __init__(self):
        self.time_ns = 0
        self.odometry_calls = 0

    def odometry_states(self):
        self.odometry_calls += 1
        x = np.arange(len(ROBOTS)) + self.time_ns / 1e9
        zero = np.zeros(len(ROBOTS))
        return RobotStates(x, zero, zero, zero, zero)

    truth_states = odometry_states


@pytest.fixture
def publisher(monkeypatch):
    def make(max_delay, subscribed=lambda topic: "ground_truth" not in topic):
        now = [0.0]
        monkeypatch.setattr(sim_publisher, "_publisher",
                            lambda topic, _type: FakePublisher(topic, subscribed(topic)))
        frames = [sim_publisher.RobotFrames(n, n + "/odom", n + "/base_footprint") for n in ROBOTS]
        pub = sim_publisher.StatePublisher(frames, "map", max_delay=max_delay,
                                           clock=lambda: now[0])
        return pub, now
    return make


def run(pub, now, sim, publications, wall_apart):
    for k in range(publications):
        sim.time_ns = (k + 1) * 20_000_000
        pub.publish(ALL, sim)
        now[0] += wall_apart
        pub.poll()
    now[0] += 1.0
    pub.poll()


def test_publications_closer_than_max_delay_go_out_together_none_lost(publisher):
    pub, now = publisher(0.002)
    sim = FakeSim()
    run(pub, now, sim, 40, 0.0001)      # 40 publications 0.1 ms apart
    stamps = [m.clock.to_nsec() for m in pub.clock_pub.messages(Clock)]
    assert stamps == [(k + 1) * 20_000_000 for k in range(40)]
    odom = pub.odom_pubs[1].messages(Odometry)
    assert [m.header.seq for m in odom] == list(range(1, 41))
    assert {m.child_frame_id for m in odom} == {"robot2/base_footprint"}
    assert [m.pose.pose.position.x for m in odom][-1] == pytest.approx(1 + 0.8)
    tf = pub.tf_pub.messages(TFMessage)
    assert len(tf) == 40 and [t.child_frame_id for t in tf[0].transforms] == [
        "robot1/base_footprint", "robot2/base_footprint", "robot3/base_footprint"]
    # one send per 2 ms and connection (clock, tf, 3 odom), not one per publication
    assert pub.writer.sends <= 5 * 4


def test_publications_further_apart_than_max_delay_go_out_at_once(publisher):
    pub, now = publisher(0.002)
    sim = FakeSim()
    sim.time_ns = 20_000_000
    pub.publish(ALL, sim)
    assert len(pub.clock_pub.messages(Clock)) == 1
    assert len(pub.odom_pubs[0].messages(Odometry)) == 1
    now[0] += 0.003
    sim.time_ns = 40_000_000
    pub.publish(ALL, sim)
    assert [m.clock.to_nsec() for m in pub.clock_pub.messages(Clock)] == [40_000_000]


def test_max_delay_0_sends_every_publication(publisher):
    pub, now = publisher(0.0)
    run(pub, now, FakeSim(), 10, 0.0)
    assert pub.writer.sends == 10 * 5


def test_a_stream_nobody_subscribes_to_is_not_packed(publisher):
    pub, now = publisher(0.0, subscribed=lambda topic: topic == "/clock")
    sim = FakeSim()
    run(pub, now, sim, 5, 0.01)
    assert sim.odometry_calls == 0
    assert len(pub.clock_pub.messages(Clock)) == 5


def test_a_bad_max_delay_is_refused(publisher):
    with pytest.raises(ValueError, match="max_delay"):
        publisher(-1.0)
