#!/usr/bin/env bash
# make demo: simulation 1 (launch/sim1.launch: 2 robots, 2 doors) headless at a high real-time factor on a
# private master, recorded to a rosbag, analysed by `python -m rosplan_multirobot.analysis`
# (metrics.json, Gantt / trajectory / distance plots); prints the summary and where things are.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck disable=SC1091
source tools/env.sh
rtf=${DEMO_REAL_TIME_FACTOR:-6}
port=$(python -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port/"
run="$PWD/build/demo/sim1-$(date +%Y%m%d-%H%M%S)-$$"
mkdir -p "$run"
roscore -p "$port" > "$run/roscore.log" 2>&1 &
core=$!
trap 'kill $core 2>/dev/null; wait 2>/dev/null' EXIT
for _ in $(seq 100); do rosnode list >/dev/null 2>&1 && break; sleep 0.2; done
echo "sim1 at ${rtf}x real time (master $ROS_MASTER_URI, logs in $run) ..."
start=$(date +%s)
# the mission runner is required: when the mission ends it exits, which ends the launch and the bag
timeout 300 roslaunch rosplan_multirobot sim1.launch real_time_factor:="$rtf" record:=true \
  bag:="$run/sim1.bag" result_file:="$run/result.json" > "$run/launch.log" 2>&1 || true
echo "run took $(( $(date +%s) - start )) s wall; mission: $(cat "$run/result.json" 2>/dev/null || echo 'no result (see launch.log)')"
if [ ! -f "$run/sim1.bag" ]; then echo "no bag was written (see $run/launch.log)"; exit 1; fi
python -m rosplan_multirobot.analysis "$run/sim1.bag" --out "$run/analysis" --world worlds/doors.yaml
ln -sfn "$run" build/demo/latest
echo "bag: $run/sim1.bag"
echo "plots and metrics: $run/analysis/ (also build/demo/latest)"
