""".mlx filter scripts: saved through pymeshlab with non-default parameters, replayed on a fresh
MeshSet from the saved file, same results."""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET

import numpy as np
import pymeshlab
import pytest

from conftest import PYMESHLAB_SAMPLES, REGISTRY, load, run_module
from meshlab_featreg.filter_scripts import shipped_script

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
    return [
        (f.get("name"), [(p.get("name"), p.get("value")) for p in f.iter("Param")])
        for f in root.iter("filter")
    ]


def test_shipped_scripts_are_up_to_date(tmp_path):
    """Each shipped .mlx is what scripts/make_filter_scripts.py writes today: every parameter of
    every filter, with today's values (MeshLab desktop refuses a script that lacks a parameter the
    glue does not default)."""
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))
    from make_filter_scripts import write_script

    from meshlab_featreg.filter_scripts import SHIPPED_SCRIPTS, shipped_script

    for file, preset in SHIPPED_SCRIPTS.items():
        fresh = tmp_path / file
        write_script(fresh, preset)
        assert _script_values(shipped_script(file)) == _script_values(fresh), (
            f"{file} is out of date: run .venv/bin/python scripts/make_filter_scripts.py"
        )


# ------------------------------------------------------------------ values a script may hold

BAD_VALUES = [  # (what is replaced in default_chain.mlx, by what, the message)
    ('name="alpha" value="0.2"', 'name="alpha" value="abc"', "parameter 'alpha' must be a number"),
    ('name="alpha" value="0.2"', 'name="alpha" value=""', "parameter 'alpha' must be a number"),
    ('name="alpha" value="0.2"', 'name="alpha" value="1e999"', "parameter 'alpha' must be a finite number"),
    ('name="alpha" value="0.2"', 'name="alpha" value="0,4"', "with a point as the decimal separator"),
    (
        'enum_cardinality="3" value="2"',
        'enum_cardinality="3" value="1.5"',
        "parameter 'normalization' must be an integer",
    ),
    (
        'enum_cardinality="3" value="2"',
        'enum_cardinality="3" value="3"',
        "parameter 'normalization' must be one of 0 to 2",
    ),
    (
        'name="cut_mesh" value="false"',
        'name="cut_mesh" value="yes"',
        "parameter 'cut_mesh' must be true or false",
    ),
    ('name="alpha" value="0.2"', 'name="alpha"', "parameter 'alpha' has no value"),
    ('name="alpha" value="0.2"', 'value="0.2"', "a parameter without a name"),
    ('name="alpha" value="0.2"', 'name="alfa" value="0.2"', "unknown parameter 'alfa'"),
]


def _line_of(text: str, needle: str) -> int:
    return text[: text.index(needle)].count("\n") + 1


@pytest.mark.parametrize("old, new, message", BAD_VALUES)
def test_run_script_refuses_an_unreadable_value_naming_filter_parameter_and_line(tmp_path, old, new, message):
    text = shipped_script("default_chain").read_text()
    assert old in text
    bad = tmp_path / "bad.mlx"
    bad.write_text(text.replace(old, new, 1))
    p = run_module("run-script", str(bad), str(REGISTRY / "fandisk.off"), "-o", str(tmp_path / "out.ply"))
    assert p.returncode == 1, p.stderr
    assert message in p.stderr and f"bad.mlx:{_line_of(text, old)}:" in p.stderr, p.stderr
    assert "Feature Regions" in p.stderr
    assert not (tmp_path / "out.ply").exists()


def test_run_script_names_the_line_of_a_value_out_of_range(tmp_path):
    text = shipped_script("default_chain").read_text()
    bad = tmp_path / "range.mlx"
    bad.write_text(text.replace('name="alpha" value="0.2"', 'name="alpha" value="7"', 1))
    p = run_module("run-script", str(bad), str(REGISTRY / "fandisk.off"), "-o", str(tmp_path / "out.ply"))
    assert p.returncode == 1
    line = _line_of(text, 'name="alpha"')
    assert f"range.mlx:{line}:" in p.stderr and "alpha must be in [0, 1]" in p.stderr, p.stderr


def test_pymeshlab_replaces_an_unreadable_value_by_the_default(tmp_path):
    """What the README says pymeshlab does with such a file (and why run-script checks)."""
    text = shipped_script("default_chain").read_text()
    bad = tmp_path / "abc.mlx"
    bad.write_text(text.replace('name="alpha" value="0.2"', 'name="alpha" value="abc"', 1))
    results = []
    for script in (shipped_script("default_chain"), bad):
        ms = pymeshlab.MeshSet()
        ms.load_new_mesh(str(REGISTRY / "lion-head.off"))
        ms.load_filter_script(str(script))
        ms.apply_filter_script()
        results.append(np.array(ms.mesh(0).vertex_selection_array()))
    assert np.array_equal(results[0], results[1])


def test_names_are_the_plugins(tmp_path):
    """names.py spells each filter as the plugin does: pymeshlab knows every name, and a saved
    script stores each filter's menu text."""
    from meshlab_featreg import names

    assert set(names.FILTERS) <= set(pymeshlab.filter_list())
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(REGISTRY / "lion-head.off"))
    for name in names.FILTERS:
        ms.set_current_mesh(0)
        ms.apply_filter(name)
    ms.save_filter_script(str(tmp_path / "all.mlx"))
    saved = [f.get("name") for f in ET.parse(tmp_path / "all.mlx").getroot().findall("filter")]
    assert saved == [names.MENU_TEXT[n] for n in names.FILTERS]
