#!/usr/bin/env python3
"""Every socket the listed nodes listen on is bound to the loopback when ROS_HOSTNAME / ROS_IP
name it (rospy's rule; roscpp nodes need this package's bind shim to follow it)."""
import os
import unittest
import xmlrpc.client

import rosgraph
import rospy

import rostest


def listening(pid):
    """(address hex, port) of the TCP sockets process pid listens on (IPv4 and IPv6)."""
    inodes = set()
    for fd in os.listdir("/proc/%d/fd" % pid):
        try:
            target = os.readlink("/proc/%d/fd/%s" % (pid, fd))
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    out = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as f:
            for line in f.readlines()[1:]:
                fields = line.split()
                local, state, inode = fields[1], fields[3], fields[9]
                if state == "0A" and inode in inodes:      # LISTEN
                    address, port = local.split(":")
                    out.append((address, int(port, 16)))
    return out


LOOPBACK = {"0100007F", "00000000000000000000000001000000"}


class BindLoopback(unittest.TestCase):
    def test_the_nodes_listen_on_the_loopback_only(self):
        rospy.init_node("test_bind_loopback")
        host = os.environ.get("ROS_HOSTNAME", os.environ.get("ROS_IP", ""))
        self.assertTrue(host.startswith("127.") or host == "localhost", host)
        master = rosgraph.Master(rospy.get_name())
        for node in rospy.get_param("~nodes").split():
            deadline = rospy.get_time() + 30
            while True:
                try:
                    uri = master.lookupNode(node)
                    break
                except rosgraph.MasterError:
                    self.assertLess(rospy.get_time(), deadline, "%s never came up" % node)
                    rospy.sleep(0.5)
            _, _, pid = xmlrpc.client.ServerProxy(uri).getPid(rospy.get_name())
            sockets = listening(pid)
            while len(sockets) < 2 and rospy.get_time() < deadline:   # TCPROS may open later
                rospy.sleep(0.2)
                sockets = listening(pid)
            self.assertGreaterEqual(len(sockets), 2, node)      # XML-RPC and TCPROS at least
            self.assertEqual([s for s in sockets if s[0] not in LOOPBACK], [], node)


if __name__ == "__main__":
    rostest.rosrun("rosplan_multirobot", "test_bind_loopback", BindLoopback)
