#!/usr/bin/env bash
# armlab-ros: the independent peers its tests talk to.
#  - ROS 2: PyPI `cyclonedds` (Eclipse Cyclone DDS, C library inside the wheel) in a venv at
#    target/venv-ros/ (under target/ so git ignores it).
#  - ROS 1: Debian bookworm's own ROS Noetic-era packages: ros-core (roscore, rosmaster,
#    rostopic, rosservice), the std/sensor/trajectory/geometry/tf2 message and std_srvs service
#    definitions and their Python modules,
#    and python3-genpy to generate Python code for control_msgs/JointJog, which Debian does not
#    package (the test generates it from the message definition, see docs/ros.md).
#  - iproute2 for `ip netns` (the tests keep all traffic inside a network namespace).
# Idempotent and quick when everything is there.
set -euo pipefail
cd "$(dirname "$0")/../.."
export DEBIAN_FRONTEND=noninteractive

PKGS=(iproute2 ros-core python3-rostopic python3-rosmsg python3-genpy python3-genmsg
      ros-std-msgs python3-std-msgs ros-sensor-msgs python3-sensor-msgs
      ros-trajectory-msgs python3-trajectory-msgs ros-geometry-msgs python3-geometry-msgs
      python3-rosservice ros-std-srvs python3-std-srvs ros-tf2-msgs python3-tf2-msgs
      python3-venv)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  apt-get update -qq >/dev/null
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

VENV=target/venv-ros
if [ -x "$VENV/bin/python" ] && "$VENV/bin/python" -c "import cyclonedds.domain" >/dev/null 2>&1; then
  exit 0
fi
python3 -m venv "$VENV"
"$VENV/bin/python" -m pip install -q --disable-pip-version-check "cyclonedds>=0.10.5"
"$VENV/bin/python" -c "import cyclonedds.domain"
