"""The figure scripts of docs/figures start (their imports of the package and of common.py hold)
and describe their options; running them for real renders the documentation's pictures (minutes,
not part of the tests)."""

from __future__ import annotations

import pytest

from conftest import REPO, script_help

FIGURES = REPO / "docs" / "figures"
SCRIPTS = sorted(p.name for p in FIGURES.glob("*.py") if p.name != "common.py")


def test_every_figure_script_is_listed():
    assert SCRIPTS == [
        "coarse_tessellation.py",
        "denoise_before_after.py",
        "gallery.py",
        "robust_before_after.py",
        "spikes_and_debris.py",
        "stage1_gallery.py",
        "stage2_gallery.py",
        "stage3_gallery.py",
        "stage4_gallery.py",
    ]


@pytest.mark.parametrize("script", SCRIPTS)
def test_figure_script_starts(script):
    assert "--out" in script_help(FIGURES / script)
