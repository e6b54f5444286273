#!/usr/bin/env bash
# Idempotent set-up of the workspace: ROS 1, the project venv, and the catkin build.
#
# - ROS Noetic in /opt/ros/noetic is used when present (lab machines, Ubuntu 20.04); only ROS packages the
#   stack needs and that are missing are installed from the ROS apt repository.
# - Otherwise, on Debian, ROS 1 comes from Debian's own packages.
# - PyPI-only dependencies go into .venv (made from the ROS Python with --system-site-packages), never into
#   the system Python. apt runs through sudo when the user is not root.
set -euo pipefail

ws="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ws"
ros_python=/usr/bin/python3

log() { printf '[setup] %s\n' "$*"; }
die() { printf '[setup] ERROR: %s\n' "$*" >&2; exit 1; }

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null 2>&1 || die "not root and sudo is missing: run make setup as root, or install sudo"
  sudo_cmd=(sudo)
fi

apt_updated=0
apt_install() {
  local missing=()
  local pkg
  for pkg in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
      missing+=("$pkg")
    fi
  done
  if [ "${#missing[@]}" -eq 0 ]; then
    log "apt: all ${#@} packages present"
    return
  fi
  command -v apt-get >/dev/null 2>&1 || die "apt-get not found; install these packages by hand: ${missing[*]}"
  log "apt: installing ${missing[*]}"
  if [ "$apt_updated" -eq 0 ]; then
    "${sudo_cmd[@]}" apt-get update -q || die "apt-get update failed"
    apt_updated=1
  fi
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}" \
    || die "apt-get install failed for: ${missing[*]}"
}

# Python libraries that must match the ROS Python's numpy ABI come from the distribution.
common_packages=(python3-venv python3-pip python3-numpy python3-scipy python3-matplotlib python3-serial python3-yaml
  python3-jsonschema)

if [ -f /opt/ros/noetic/setup.bash ]; then
  log "ROS: using the existing ROS Noetic installation in /opt/ros/noetic"
  apt_install "${common_packages[@]}" \
    ros-noetic-catkin ros-noetic-rospy ros-noetic-rosbag ros-noetic-roslaunch ros-noetic-rostest \
    ros-noetic-message-generation ros-noetic-message-runtime ros-noetic-dynamic-reconfigure \
    ros-noetic-std-msgs ros-noetic-sensor-msgs ros-noetic-diagnostic-msgs ros-noetic-std-srvs \
    ros-noetic-rosbash ros-noetic-cv-bridge python3-opencv \
    python3-distributed
elif [ -f /etc/debian_version ] && grep -qE '^(12|bookworm)' /etc/debian_version; then
  log "ROS: no ROS installation found; using Debian bookworm's ROS 1 packages"
  apt_install "${common_packages[@]}" \
    ros-core-dev catkin python3-catkin python3-catkin-pkg python3-rospy python3-rosbag python3-roslaunch \
    python3-rostest python3-rosunit python3-rosnode python3-rostopic python3-rosservice python3-rosparam \
    python3-dynamic-reconfigure libdynamic-reconfigure-config-init-mutex-dev ros-message-generation \
    ros-message-runtime python3-std-msgs python3-sensor-msgs python3-diagnostic-msgs python3-std-srvs \
    ros-std-srvs rosbash python3-opencv python3-cv-bridge \
    python3-distributed
else
  die "no ROS 1 installation found (expected /opt/ros/noetic/setup.bash) and this is not Debian bookworm; \
install ROS Noetic (Ubuntu 20.04) and run make setup again"
fi

[ -x "$ros_python" ] || die "$ros_python not found: the ROS 1 Python is required"
"$ros_python" -c 'import sys; assert sys.version_info >= (3, 8)' || die "$ros_python is older than Python 3.8"

# The venv sits on top of the ROS Python so that rospy, rosbag and numpy are the system's.
venv="$ws/.venv"
if [ -x "$venv/bin/python" ] && ! "$venv/bin/python" -c 'import rospy, numpy' >/dev/null 2>&1; then
  log "venv: $venv is broken (cannot import rospy/numpy); recreating it"
  rm -rf "$venv"
fi
if [ ! -x "$venv/bin/python" ]; then
  log "venv: creating $venv from $ros_python --system-site-packages"
  "$ros_python" -m venv --system-site-packages "$venv" || die "could not create the venv (is python3-venv installed?)"
fi
touch "$venv/CATKIN_IGNORE"
req_hash="$(cat requirements.txt tools/requirements-nodeps.txt | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$venv/.requirements.sha256" 2>/dev/null)" != "$req_hash" ]; then
  log "venv: installing the pinned PyPI dependencies from requirements.txt"
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r requirements.txt \
    || die "pip could not install requirements.txt into $venv"
  "$venv/bin/python" -m pip install -q --disable-pip-version-check --no-deps -r tools/requirements-nodeps.txt \
    || die "pip could not install tools/requirements-nodeps.txt into $venv"
  echo "$req_hash" > "$venv/.requirements.sha256"
else
  log "venv: requirements.txt unchanged; nothing to install"
fi

log "build: catkin_make --source ."
mkdir -p build
touch build/CATKIN_IGNORE
tools/env.sh catkin_make --source . -DPYTHON_EXECUTABLE="$venv/bin/python3" -DCATKIN_ENABLE_TESTING=ON \
  -DCMAKE_BUILD_TYPE=Release > build/catkin_make.log 2>&1 \
  || { tail -n 40 build/catkin_make.log >&2; die "catkin_make failed (full log: build/catkin_make.log)"; }
touch devel/CATKIN_IGNORE
log "done: run commands in the workspace with tools/env.sh <command>, or source devel/setup.bash"
