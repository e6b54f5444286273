#!/usr/bin/env bash
# Run a command in the workspace's environment: the ROS Python first on PATH, the project venv, the active
# ROS 1 installation, and this workspace's devel space.
#   tools/env.sh rostest bento_controller bento_arm.test
set -eo pipefail
ws="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# catkin's setup scripts read the positional parameters: keep the command aside while sourcing them.
run_args=("$@")
set --

# The ROS 1 Python is /usr/bin/python3 on both Debian and Noetic; another python3 first on PATH
# (pyenv, conda) has no rospy.
export PATH="$ws/.venv/bin:/usr/bin:/bin:$PATH"
export VIRTUAL_ENV="$ws/.venv"
unset PYTHONHOME

if [ -f /opt/ros/noetic/setup.bash ] && [ -z "${ROS_DISTRO:-}" ]; then
  # shellcheck disable=SC1091
  source /opt/ros/noetic/setup.bash
fi
if [ -f "$ws/devel/setup.bash" ]; then
  # shellcheck disable=SC1091
  source "$ws/devel/setup.bash"
fi
# devel/setup.bash puts the ROS paths in front; keep the venv's python first so nodes see its packages.
export PATH="$ws/.venv/bin:$PATH"
export PYTHONDONTWRITEBYTECODE=1

if [ "${#run_args[@]}" -eq 0 ]; then
  exec bash
fi
exec "${run_args[@]}"
