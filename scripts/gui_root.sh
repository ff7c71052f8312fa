#!/usr/bin/env bash
# A Debian sid root holding MeshLab 2025.07 desktop, for the GUI test (tests/gui/).
#
#   scripts/gui_root.sh ensure         build the root, or reuse it when complete; prints its path
#   scripts/gui_root.sh run CMD ARG..  ensure, mount proc, dev and sys into the root, run CMD on the
#                                      host with FEATREG_GUI_ROOT set, then stop every process
#                                      left inside the root and unmount (also on failure, Ctrl-C
#                                      and SIGTERM); exits with CMD's status
#   scripts/gui_root.sh clean          unmount leftovers and delete the root
#
# The root is .cache/gui-root (FEATREG_GUI_ROOT overrides). It is reused when its completion
# marker names the same package list and MeshLab answers from inside it; otherwise it is deleted
# (after unmounting anything left mounted in it) and built again: debootstrap --variant=minbase,
# then apt-get. The Debian mirror is read from this machine's apt configuration at run time
# (FEATREG_DEBIAN_MIRROR overrides). Needs root and debootstrap.
set -euo pipefail

REPO=$(cd "$(dirname "$0")/.." && pwd)
ROOT=${FEATREG_GUI_ROOT:-$REPO/.cache/gui-root}
MESHLAB_VERSION=2025.07~dfsg-4
# meshlab's plugins need the five libraries after it (without them MeshLab opens with "Unable to
# load plugins"); the rest runs it headless and reads its screen.
PACKAGES=(meshlab="$MESHLAB_VERSION" lib3ds-1-3 libmuparser2v5 libopenctm1 libqhull-r8.0 libgomp1
          xvfb xauth xdotool imagemagick libgl1-mesa-dri tesseract-ocr tesseract-ocr-eng)
SPEC="${PACKAGES[*]}"
MARKER=.featreg-gui-root-complete
BOOTSTRAPPED=.featreg-debootstrap-complete

log() { echo "[gui root] $*" >&2; }
die() { echo "[gui root] error: $*" >&2; exit 1; }

# The first plain (non-security) Debian archive in the host's apt sources, deb822 or one-line.
debian_mirror() {
  if [ -n "${FEATREG_DEBIAN_MIRROR:-}" ]; then echo "${FEATREG_DEBIAN_MIRROR%/}"; return; fi
  local f urls=()
  shopt -s nullglob
  for f in /etc/apt/sources.list.d/*.sources; do
    # one block per paragraph; keep the URIs of blocks whose Types include deb
    while read -r u; do urls+=("$u"); done < <(awk '
      BEGIN { RS = ""; FS = "\n" }
      { deb = 0; uris = "";
        for (i = 1; i <= NF; i++) {
          if ($i ~ /^[ \t]*#/) continue;
          if ($i ~ /^Types:/ && $i ~ /[ \t]deb([ \t]|$)/) deb = 1;
          if ($i ~ /^URIs:/) { uris = $i; sub(/^URIs:[ \t]*/, "", uris) }
        }
        if (deb && uris != "") { n = split(uris, u, /[ \t]+/); for (j = 1; j <= n; j++) print u[j] } }' "$f")
  done
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    while read -r u; do urls+=("$u"); done < <(sed -nE 's/^[[:space:]]*deb[[:space:]]+(\[[^]]*\][[:space:]]+)?([^[:space:]]+).*/\2/p' "$f")
  done
  shopt -u nullglob
  local u
  for u in "${urls[@]}"; do
    case "$u" in *security*) continue ;; http://*|https://*) echo "${u%/}"; return ;; esac
  done
  die "no Debian archive found in /etc/apt/sources.list or /etc/apt/sources.list.d/*.sources (set FEATREG_DEBIAN_MIRROR)"
}

# Mount points below the root, deepest first.
mounts_below() {
  awk -v r="$ROOT" '$2 == r || index($2, r "/") == 1 { print $2 }' /proc/self/mounts | sort -r
}

unmount_all() {
  local m
  for m in $(mounts_below); do
    umount "$m" 2>/dev/null || umount -l "$m" 2>/dev/null || log "could not unmount $m"
  done
}

mount_all() {
  mkdir -p "$ROOT/proc" "$ROOT/dev" "$ROOT/sys"
  mountpoint -q "$ROOT/proc" || mount -t proc proc "$ROOT/proc"
  if ! mountpoint -q "$ROOT/dev"; then
    mount --rbind /dev "$ROOT/dev"
    mount --make-rslave "$ROOT/dev"  # unmounting must not propagate to the host's /dev
  fi
  mountpoint -q "$ROOT/sys" || mount -t sysfs sysfs "$ROOT/sys"
}

# Processes whose root directory is the chroot (started by this script's commands), by id.
stop_processes_inside() {
  local sig pid root any
  for sig in TERM KILL; do
    any=0
    for pid in $(ls /proc | grep -E '^[0-9]+$'); do
      root=$(readlink "/proc/$pid/root" 2>/dev/null) || continue
      if [ "$root" = "$ROOT" ]; then kill -s "$sig" "$pid" 2>/dev/null && any=1; fi
    done
    [ "$any" = 1 ] || return 0
    sleep 1
  done
}

release() {
  stop_processes_inside
  unmount_all
}

