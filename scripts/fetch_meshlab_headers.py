#!/usr/bin/env python3
"""Provide the MeshLab 2025.07 source headers that the plugin is compiled against.

Prints the path of a MeshLab source tree (the folder holding ``src/common`` and
``src/vcglib``) on standard output, and nothing else there.

Order of sources:

1. ``MESHLAB_SRC``: an existing MeshLab source tree chosen by the user.
2. The cache ``.cache/meshlab-2025.07`` in the repository, when a previous run
   completed it (a marker file is written last, so a partial tree is never used).
3. Debian's ``meshlab_2025.07~dfsg.orig.tar.xz`` from the Debian mirror that this
   machine's apt is configured with (read at run time), checked against its
   sha256; a corrupt or partial download is deleted and retried.
4. A shallow clone of MeshLab's public repository at tag ``MeshLab-2025.07`` with
   its vcglib submodule.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
import urllib.request
from pathlib import Path

TARBALL = "meshlab_2025.07~dfsg.orig.tar.xz"
TARBALL_SHA256 = "d22c98d362f2a284e481af8dbfc272b2222f5b9c67b3cf8bec57d1c3161886f4"
POOL_PATH = "pool/main/m/meshlab/"
GIT_URL = "https://github.com/cnr-isti-vclab/meshlab.git"
GIT_TAG = "MeshLab-2025.07"
MARKER = ".featreg-complete"

REPO = Path(__file__).resolve().parent.parent
CACHE = Path(os.environ.get("FEATREG_CACHE", REPO / ".cache"))
TREE = CACHE / "meshlab-2025.07"


def log(msg: str) -> None:
    print(f"[meshlab headers] {msg}", file=sys.stderr)


def is_meshlab_tree(path: Path) -> bool:
    """True when ``path`` holds the headers the plugin includes."""
    return (path / "src/common/plugins/interfaces/filter_plugin.h").is_file() and (
        path / "src/vcglib/vcg/complex/complex.h"
    ).is_file()


def debian_mirrors() -> list[str]:
    """Base URLs of the Debian archives that apt is configured with (security archives last)."""
    urls: list[str] = []
    files = sorted(Path("/etc/apt/sources.list.d").glob("*.sources"))
    for f in files:
        for block in f.read_text(errors="replace").split("\n\n"):
            lines = [ln for ln in block.splitlines() if not ln.lstrip().startswith("#")]
            text = "\n".join(lines)
            m = re.search(r"^URIs:\s*(.+)$", text, re.M)
            if m and re.search(r"^Types:.*\bdeb\b", text, re.M):
                urls += m.group(1).split()
    for f in [Path("/etc/apt/sources.list"), *sorted(Path("/etc/apt/sources.list.d").glob("*.list"))]:
        if f.is_file():
            for ln in f.read_text(errors="replace").splitlines():
                m = re.match(r"^\s*deb\s+(\[[^\]]*\]\s+)?(\S+)", ln)
                if m:
                    urls.append(m.group(2))
    seen: list[str] = []
    for u in urls:
        u = u.rstrip("/") + "/"
        if u.startswith(("http://", "https://")) and u not in seen:
            seen.append(u)
    return sorted(seen, key=lambda u: "security" in u)


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def download(url: str, dest: Path) -> None:
    tmp = dest.with_suffix(".part")
    with urllib.request.urlopen(url, timeout=60) as r, open(tmp, "wb") as f:
        shutil.copyfileobj(r, f)
    tmp.replace(dest)


def from_debian() -> bool:
    CACHE.mkdir(parents=True, exist_ok=True)
    tarball = CACHE / TARBALL
    for mirror in debian_mirrors():
        url = mirror + POOL_PATH + TARBALL.replace("~", "%7E")
        for attempt in range(1, 4):
            try:
                if not tarball.is_file() or sha256(tarball) != TARBALL_SHA256:
                    tarball.unlink(missing_ok=True)
                    log(f"downloading {TARBALL} from the configured Debian mirror (attempt {attempt})")
                    download(url, tarball)
                if sha256(tarball) != TARBALL_SHA256:
                    log("checksum mismatch: deleting the download and retrying")
                    tarball.unlink(missing_ok=True)
                    time.sleep(attempt)
                    continue
                extract(tarball)
                return True
            except (OSError, tarfile.TarError, EOFError) as e:  # network, disk or truncated archive
                log(f"failed: {e}")
                tarball.unlink(missing_ok=True)
                time.sleep(attempt)
    return False


def extract(tarball: Path) -> None:
    staging = Path(tempfile.mkdtemp(dir=CACHE, prefix="extract-"))
    try:
        with tarfile.open(tarball) as tf:
            tf.extractall(staging, filter="data") if hasattr(tarfile, "data_filter") else tf.extractall(
                staging
            )
        tops = [p for p in staging.iterdir() if p.is_dir()]
        if len(tops) != 1 or not is_meshlab_tree(tops[0]):
            raise tarfile.TarError("the archive does not hold a MeshLab source tree")
        install_tree(tops[0])
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def install_tree(src: Path) -> None:
    shutil.rmtree(TREE, ignore_errors=True)
    src.rename(TREE)
    (TREE / MARKER).write_text("ok\n")


def from_git() -> bool:
    if shutil.which("git") is None:
        return False
    CACHE.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=CACHE, prefix="clone-"))
    try:
        log(f"cloning MeshLab at tag {GIT_TAG}")
        subprocess.run(
            [
                "git",
                "clone",
                "-q",
                "--depth",
                "1",
                "--branch",
                GIT_TAG,
                "--recurse-submodules",
                "--shallow-submodules",
                GIT_URL,
                str(staging / "meshlab"),
            ],
            check=True,
            stdout=sys.stderr,
        )
        if not is_meshlab_tree(staging / "meshlab"):
            return False
        install_tree(staging / "meshlab")
        return True
    except subprocess.CalledProcessError as e:
        log(f"git clone failed: {e}")
        return False
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def main() -> int:
    env = os.environ.get("MESHLAB_SRC")
    if env:
        if not is_meshlab_tree(Path(env)):
            log(f"MESHLAB_SRC={env} is not a MeshLab source tree (no src/common and src/vcglib)")
            return 1
        print(Path(env).resolve())
        return 0
    if (TREE / MARKER).is_file() and is_meshlab_tree(TREE):
        print(TREE)
        return 0
    if from_debian() or from_git():
        print(TREE)
        return 0
    log(
        "could not obtain the MeshLab 2025.07 headers: set MESHLAB_SRC to a MeshLab 2025.07 "
        "source tree (with src/vcglib), or give this machine access to a Debian mirror or to git"
    )
    return 1


if __name__ == "__main__":
    sys.exit(main())
