#!/bin/sh
# Install what the build, the demo and the tests need on Debian 12, only the
# packages that are missing (idempotent). Python packages go into the
# project's own virtual environment (build/venv) from the Makefile.
set -eu

PKGS="build-essential pkg-config python3 python3-venv python3-pip clang llvm \
libclang-rt-14-dev valgrind libcmocka-dev libpng-dev libosmesa6-dev \
gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm qemu-user \
gcc-arm-linux-gnueabihf libc6-dev-armhf-cross \
libusb-1.0-0-dev libgpiod-dev gpiod libsdl2-dev xvfb x11-apps imagemagick"
# Extra packages a caller can ask for (cross builds, ports), e.g. MBC_EXTRA_PKGS="qemu-user".
PKGS="$PKGS ${MBC_EXTRA_PKGS:-}"

# The armhf test run links cmocka for 32-bit ARM (Debian multiarch).
FOREIGN="libcmocka-dev:armhf"

missing=""
for p in $PKGS; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
for p in $FOREIGN; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0

echo "install-deps: installing:$missing"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
dpkg --print-foreign-architectures | grep -qx armhf || $SUDO dpkg --add-architecture armhf
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing
