""".mlx filter scripts: saved through pymeshlab with non-default parameters, replayed on a fresh
MeshSet from the saved file, same results."""
from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pymeshlab
import pytest
from conftest import PYMESHLAB_SAMPLES, load

STAGE1 = "compute_scalar_feature_weights_by_hinge_angle"
STAGE1_MENU = "Feature Regions 1: Feature Weights by Hinge Angle"


def test_stage1_script_round_trip(tmp_path):
    mesh = PYMESHLAB_SAMPLES / "bunny.obj"
    ms = load(mesh)
    params = dict(feature_kind=1, normalization=1, percentile=80.0)
    ms.apply_filter(STAGE1, **params)
    expected = ms.current_mesh().vertex_scalar_array().copy()
    script = tmp_path / "stage1.mlx"
    ms.save_filter_script(str(script))

    # The script names the filter by its menu text and stores the non-default values.
    xml = ET.parse(script).getroot()
    (flt,) = [f for f in xml.iter("filter") if f.get("name") == STAGE1_MENU]
    values = {p.get("name"): p.get("value") for p in flt.iter("Param")}
    assert values["feature_kind"] == "1" and values["normalization"] == "1"
    assert float(values["percentile"]) == pytest.approx(80.0)

    replay = load(mesh)
    replay.load_filter_script(str(script))
    replay.apply_filter_script()
    got = replay.current_mesh().vertex_scalar_array()
    assert got == pytest.approx(expected, abs=1e-6)
    # Non-default parameters matter: the default run gives other weights.
    default = load(mesh)
    default.apply_filter(STAGE1)
    assert not np.allclose(default.current_mesh().vertex_scalar_array(), expected, atol=1e-3)


def test_script_mixing_meshlab_filters_and_ours(tmp_path):
    ms = load(PYMESHLAB_SAMPLES / "bunny.obj")
    ms.meshing_surface_subdivision_midpoint(iterations=1)
    ms.apply_filter(STAGE1, feature_kind=0)
    expected = ms.current_mesh().vertex_scalar_array().copy()
    script = tmp_path / "chain.mlx"
    ms.save_filter_script(str(script))

    replay = pymeshlab.MeshSet()
    replay.load_new_mesh(str(PYMESHLAB_SAMPLES / "bunny.obj"))
    replay.load_filter_script(str(script))
    replay.apply_filter_script()
    assert replay.current_mesh().vertex_number() == len(expected)
    assert replay.current_mesh().vertex_scalar_array() == pytest.approx(expected, abs=1e-6)


def test_stage1_and_stage2_chain_round_trip(tmp_path):
    mesh = PYMESHLAB_SAMPLES / "bunny.obj"
    ms = load(mesh)
    ms.apply_filter(STAGE1, feature_kind=1)
    ms.apply_filter("compute_selection_raw_feature_regions", threshold=0.5, nu=1.5, min_region_percent=0.1)
    expected = ms.current_mesh().vertex_selection_array().copy()
    script = tmp_path / "chain.mlx"
    ms.save_filter_script(str(script))
    assert "Feature Regions 2: Raw Feature Regions (Level-Set Active Contour)" in script.read_text()

    replay = load(mesh)
    replay.load_filter_script(str(script))
    replay.apply_filter_script()
    assert expected.any() and (replay.current_mesh().vertex_selection_array() == expected).all()


def test_three_stage_chain_round_trip(tmp_path):
    """Stage 3 adds a boundary layer; replaying the script gives the same selection and layer."""
    mesh = PYMESHLAB_SAMPLES / "bunny.obj"
    ms = load(mesh)
    ms.apply_filter(STAGE1, feature_kind=0)
    ms.apply_filter("compute_selection_raw_feature_regions")
    ms.apply_filter("compute_selection_smooth_feature_regions", alpha=0.25, window=3)
    expected = ms.current_mesh().vertex_selection_array().copy()
    layer = ms.mesh(ms.mesh_number() - 1)
    expected_points = layer.vertex_matrix().copy()
    script = tmp_path / "chain3.mlx"
    ms.save_filter_script(str(script))
    text = script.read_text()
    assert "Feature Regions 3: Smooth Feature Regions (Boundary Active Contour)" in text and '"0.25"' in text

    replay = load(mesh)
    replay.load_filter_script(str(script))
    replay.apply_filter_script()
    assert replay.mesh_number() == 2
    assert (replay.current_mesh().vertex_selection_array() == expected).all()
    assert replay.mesh(replay.mesh_number() - 1).vertex_matrix() == pytest.approx(expected_points)


def test_four_stage_chain_round_trip(tmp_path):
    """The whole chain: stage 4's curve layer is rebuilt identically from the saved script."""
    mesh = PYMESHLAB_SAMPLES / "bunny.obj"
    ms = load(mesh)
    ms.apply_filter(STAGE1, feature_kind=1)
    ms.apply_filter("compute_selection_raw_feature_regions")
    ms.apply_filter("compute_selection_smooth_feature_regions")
    r = ms.apply_filter("generate_feature_curves_by_skeleton", omega=0.8, min_spur_length=4.0)
    curves = ms.mesh(ms.mesh_number() - 1)
    expected = curves.vertex_matrix().copy()
    assert "ravines" in curves.label() and r["curves"] > 0
    script = tmp_path / "chain4.mlx"
    ms.save_filter_script(str(script))
    assert "Feature Regions 4: Feature Curves by Skeleton" in script.read_text()

    replay = load(mesh)
    replay.load_filter_script(str(script))
    replay.apply_filter_script()
    assert replay.mesh_number() == 3
    assert replay.mesh(replay.mesh_number() - 1).vertex_matrix() == pytest.approx(expected)


def _script_values(path) -> list[tuple[str, list[tuple[str, str]]]]:
    root = ET.parse(path).getroot()
    return [(f.get("name"), [(p.get("name"), p.get("value")) for p in f.iter("Param")])
            for f in root.iter("filter")]


def test_shipped_scripts_are_up_to_date(tmp_path):
    """Each shipped .mlx is what scripts/make_filter_scripts.py writes today: every parameter of
    every filter, with today's values (MeshLab desktop refuses a script that lacks a parameter the
    glue does not default)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))
    from make_filter_scripts import write_script

    from meshlab_featreg.filter_scripts import SHIPPED_SCRIPTS, shipped_script

    for file, preset in SHIPPED_SCRIPTS.items():
        fresh = tmp_path / file
        write_script(fresh, preset)
        assert _script_values(shipped_script(file)) == _script_values(fresh), \
            f"{file} is out of date: run .venv/bin/python scripts/make_filter_scripts.py"
