#!/usr/bin/env bash
# The GUI test (make gui-test): the plugin in the real MeshLab 2025.07 desktop program, under
# Xvfb inside a Debian sid root (scripts/gui_root.sh builds or reuses it and mounts it for the run).
#
# Skipped, with a one-line reason written to out/gui/SKIPPED (make test prints it at the end),
# when the machine cannot run it: not root, or no debootstrap. When CI is set it must run.
# Arguments go to tests/gui/meshlab_desktop.py (e.g. --docs docs/images to refresh the README's pictures).
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=out/gui
mkdir -p "$OUT"
rm -f "$OUT/SKIPPED"

reason=
if [ "$(id -u)" -ne 0 ]; then
  reason="not root (building and mounting the MeshLab root needs root)"
elif ! command -v debootstrap >/dev/null 2>&1; then
  reason="debootstrap is not installed (as root: apt-get install debootstrap, or make system-deps)"
fi
if [ -n "$reason" ]; then
  if [ -n "${CI:-}" ]; then
    echo "GUI test cannot run, and CI is set: $reason" >&2
    exit 1
  fi
  echo "GUI test skipped: $reason" | tee "$OUT/SKIPPED"
  exit 0
fi

start=$(date +%s)
status=0
scripts/gui_root.sh run .venv/bin/python -P tests/gui/meshlab_desktop.py --out "$OUT" "$@" || status=$?
echo "[gui test] $(( $(date +%s) - start )) s in all, including the MeshLab root"
exit "$status"
