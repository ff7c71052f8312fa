"""Driving X programs that run inside a chroot: a virtual X server (Xvfb), windows found and
moved with xdotool, screenshots with ImageMagick's import, and text read off the screen with
tesseract. Everything runs inside the root; this module runs on the host."""

from __future__ import annotations

import csv
import difflib
import hashlib
import io
import os
import re
import signal
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

#: Folder inside the root where one run keeps its files (a fresh one per run).
RUN_DIR = "/tmp/featreg-gui"


@dataclass(frozen=True)
class Window:
    id: int
    name: str
    x: int
    y: int
    w: int
    h: int

    @property
    def box(self) -> tuple[int, int, int, int]:
        return (self.x, self.y, self.x + self.w, self.y + self.h)


@dataclass(frozen=True)
class Word:
    """A word or a line read off the screen, in screen pixels."""

    text: str
    x: int
    y: int
    w: int
    h: int

    @property
    def center(self) -> tuple[int, int]:
        return (self.x + self.w // 2, self.y + self.h // 2)


def normalise(text: str) -> str:
    """Lower case, one space between words, typographic quotes made plain: for comparing OCR
    output with the text a program shows."""
    text = text.replace("\u2018", "'").replace("\u2019", "'").replace("\u201c", '"').replace("\u201d", '"')
    text = text.replace("\u2014", "-").replace("\u2013", "-")
    return re.sub(r"\s+", " ", text).strip().lower()


def similarity(a: str, b: str) -> float:
    return difflib.SequenceMatcher(None, normalise(a), normalise(b)).ratio()


class Chroot:
    """Runs commands inside the root with a clean environment."""

    def __init__(self, root: Path, env: dict[str, str]):
        self.root = root
        self.env = {"PATH": "/usr/sbin:/usr/bin:/sbin:/bin", "LC_ALL": "C.UTF-8", **env}

    def argv(self, args: list[str], env: dict[str, str] | None = None) -> list[str]:
        e = {**self.env, **(env or {})}
        return ["chroot", str(self.root), "/usr/bin/env", "-i", *[f"{k}={v}" for k, v in e.items()], *args]

    def run(
        self, args: list[str], env: dict[str, str] | None = None, timeout: float = 60, check: bool = True
    ) -> str:
        p = subprocess.run(self.argv(args, env), capture_output=True, text=True, timeout=timeout)
        if check and p.returncode != 0:
            raise RuntimeError(f"{' '.join(args)} failed ({p.returncode}): {p.stderr.strip()}")
        return p.stdout

    def host(self, path_in_root: str) -> Path:
        """The host path of a path inside the root."""
        return self.root / path_in_root.lstrip("/")


class Processes:
    """Processes started in their own process groups, stopped (group by group, by id) on close."""

    def __init__(self):
        self.procs: list[subprocess.Popen] = []

    def start(self, argv: list[str], **kw) -> subprocess.Popen:
        p = subprocess.Popen(argv, start_new_session=True, **kw)
        self.procs.append(p)
        return p

    def stop(self, p: subprocess.Popen, grace: float = 3) -> None:
        if p.poll() is None:
            for sig, wait in ((signal.SIGTERM, grace), (signal.SIGKILL, 5)):
                try:
                    os.killpg(p.pid, sig)
                except ProcessLookupError:
                    break
                try:
                    p.wait(wait)
                    break
                except subprocess.TimeoutExpired:
                    continue
        if p in self.procs:
            self.procs.remove(p)

    def close(self) -> None:
        for p in reversed(list(self.procs)):
            self.stop(p)


class Screen:
    """An Xvfb display inside the root, and what can be seen and done on it."""

    def __init__(self, chroot: Chroot, procs: Processes, size=(1600, 1200)):
        self.chroot = chroot
        self.size = size
        self.procs = procs
        self.display = self._start_xvfb()
        self._ocr_cache: dict[str, list[Word]] = {}
        self.ocr_seconds = 0.0

    def _start_xvfb(self) -> str:
        r, w = os.pipe()
        argv = self.chroot.argv(
            [
                "Xvfb",
                "-displayfd",
                str(w),
                "-screen",
                "0",
                f"{self.size[0]}x{self.size[1]}x24",
                "-nolisten",
                "tcp",
                "-noreset",
            ]
        )
        self.xvfb = self.procs.start(argv, pass_fds=[w], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        os.close(w)
        number = b""
        deadline = time.time() + 20
        with os.fdopen(r, "rb") as f:
            while time.time() < deadline and not number.endswith(b"\n"):
                c = f.read(1)
                if not c:
                    break
                number += c
        if not number.strip().isdigit():
            err = self.xvfb.stderr.read().decode(errors="replace") if self.xvfb.poll() is not None else ""
            raise RuntimeError(f"Xvfb did not start: {err.strip()}")
        return ":" + number.decode().strip()

    # -- commands on the display ------------------------------------------------------------

    def x(self, *args: str, timeout: float = 30, check: bool = True) -> str:
        return self.chroot.run(list(args), env={"DISPLAY": self.display}, timeout=timeout, check=check)

    def xdotool(self, *args: str) -> str:
        return self.x("xdotool", *args)

    def windows(self, cls: str) -> list[Window]:
        """The visible top-level windows of an X class, with their names and screen geometry."""
        script = (
            'for w in $(xdotool search --onlyvisible --class "$1"); do '
            'n=$(xdotool getwindowname "$w"); eval "$(xdotool getwindowgeometry --shell "$w")"; '
            'printf "%s\\t%s\\t%s\\t%s\\t%s\\t%s\\n" "$w" "$X" "$Y" "$WIDTH" "$HEIGHT" "$n"; done'
        )
        out = self.x("sh", "-c", script, "sh", cls, check=False)
        wins = []
        for line in out.splitlines():
            parts = line.split("\t", 5)
            if len(parts) == 6:
                wid, x, y, w, h, name = parts
                wins.append(Window(int(wid), name, int(x), int(y), int(w), int(h)))
        return wins

    def click(self, xy: tuple[int, int], button: int = 1) -> None:
        # not "mousemove --sync": it waits 15 s when the pointer is already there
        self.xdotool("mousemove", str(xy[0]), str(xy[1]), "sleep", "0.15", "click", str(button))

    def key(self, *keys: str) -> None:
        self.xdotool("key", "--clearmodifiers", *keys)

    def type(self, text: str) -> None:
        self.xdotool("type", "--delay", "15", text)

    def focus(self, win: Window) -> None:
        self.xdotool("windowraise", str(win.id), "windowfocus", "--sync", str(win.id))

    # -- pictures and text --------------------------------------------------------------------

    def screenshot(self, box: tuple[int, int, int, int] | None = None) -> Image.Image:
        """The screen (or a box of it, x0, y0, x1, y1) as a PIL image."""
        crop = []
        if box:
            x0, y0, x1, y1 = self.clip(box)
            crop = ["-crop", f"{x1 - x0}x{y1 - y0}+{x0}+{y0}", "+repage"]
        # 8 bits per channel: PIL decodes 16-bit PPM (ImageMagick's default here) in pure Python
        p = subprocess.run(
            self.chroot.argv(
                ["import", "-window", "root", *crop, "-depth", "8", "ppm:-"], {"DISPLAY": self.display}
            ),
            capture_output=True,
            timeout=30,
        )
        if p.returncode != 0:
            raise RuntimeError(f"screenshot failed: {p.stderr.decode(errors='replace')}")
        img = Image.open(io.BytesIO(p.stdout))
        img.load()
        return img

    def clip(self, box: tuple[int, int, int, int]) -> tuple[int, int, int, int]:
        """The part of a box that is on the screen (windows may reach beyond its edges)."""
        return (max(0, box[0]), max(0, box[1]), min(self.size[0], box[2]), min(self.size[1], box[3]))

    def read(self, box: tuple[int, int, int, int], lines: bool = False, scale: int = 2) -> list[Word]:
        """Words (or lines) of text in a box of the screen, read by tesseract from the box scaled
        up (small UI fonts read much better at twice their size). The same pixels are read once."""
        box = self.clip(box)
        img = self.screenshot(box)
        key = hashlib.sha1(img.tobytes() + bytes([lines])).hexdigest()
        if key not in self._ocr_cache:
            self._ocr_cache[key] = self._tesseract(img, lines, scale)
        x0, y0 = box[0], box[1]
        return [Word(w.text, w.x + x0, w.y + y0, w.w, w.h) for w in self._ocr_cache[key]]

    def _tesseract(self, img: Image.Image, lines: bool, scale: int) -> list[Word]:
        t0 = time.time()
        big = img.convert("RGB").resize((img.width * scale, img.height * scale), Image.LANCZOS)
        name = f"ocr_{os.getpid()}"
        big.save(self.chroot.host(f"{RUN_DIR}/{name}.png"))
        self.chroot.run(
            ["tesseract", f"{RUN_DIR}/{name}.png", f"{RUN_DIR}/{name}", "tsv"],
            env={"OMP_THREAD_LIMIT": "1"},
            timeout=120,
        )
        rows = list(
            csv.DictReader(
                self.chroot.host(f"{RUN_DIR}/{name}.tsv").read_text().splitlines(),
                delimiter="\t",
                quoting=csv.QUOTE_NONE,
            )
        )
        words: list[Word] = []
        groups: dict[tuple, list[dict]] = {}
        for r in rows:
            if r.get("level") != "5" or not (r.get("text") or "").strip():
                continue
            if lines:
                groups.setdefault((r["block_num"], r["par_num"], r["line_num"]), []).append(r)
            else:
                words.append(self._word([r], scale))
        if lines:
            words = [self._word(g, scale) for g in groups.values()]
        self.ocr_seconds += time.time() - t0
        return words

    @staticmethod
    def _word(rows: list[dict], scale: int) -> Word:
        x0 = min(int(r["left"]) for r in rows)
        y0 = min(int(r["top"]) for r in rows)
        x1 = max(int(r["left"]) + int(r["width"]) for r in rows)
        y1 = max(int(r["top"]) + int(r["height"]) for r in rows)
        text = " ".join(r["text"].strip() for r in rows)
        return Word(text, x0 // scale, y0 // scale, (x1 - x0) // scale, (y1 - y0) // scale)


def find_text(items: list[Word], text: str, min_similarity: float = 0.9) -> Word | None:
    """The item whose text is most similar to `text` (None when none reaches min_similarity)."""
    best, score = None, 0.0
    for it in items:
        s = similarity(it.text, text)
        if s > score:
            best, score = it, s
    return best if score >= min_similarity else None


def runs(indices, gap: int) -> list[tuple[int, int]]:
    """The first and last of each run of sorted indices whose steps are at most `gap`."""
    out: list[list[int]] = []
    for i in indices:
        if out and i - out[-1][1] <= gap:
            out[-1][1] = int(i)
        else:
            out.append([int(i), int(i)])
    return [(a, b) for a, b in out]


def icon_row(img: Image.Image, n: int) -> list[tuple[int, int]] | None:
    """The centres (in the image) of a row of n evenly spaced icons, such as a tab bar of icons:
    the first band of rows with dark or coloured pixels that holds exactly n narrow groups of them
    at an even pitch (text reads as fewer, wider groups). None when there is no such row."""
    a = np.asarray(img.convert("RGB")).astype(int)
    ink = (a.mean(axis=2) < 150) | (a.max(axis=2) - a.min(axis=2) > 50)
    for y0, y1 in runs(np.nonzero(ink.any(axis=1))[0], 2):
        groups = runs(np.nonzero(ink[y0 : y1 + 1].any(axis=0))[0], 12)
        if len(groups) != n or any(x1 - x0 > 24 for x0, x1 in groups):
            continue
        centres = [(x0 + x1) // 2 for x0, x1 in groups]
        if np.ptp(np.diff(centres)) <= 6:
            return [(x, (y0 + y1) // 2) for x in centres]
    return None


def wait_for(predicate, timeout: float, what: str, interval: float = 0.2):
    """Polls predicate() until it returns something truthy; raises TimeoutError naming `what`."""
    deadline = time.time() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.time() > deadline:
            raise TimeoutError(f"timed out after {timeout:.0f} s waiting for {what}")
        time.sleep(interval)