is_complete() {
  [ -f "$ROOT/$MARKER" ] && [ "$(cat "$ROOT/$MARKER")" = "$SPEC" ] || return 1
  local v
  v=$(chroot "$ROOT" dpkg-query -W -f='${Version}' meshlab 2>/dev/null) || return 1
  [ "$v" = "$MESHLAB_VERSION" ] || return 1
  # inside the root: some of these are links through its /etc/alternatives
  in_root sh -c 'for b in meshlab Xvfb xdotool import tesseract; do [ -x /usr/bin/$b ] || exit 1; done'
}

in_root() { chroot "$ROOT" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root \
              DEBIAN_FRONTEND=noninteractive LC_ALL=C.UTF-8 "$@"; }

build() {
  [ "$(id -u)" -eq 0 ] || die "building the MeshLab root needs root (debootstrap, chroot, mount)"
  command -v debootstrap >/dev/null || die "debootstrap is missing (apt-get install debootstrap)"
  local mirror
  mirror=$(debian_mirror)
  trap release EXIT
  trap 'exit 130' INT
  trap 'exit 143' TERM
  if [ ! -f "$ROOT/$BOOTSTRAPPED" ]; then
    unmount_all
    [ -z "$(mounts_below)" ] || die "something is still mounted below $ROOT; not deleting it"
    rm -rf "$ROOT"
    mkdir -p "$(dirname "$ROOT")"
    log "debootstrap sid from the configured Debian mirror into $ROOT"
    debootstrap --variant=minbase sid "$ROOT" "$mirror" >"$ROOT.debootstrap.log" 2>&1 || {
      tail -20 "$ROOT.debootstrap.log" >&2; die "debootstrap failed (log: $ROOT.debootstrap.log)"; }
    rm -f "$ROOT.debootstrap.log"
    touch "$ROOT/$BOOTSTRAPPED"
  fi
  rm -f "$ROOT/$MARKER"
  # The mirror's sid Release file can be past its Valid-Until date.
  echo 'Acquire::Check-Valid-Until "false";' >"$ROOT/etc/apt/apt.conf.d/99featreg-no-valid-until"
  echo "deb $mirror sid main" >"$ROOT/etc/apt/sources.list"
  # no daemons may start inside the root
  printf '#!/bin/sh\nexit 101\n' >"$ROOT/usr/sbin/policy-rc.d" && chmod +x "$ROOT/usr/sbin/policy-rc.d"
  mount_all
  log "apt-get install ${PACKAGES[*]}"
  in_root apt-get update -qq || die "apt-get update failed inside $ROOT"
  local have
  have=$(in_root apt-cache madison meshlab | awk '{print $3}' | tr '\n' ' ')
  case " $have " in
    *" $MESHLAB_VERSION "*) ;;
    *) die "the Debian mirror no longer has meshlab $MESHLAB_VERSION (it has: ${have:-none}); a
       different MeshLab refuses a plugin built against the 2025.07 headers. Point
       FEATREG_DEBIAN_MIRROR at an archive (e.g. a snapshot) that has meshlab $MESHLAB_VERSION." ;;
  esac
  in_root apt-get install -y -qq --no-install-recommends "${PACKAGES[@]}" >"$ROOT/var/log/featreg-apt.log" 2>&1 || {
    tail -20 "$ROOT/var/log/featreg-apt.log" >&2; die "apt-get install failed inside $ROOT"; }
  in_root apt-get clean
  release
  trap - EXIT INT TERM
  echo "$SPEC" >"$ROOT/$MARKER"
  is_complete || die "the root at $ROOT is still incomplete after installing"
  log "ready"
}

# Builds or completes the root in a child bash (so that its traps and `set -e` are its own); when
# completing a bootstrapped root fails (e.g. an interrupted apt-get left it broken), starts again
# from debootstrap once.
ensure() {
  if is_complete; then return 0; fi
  if [ -f "$ROOT/$BOOTSTRAPPED" ]; then
    log "the root at $ROOT is incomplete or outdated: completing it"
    if bash "$0" _build; then return 0; fi
    log "completing it failed: building it again from scratch"
    rm -f "$ROOT/$BOOTSTRAPPED"
  fi
  bash "$0" _build
}

cmd=${1:-ensure}
case "$cmd" in
  ensure)
    ensure
    echo "$ROOT"
    ;;
  _build) build ;;
  run)
    shift
    [ $# -gt 0 ] || die "usage: $0 run CMD [ARG...]"
    ensure
    child=
    on_exit() {
      local rc=$?
      if [ -n "$child" ]; then kill -s TERM "$child" 2>/dev/null || true; wait "$child" 2>/dev/null || true; fi
      release
      exit "$rc"
    }
    trap on_exit EXIT
    trap 'exit 130' INT
    trap 'exit 143' TERM
    mount_all
    # In the background so that a signal reaches the trap at once, not when CMD ends.
    FEATREG_GUI_ROOT=$ROOT "$@" &
    child=$!
    set +e
    wait "$child"
    rc=$?
    set -e
    child=
    exit "$rc"
    ;;
  clean)
    release
    [ -z "$(mounts_below)" ] || die "something is still mounted below $ROOT; not deleting it"
    rm -rf "$ROOT"
    ;;
  *) die "unknown command $cmd (ensure, run, clean)" ;;
esac
