#!/usr/bin/env bash
# make build: a catkin workspace in build/ws whose src/ links to this repository, built with the
# venv's python so catkin's node relays run in the venv.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
# the source space is hidden (.src): roslaunch and rostest walk the package tree following
# symlinks and skip only dot-folders, so a visible link back to the root would loop forever
mkdir -p build/ws/.src
[ -L build/ws/.src/rosplan_multirobot ] || ln -sfn "$root" build/ws/.src/rosplan_multirobot
# ROSPlan's packages (upstream/<name>, the message packages and the node-name packages) each get
# a link of their own beside the root's: catkin and rospack stop descending at the root's
# package.xml, so packages nested in it are found only through these links (a user's workspace
# does the same: docs/rosplan-compatibility.md). Links left by a package since removed go.
for link in build/ws/.src/*; do if [ -L "$link" ] && [ ! -e "$link" ]; then rm -f "$link"; fi; done
for pkg in upstream/*/package.xml; do
  name=$(basename "$(dirname "$pkg")")
  ln -sfn "$root/upstream/$name" "build/ws/.src/$name"
done
# shellcheck disable=SC1091
source tools/env.sh
# one build at a time; re-run cmake when the set of messages, services or scripts changed
exec 9>build/.build.lock
flock 9
listing=$( (ls msg srv action scripts src_cpp src_c test/rostest launch 2>/dev/null
  find upstream -type f -not -name '*.md' 2>/dev/null | sort
  cat CMakeLists.txt package.xml setup.py upstream/*/CMakeLists.txt upstream/*/package.xml) | sha1sum | cut -d' ' -f1)
force=()
if [ "$(cat build/.cmake-inputs 2>/dev/null)" != "$listing" ]; then force=(--force-cmake); fi
cd build/ws
catkin_make --source .src "${force[@]}" -DPYTHON_EXECUTABLE="$root/.venv/bin/python" -DCATKIN_ENABLE_TESTING=ON \
  -DCMAKE_BUILD_TYPE=Release -j2 > "$root/build/catkin_make.log" 2>&1 || {
  tail -40 "$root/build/catkin_make.log"; echo "build: catkin_make failed (full log: build/catkin_make.log)"; exit 1; }
echo "$listing" > "$root/build/.cmake-inputs"
# ROS_ETC_DIR (tools/env.sh): Debian's /etc/ros, with a roscore.xml whose rosout binds as rospy
# does (the loopback when the host is local) through the shim built above
shim="$root/build/ws/devel/lib/libloopback_bind.so"
mkdir -p "$root/build/ros_etc"
cp -r /etc/ros/. "$root/build/ros_etc/"
sed "s#<node pkg=\"rosout\" type=\"rosout\" name=\"rosout\" respawn=\"true\"/>#<node pkg=\"rosout\" type=\"rosout\" name=\"rosout\" respawn=\"true\" launch-prefix=\"env LD_PRELOAD=$shim\"/>#" \
  /etc/ros/roscore.xml > "$root/build/ros_etc/roscore.xml"
grep -q loopback_bind "$root/build/ros_etc/roscore.xml" || { echo "build: could not write build/ros_etc/roscore.xml"; exit 1; }
echo "build: ok (workspace build/ws)"
