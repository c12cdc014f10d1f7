#!/usr/bin/env bash
# The environment of tools/env.sh for a command on a host of a multi-host run, then the command:
#   tools/env-loader.sh roslaunch --wait rosplan_multirobot robot.launch robot_name:=robot1 ...
# Also roslaunch's <machine env-loader="<repo>/tools/env-loader.sh">, which runs its remote
# roslaunch through it with ROS_MASTER_URI set (docs/deployment.md).
# This host's address: ROS_IP or ROS_HOSTNAME when set, else the source address of this host's
# route to the master (the interface the other hosts reach it on). Loopback values count as unset.
case "${ROS_HOSTNAME:-}" in localhost|127.*|::1) unset ROS_HOSTNAME;; esac
case "${ROS_IP:-}" in 127.*|::1) unset ROS_IP;; esac
if [ -z "${ROS_IP:-}" ] && [ -z "${ROS_HOSTNAME:-}" ] && [ -n "${ROS_MASTER_URI:-}" ]; then
  master_host="${ROS_MASTER_URI#*://}"
  master_host="${master_host%%[:/]*}"
  master_ip=$(getent ahostsv4 "$master_host" | awk 'NR == 1 {print $1}')
  if [ -n "$master_ip" ]; then
    src=$(ip -4 -o route get "$master_ip" 2>/dev/null | sed -n 's/.* src \([0-9.]*\).*/\1/p')
    [ -n "$src" ] && export ROS_IP="$src"
  fi
  unset master_host master_ip src
fi
# shellcheck disable=SC1091
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/env.sh"
exec "$@"
