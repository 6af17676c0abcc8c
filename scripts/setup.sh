#!/usr/bin/env bash
# Installs every Debian 12 package fusionmap needs to build, test and run.
# Safe to run again: it skips apt when everything is already installed.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev
  nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev
  libbz2-dev liblz4-dev libpng-dev
  libopencv-dev libceres-dev libsqlite3-dev
  gnuplot-nox chromium fonts-dejavu-core libjs-three
  clang libclang-rt-14-dev lld
)
# The ROS 1 node fusionmap_node and its integration test (Debian's ROS 1: roscpp, a master,
# rosbag, rosparam; about 110 packages, 220 MB). FUSIONMAP_ROS=OFF skips them, and build.sh then
# builds without the node.
if [ "${FUSIONMAP_ROS:-ON}" != "OFF" ]; then
  PACKAGES+=(libroscpp-dev libnav-msgs-dev libtf2-ros-dev libtopic-tools-dev libdiagnostic-msgs-dev libsensor-msgs-dev libstd-srvs-dev catkin
             python3-rosmaster python3-rosbag python3-rosparam python3-roslaunch)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
