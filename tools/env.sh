# Source me: the one environment for building, testing and running rosplan_multirobot.
#   source tools/env.sh
# Uses Debian's ROS 1 through the project venv, keeps ROS_HOME inside build/, and never touches
# the default master port 11311 (ROS_PORT, default 11511, for masters started by our tools).
# One host (the default): everything on loopback, ROS_HOSTNAME=127.0.0.1, the master on
# 127.0.0.1:ROS_PORT. Several hosts (docs/deployment.md): set this host's own ROS_IP (or
# ROS_HOSTNAME) first, and on robot hosts ROS_MASTER_URI (the server's master); both are kept,
# and ROS_MASTER_URI defaults to this host's address and ROS_PORT.
case $- in *u*) _rmr_nounset=1; set +u;; *) _rmr_nounset=;; esac  # ROS setup files use unset variables
_rmr_root="$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")/.." && pwd)"
export RMR_ROOT="$_rmr_root"
export ROS_HOME="$_rmr_root/build/ros_home"
export ROS_LOG_DIR="$ROS_HOME/log"
export ROS_PORT="${ROS_PORT:-11511}"
_rmr_is_loopback() { case "$1" in ""|localhost|127.*|::1) return 0;; *) return 1;; esac; }
_rmr_addr="${ROS_HOSTNAME:-}"
if _rmr_is_loopback "$_rmr_addr"; then
  # a loopback ROS_HOSTNAME (e.g. from an earlier sourcing) would win over ROS_IP
  _rmr_addr="${ROS_IP:-}"
  _rmr_is_loopback "$_rmr_addr" || unset ROS_HOSTNAME
fi
if _rmr_is_loopback "$_rmr_addr"; then
  unset ROS_IP
  export ROS_HOSTNAME=127.0.0.1
  export ROS_MASTER_URI="http://127.0.0.1:${ROS_PORT}/"
else
  _rmr_master="${ROS_MASTER_URI:-}"
  _rmr_master_host="${_rmr_master#*://}"
  _rmr_master_host="${_rmr_master_host%%[:/]*}"
  if [ -z "$_rmr_master" ] || _rmr_is_loopback "$_rmr_master_host"; then
    export ROS_MASTER_URI="http://${_rmr_addr}:${ROS_PORT}/"
  fi
  unset _rmr_master _rmr_master_host
fi
unset -f _rmr_is_loopback
unset _rmr_addr
export ROS_TEST_RESULTS_DIR="$_rmr_root/build/test_results"
export PYTHONDONTWRITEBYTECODE=1
export MPLBACKEND=Agg
mkdir -p "$ROS_LOG_DIR"
if [ -f "$_rmr_root/.venv/bin/activate" ]; then
  # shellcheck disable=SC1091
  VIRTUAL_ENV_DISABLE_PROMPT=1 . "$_rmr_root/.venv/bin/activate"
fi
if [ -f "$_rmr_root/build/ws/devel/setup.bash" ]; then
  # setup.bash resets ROS_MASTER_URI only when unset; keep ours
  _rmr_uri="$ROS_MASTER_URI"
  # shellcheck disable=SC1091
  . "$_rmr_root/build/ws/devel/setup.bash"
  export ROS_MASTER_URI="$_rmr_uri"
  unset _rmr_uri
fi
# after devel/setup.bash, whose ros_environment hook sets ROS_ETC_DIR to /etc/ros: a roscore.xml
# with rosout on the loopback (tools/build.sh writes it)
if [ -f "$_rmr_root/build/ros_etc/roscore.xml" ]; then export ROS_ETC_DIR="$_rmr_root/build/ros_etc"; fi
unset _rmr_root
[ -n "$_rmr_nounset" ] && set -u
unset _rmr_nounset
