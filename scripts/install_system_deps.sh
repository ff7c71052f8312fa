#!/usr/bin/env bash
# Installs the Debian packages that building and testing meshlab-featreg needs, when missing.
# As root it runs apt-get; otherwise it names the missing packages and exits non-zero.
set -euo pipefail

# package : a file that proves it is installed
declare -A probe=(
  [cmake]=/usr/bin/cmake
  [ninja-build]=/usr/bin/ninja
  [g++]=/usr/bin/g++
  [pkg-config]=/usr/bin/pkg-config
  [qtbase5-dev]=/usr/lib/x86_64-linux-gnu/cmake/Qt5Widgets/Qt5WidgetsConfig.cmake
  [libqt5opengl5-dev]=/usr/lib/x86_64-linux-gnu/cmake/Qt5OpenGL/Qt5OpenGLConfig.cmake
  [libeigen3-dev]=/usr/include/eigen3/Eigen/Core
  [libglew-dev]=/usr/include/GL/glew.h
  [libgtest-dev]=/usr/lib/x86_64-linux-gnu/cmake/GTest/GTestConfig.cmake
  [xz-utils]=/usr/bin/xz
)
# Only for the GUI test (make gui-test), which builds a Debian sid root with MeshLab desktop and
# so runs as root anyway, and for the C++ style check (tests/test_style.py): installed when this
# script runs as root, not required otherwise.
declare -A optional=(
  [debootstrap]=/usr/sbin/debootstrap
  [clang-format]=/usr/bin/clang-format
)
missing=()
for pkg in "${!probe[@]}"; do
  [ -e "${probe[$pkg]}" ] || missing+=("$pkg")
done
# python3 -m venv needs ensurepip (Debian splits it into python3-venv).
if ! python3 -c 'import ensurepip' >/dev/null 2>&1; then missing+=(python3-venv); fi

if [ "$(id -u)" -ne 0 ]; then
  [ ${#missing[@]} -eq 0 ] && exit 0
  echo "meshlab-featreg needs these Debian packages: ${missing[*]}" >&2
  echo "install them with: sudo apt-get install ${missing[*]}" >&2
  exit 1
fi
for pkg in "${!optional[@]}"; do
  [ -e "${optional[$pkg]}" ] || missing+=("$pkg")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "installing: ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
