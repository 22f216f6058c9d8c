#!/usr/bin/env bash
# Install the Debian packages the hardware actor's tests need: ROS 1 (roscore, rospy, message_filters,
# geometry_msgs) for the mocap bridge, msgpack for the system Python that runs it, the AVR toolchain for
# the firmware, simavr, iproute2 (`ip netns`, veth pairs, a bridge) for the cluster test, and chromium
# for the test that opens `tether view --web` in a headless browser (playwright drives it).
# Idempotent and non-interactive: exits at once when everything is installed.
set -euo pipefail

PACKAGES=(
  ros-core python3-rospy python3-message-filters python3-geometry-msgs python3-msgpack
  gcc-avr avr-libc binutils-avr simavr libsimavr-dev libelf-dev pkg-config
  iproute2 chromium
)

missing=()
for pkg in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_system_deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  SUDO="sudo"
fi

export DEBIAN_FRONTEND=noninteractive
echo "install_system_deps: installing ${missing[*]}"
# Refresh the package lists only when they are missing or older than a day.
if [ -z "$(find /var/lib/apt/lists -maxdepth 1 -name '*_Packages' -mtime -1 2>/dev/null | head -n 1)" ]; then
  $SUDO apt-get update -q
fi
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
