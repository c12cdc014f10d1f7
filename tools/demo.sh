#!/usr/bin/env bash
# make demo: until the end-to-end scenario lands, a smoke run: a private master, one node of this
# package, and what it serves.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck disable=SC1091
source tools/env.sh
port=$(python -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port/"
log=build/demo; mkdir -p $log
roscore -p "$port" > $log/roscore.log 2>&1 &
core=$!
trap 'kill $launch $core 2>/dev/null; wait 2>/dev/null' EXIT
for _ in $(seq 50); do rosnode list >/dev/null 2>&1 && break; sleep 0.2; done
roslaunch rosplan_multirobot world_server.launch > $log/world_server.log 2>&1 &
launch=$!
for _ in $(seq 100); do rosservice list 2>/dev/null | grep -q get_waypoints && break; sleep 0.2; done
echo "master: $ROS_MASTER_URI"
echo "node world_server serves:"
rosservice list | grep world_server | sed 's/^/  service /'
rostopic list | grep world_server | sed 's/^/  topic   /'
echo "rosservice call /world_server/get_waypoints \"names: [wp0, wp10]\":"
rosservice call /world_server/get_waypoints "names: [wp0, wp10]" | sed 's/^/  /'
