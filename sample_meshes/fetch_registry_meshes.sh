#!/usr/bin/env bash
# Extracts real meshes from Debian's package libcgal-demo (data/meshes/*.off in its data.tar.gz)
# into sample_meshes/registry/. The package is downloaded with 'apt-get download' and unpacked
# with dpkg-deb, so nothing is installed and root is not needed. Uses the installed copy of
# data.tar.gz when the package is already installed. Idempotent: a complete folder is kept.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dest="$here/registry"
meshes=(lion-head mannequin-devil head man fandisk fandisk_large rotor blade anchor_dense couplingdown bunny00)

if [ -f "$dest/.complete" ]; then exit 0; fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

tarball=/usr/share/doc/libcgal-dev/data.tar.gz
if [ ! -f "$tarball" ]; then
  (cd "$work" && apt-get download libcgal-demo >/dev/null 2>&1) || {
    echo "fetch_registry_meshes: 'apt-get download libcgal-demo' failed (run 'apt-get update' first?)" >&2
    exit 1
  }
  dpkg-deb -x "$work"/libcgal-demo_*.deb "$work/pkg"
  tarball="$work/pkg/usr/share/doc/libcgal-dev/data.tar.gz"
fi
members=()
for m in "${meshes[@]}"; do members+=("data/meshes/$m.off"); done
tar -xzf "$tarball" -C "$work" "${members[@]}"
mkdir -p "$dest"
for m in "${meshes[@]}"; do cp "$work/data/meshes/$m.off" "$dest/"; done
touch "$dest/.complete"
echo "fetch_registry_meshes: ${#meshes[@]} meshes in $dest" >&2
