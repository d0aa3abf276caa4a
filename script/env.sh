#!/usr/bin/env bash
# Prepares everything quad_control needs and enters its environment; sourced by run_mission.sh and
# run_tests.sh. Idempotent and quick once done:
#   1. Debian packages (ROS 1 for /usr/bin/python3, octomap tools) when any is missing;
#   2. a venv from /usr/bin/python3 --system-site-packages with requirements.txt, rebuilt when it changes;
#   3. a catkin workspace whose src/ links to this repository, built with catkin_make;
#   4. PATH, ROS variables and the workspace's setup.bash; ROS_IP=127.0.0.1 and ROS_MASTER_URI on the loopback
#      unless set (ROS_IP or ROS_HOSTNAME, ROS_MASTER_URI).
# Variables: QC_VENV (venv folder, default /opt/quad_control/venv), QC_WS (workspace, default
# /opt/quad_control/ws-<hash of the repository path>).
# Strict mode while it runs; the caller's shell options come back at the end (a shell that sourced this file
# must not keep exiting at its first failing command).
_qc_caller_options=$(set +o)
_qc_master_uri=${ROS_MASTER_URI:-}  # the user's, before ROS's own setup scripts default it to localhost
set -euo pipefail

QC_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
QC_VENV=${QC_VENV:-/opt/quad_control/venv}
# The workspace lives outside the repository: a workspace inside it would make rosrun's executable search loop
# through src/quad_control -> the repository -> the workspace.
QC_WS=${QC_WS:-/opt/quad_control/ws-$(echo "$QC_ROOT" | sha1sum | cut -c1-10)}
export QC_ROOT QC_VENV QC_WS

QC_DEBS=(ros-core-python-dev catkin ros-message-generation python3-rostest python3-rosbag python3-tf2-ros
         python3-nav-msgs python3-geometry-msgs python3-sensor-msgs python3-rosgraph-msgs python3-tf2-msgs
         libnav-msgs-dev libgeometry-msgs-dev python3-numpy python3-scipy python3-yaml python3-matplotlib
         liboctomap-dev octomap-tools python3-venv catkin-lint ros-robot-state-publisher python3-visualization-msgs)

qc_log() { echo "[quad_control] $*" >&2; }

qc_install_debs() {
  local missing=()
  for pkg in "${QC_DEBS[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed' || missing+=("$pkg")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  qc_log "installing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}" >/dev/null
}

qc_make_venv() {
  local stamp="$QC_VENV/.requirements.sha256" want
  want=$(sha256sum "$QC_ROOT/requirements.txt" | cut -d' ' -f1)
  if [ -x "$QC_VENV/bin/python3" ] && [ "$(cat "$stamp" 2>/dev/null)" = "$want" ]; then
    return 0
  fi
  qc_log "creating the Python environment in $QC_VENV"
  rm -rf "$QC_VENV"
  mkdir -p "$(dirname "$QC_VENV")"
  /usr/bin/python3 -m venv --system-site-packages "$QC_VENV"
  "$QC_VENV/bin/python3" -m pip install -q --disable-pip-version-check -r "$QC_ROOT/requirements.txt"
  echo "$want" > "$stamp"
}

qc_build_ws() {
  mkdir -p "$QC_WS/src"
  [ -e "$QC_WS/src/quad_control" ] || ln -s "$QC_ROOT" "$QC_WS/src/quad_control"
  local stamp="$QC_WS/.build.sha256" want
  want=$(cd "$QC_ROOT" && cat CMakeLists.txt package.xml setup.py msg/*.msg | sha256sum | cut -d' ' -f1;
         ls "$QC_ROOT"/script "$QC_ROOT"/test/rostest 2>/dev/null | sha256sum | cut -d' ' -f1)
  if [ -f "$QC_WS/devel/setup.bash" ] && [ "$(cat "$stamp" 2>/dev/null)" = "$want" ]; then
    return 0
  fi
  qc_log "building the catkin workspace $QC_WS"
  # One build at a time: several shells may enter the environment at once.
  (cd "$QC_WS" && flock "$QC_WS/.build.lock" catkin_make -DPYTHON_EXECUTABLE="$QC_VENV/bin/python3" -DCMAKE_BUILD_TYPE=Release \
     -DCATKIN_ENABLE_TESTING=ON > "$QC_WS/build.log" 2>&1) || { tail -n 40 "$QC_WS/build.log" >&2; return 1; }
  echo "$want" > "$stamp"
}

qc_install_debs
qc_make_venv
# Debian's ROS lives in /usr; the venv first on PATH makes every `python3` shebang Debian's Python + pins.
export PATH="$QC_VENV/bin:/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
export ROS_PYTHON_VERSION=3
qc_build_ws
set +u
# shellcheck disable=SC1091
source "$QC_WS/devel/setup.bash"
set -u
export ROS_HOME=${ROS_HOME:-$QC_WS/ros_home}
# Loopback unless the user says otherwise: without ROS_IP/ROS_HOSTNAME the master and every node listen on all
# interfaces (rosgraph binds 0.0.0.0), and ROS has no authentication.
if [ -z "${ROS_IP:-}" ] && [ -z "${ROS_HOSTNAME:-}" ]; then export ROS_IP=127.0.0.1; fi
export ROS_MASTER_URI=${_qc_master_uri:-http://127.0.0.1:11311}
export PYTHONDONTWRITEBYTECODE=1
eval "$_qc_caller_options"
unset _qc_caller_options _qc_master_uri
