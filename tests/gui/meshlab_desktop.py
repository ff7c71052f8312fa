#!/usr/bin/env python3
"""End-to-end test of the plugin in the real MeshLab 2025.07 desktop program.

MeshLab runs under Xvfb inside a Debian sid root (scripts/gui_root.sh); this script runs on the
host with the project's .venv (pymeshlab and the double plugin give the expected results). Run it
with ``make gui-test``, which mounts the root and sets FEATREG_GUI_ROOT.

What it checks, each part in a MeshLab session of its own:

1. menu and chain: each Filters submenu that should list this suite's filters (read off the
   screen) lists exactly the filters of FILTERS among its "Feature Regions" entries; each
   filter's dialog names its pymeshlab filter; stages 1-4 applied one by one with their default
   parameters, the mesh exported after each (PLY: quality, vertex flags, custom attributes)
   equals the same chain in pymeshlab (quality within float precision, the same selection), and
   the layers that stages 3 and 4 add hold as many vertices as pymeshlab's; with the mesh hidden,
   the 3D view shows the points of the ridges and boundaries layers in their colours.
2. all stages: the all-stages filter on a fresh mesh, compared in the same way (and its colours);
   with the mesh hidden, the points of its four curve layers in their colours and their lines in
   MeshLab's grey, then, after the README's one click (wireframe tab, apply to all visible
   layers, Color Mesh), their lines in their colours.
3. script: each .mlx filter script shipped in src/meshlab_featreg/scripts (or, without any, one
   saved by pymeshlab), run through Filters > Show current filter script > Open Script and
   Apply Script, gives what pymeshlab's replay of the same file gives.
4. point cloud, missing inputs: each filter on a point cloud, and stages on a mesh without their
   input (no quality, no selection), show MeshLab's "Filter Failure" dialog with the plugin's
   message (the message pymeshlab raises for the same input), and MeshLab keeps running and
   answers afterwards.
5. saved files: FeatureResult.save's PLY read by MeshLab (quality exported back equals pymeshlab's
   reading, the first kind's weight) and its cut mesh drawn in its face colours.
6. precision mismatch: the double build in this float MeshLab is refused with MeshLab's message.

Screenshots, MeshLab's logs and the exported meshes go to --out (default out/gui).
"""

from __future__ import annotations

import argparse
import difflib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
sys.path.insert(0, str(HERE))

# pymeshlab's Qt debug messages ("Reading filter with name ...") would drown the test's output.
os.environ.setdefault("QT_LOGGING_RULES", "*.debug=false")
import pymeshlab  # noqa: E402
from meshlab_gui import FILTERS_MENU, MeshLab, MeshLabError  # noqa: E402
from pixels import Colours  # noqa: E402
from ply import read_vertices, selection  # noqa: E402
from screen import RUN_DIR, Chroot, Processes, Screen, find_text, normalise, similarity, wait_for  # noqa: E402

import meshlab_featreg  # noqa: E402
from meshlab_featreg.io import write_ply  # noqa: E402
from meshlab_featreg.palette import CURVE, DARK  # noqa: E402

QUALITY = "Quality Measure and Computations"
COLOR = "Color Creation and Processing"


@dataclass(frozen=True)
class Filter:
    menu: str  # MeshLab's menu text (the filterName that .mlx scripts store)
    name: str  # the pymeshlab name
    submenus: tuple[str, ...] = (QUALITY,)  # the Filters submenus that list it (its classes)


#: The filters this suite registers: the one list the test checks MeshLab's menus against.
FILTERS = [
    Filter(
        "Feature Regions 1: Feature Weights by Hinge Angle", "compute_scalar_feature_weights_by_hinge_angle"
    ),
    Filter(
        "Feature Regions 2: Raw Feature Regions (Level-Set Active Contour)",
        "compute_selection_raw_feature_regions",
    ),
    Filter(
        "Feature Regions 3: Smooth Feature Regions (Boundary Active Contour)",
        "compute_selection_smooth_feature_regions",
    ),
    Filter("Feature Regions 4: Feature Curves by Skeleton", "generate_feature_curves_by_skeleton"),
    Filter(
        "Feature Regions: All Stages, Convex and Concave",
        "compute_feature_regions_and_curves",
        (QUALITY, COLOR),
    ),
]
STAGE1, STAGE2, STAGE3, STAGE4, ALL_STAGES = FILTERS
#: Stages 1-4 in pipeline order, applied one by one.
CHAIN = [STAGE1, STAGE2, STAGE3, STAGE4]
#: Menu entries of this suite start with this; any other such entry is a filter the test lacks.
PREFIX = "Feature Regions"
#: Where the test applies the filters from.
MENU_PATH = [FILTERS_MENU, QUALITY]

#: Stages applied to a triangle mesh that lacks their input, in one session: (filter, why).
MISSING_INPUT_STEPS = [
    (STAGE2, "no quality"),
    (STAGE3, "no selection"),
    (STAGE4, "no quality"),
    (STAGE1, None),  # gives quality, not a selection
    (STAGE4, "no selection"),
]

PLUGIN = REPO / "dist" / "meshlab-desktop" / "libfilter_featreg.so"
PLUGIN_FOLDER = ".local/share/VCG/MeshLab_64bit_fp/MeshLabExtraPlugins/2025.07"
SHIPPED_SCRIPTS = REPO / "src" / "meshlab_featreg" / "scripts"
#: Parameters added after the first release (the filters' glue reads them with a default).
ADDED_PARAMETERS = (
    "scale",
    "min_region_vertices",
    "cut_mesh",
    "min_curve_length",
    "min_curve_aspect",
    "extend_curve_ends",
    "eq1_on_clean_cad",
    "denoise_iterations",
    "radius",
    "orientation",
    "ignore_spikes",
)
#: Screenshots worth showing in the README (copied by --docs).
DOC_SHOTS = [
    "gui_menu.png",
    "gui_dialog.png",
    "gui_result.png",
    "gui_all_stages.png",
    "gui_script.png",
    "gui_error.png",
    "gui_curves_coloured.png",
]

#: The curve layers that stages 3 and 4 add (labelled "<mesh> <kind>", in the order the all-stages
#: filter adds them) and the colour the plugin gives each, as its vertices' and as its own.
CURVE_LAYERS = {
    "convex boundaries": DARK["convex"],
    "ridges": CURVE["convex"],
    "concave boundaries": DARK["concave"],
    "ravines": CURVE["concave"],
}
#: MeshLab's colour for the lines of a new edge-only layer (vcg::Color4b::DarkGray).
WIRE_GREY = (64, 64, 64)
WHITE = (255, 255, 255)
#: The 3D view shows at least this many pixels of each curve layer's colour, and at most a tenth
#: of that of the colour of a layer that is not there.
MIN_PIXELS = 100

ZOOM_STEPS = 2
QUALITY_TOL = dict(rtol=1e-6, atol=1e-6)  # float precision of values of order 1
ATTRIBUTE_TOL = dict(rtol=1e-5, atol=1e-5)


# -- the expected results: pymeshlab with the double plugin -----------------------------------


class Reference:
    """The same steps in pymeshlab, on the same file."""

    def __init__(self, mesh: Path):
        meshlab_featreg.load()
        self.ms = pymeshlab.MeshSet()
        self.ms.load_new_mesh(str(mesh))

    def apply(self, f: Filter) -> str | None:
        """Applies f with its defaults; returns the plugin's error message, or None."""
        try:
            self.ms.apply_filter(f.name)
            return None
        except pymeshlab.PyMeshLabException as e:
            text = str(e)
            return text.split("Details:", 1)[1].strip() if "Details:" in text else text

    def layer_labels(self) -> list[str]:
        return [self.ms.mesh(i).label() for i in range(self.ms.mesh_number())]


def expected_errors(mesh: Path, steps: list[Filter]) -> list[str | None]:
    """The plugin's error message (None: success) for each step applied in turn to one mesh in
    pymeshlab. In a child process: a failed filter may leave pymeshlab's heap damaged."""
    p = subprocess.run(
        [sys.executable, "-P", __file__, "--expected-errors", str(mesh), *[f.name for f in steps]],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tempfile.gettempdir(),
    )
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("{")]
    if not lines:
        raise RuntimeError(f"the pymeshlab reference run failed ({p.returncode}): {p.stderr[-2000:]}")
    return json.loads(lines[-1])["errors"]


def _print_expected_errors(mesh: str, names: list[str]) -> int:
    by_name = {f.name: f for f in FILTERS}
    ref = Reference(Path(mesh))
    errors = [ref.apply(by_name[n]) for n in names]
    print(json.dumps({"errors": errors}), flush=True)
    os._exit(0)  # no MeshSet destructor


def snapshot_of(m: pymeshlab.Mesh, attributes: list[str]) -> dict[str, np.ndarray]:
    snap = {
        "positions": m.vertex_matrix().copy(),
        "quality": m.vertex_scalar_array().copy(),
        "selection": m.vertex_selection_array().copy(),
    }
    for a in attributes:
        snap[a] = m.vertex_custom_scalar_attribute_array(a).copy()
    if m.has_vertex_color():
        snap["colour"] = np.rint(m.vertex_color_matrix() * 255).astype(np.uint8)
    return snap


def compare_export(ply: Path, ref: dict[str, np.ndarray], attributes: list[str], what: str) -> str:
    """Checks MeshLab's export against pymeshlab's mesh; returns a one-line summary."""
    v = read_vertices(ply)
    pos = np.stack([v["x"], v["y"], v["z"]], axis=1)
    if len(pos) != len(ref["positions"]):
        raise AssertionError(f"{what}: {len(pos)} vertices exported, pymeshlab has {len(ref['positions'])}")
    if not np.array_equal(pos, ref["positions"].astype(np.float32)):
        raise AssertionError(f"{what}: vertex positions (and so their order) differ from pymeshlab's")
    if "quality" not in v:
        raise AssertionError(f"{what}: the export has no vertex quality")
    dq = np.abs(v["quality"] - ref["quality"])
    if not np.allclose(v["quality"], ref["quality"], **QUALITY_TOL):
        raise AssertionError(f"{what}: quality differs from pymeshlab's by up to {dq.max():.3g}")
    sel = selection(v)
    if not np.array_equal(sel, ref["selection"]):
        n = int((sel != ref["selection"]).sum())
        raise AssertionError(
            f"{what}: the selection differs from pymeshlab's at {n} vertices "
            f"({int(sel.sum())} selected in MeshLab, {int(ref['selection'].sum())} in pymeshlab)"
        )
    colours = ""
    if "red" in v:
        got = np.stack([v[c] for c in ("red", "green", "blue", "alpha") if c in v], axis=1)
        if "colour" not in ref:
            raise AssertionError(f"{what}: MeshLab exported vertex colours, pymeshlab's mesh has none")
        if not np.array_equal(got, ref["colour"][:, : got.shape[1]]):
            n = int((got != ref["colour"][:, : got.shape[1]]).any(axis=1).sum())
            raise AssertionError(f"{what}: vertex colours differ from pymeshlab's at {n} vertices")
        colours = ", the same vertex colours"
    worst = []
    for a in attributes:
        if a not in v:
            raise AssertionError(f"{what}: attribute {a} ticked but not exported")
        if not np.allclose(v[a], ref[a], **ATTRIBUTE_TOL):
            raise AssertionError(
                f"{what}: attribute {a} differs from pymeshlab's by up to {np.abs(v[a] - ref[a]).max():.3g}"
            )
        worst.append(float(np.abs(v[a] - ref[a]).max()))
    return (
        f"{len(pos)} vertices, {int(sel.sum())} selected, quality max |diff| {dq.max():.2g}, "
        f"{len(attributes)} attributes max |diff| {max(worst, default=0):.2g}{colours}"
    )


def coverage(expected: str, shown: str) -> float:
    """The fraction of `expected` that appears, in order, in `shown` (both normalised)."""
    a, b = normalise(expected), normalise(shown)
    blocks = difflib.SequenceMatcher(None, a, b, autojunk=False).get_matching_blocks()
    return sum(bl.size for bl in blocks) / max(1, len(a))


# -- the run ------------------------------------------------------------------------------


@dataclass
class Part:
    name: str
    ok: bool = False
    seconds: float = 0.0
    notes: list[str] = field(default_factory=list)
    error: str = ""


class GuiTest:
    def __init__(self, root: Path, out: Path, mesh: Path):
        self.root = root
        self.out = out
        self.mesh_source = mesh
        self.parts: list[Part] = []
        self.procs = Processes()
        self.chroot = Chroot(root, {})
        self.run_dir = self.chroot.host(RUN_DIR)
        self.session: MeshLab | None = None

    # set-up ---------------------------------------------------------------------------------

    def prepare(self) -> None:
        if not PLUGIN.is_file():
            raise SystemExit(f"{PLUGIN} missing: run 'make meshlab-plugin'")
        shutil.rmtree(self.run_dir, ignore_errors=True)
        (self.run_dir / "xdg").mkdir(parents=True, mode=0o700)
        self.out.mkdir(parents=True, exist_ok=True)
        for old in self.out.glob("*"):
            if old.is_file():
                old.unlink()
        # Coordinates rounded to float first, so that MeshLab (float) and pymeshlab (double)
        # start from exactly the same numbers.
        ms = pymeshlab.MeshSet()
        ms.load_new_mesh(str(self.mesh_source))
        m = ms.current_mesh()
        v = m.vertex_matrix().astype(np.float32).astype(np.float64)
        self.mesh = self.run_dir / "mesh.ply"
        self.cloud = self.run_dir / "cloud.ply"
        write_ply(self.mesh, v, m.face_matrix())
        write_ply(self.cloud, v)

    def in_root(self, host_path: Path) -> str:
        return "/" + str(host_path.relative_to(self.root))

    def start(self, name: str, mesh: Path) -> MeshLab:
        # A home of its own for each session: MeshLab keeps settings (window geometry, recent
        # files) there between runs.
        home = f"{RUN_DIR}/home-{name}"
        plugins = self.chroot.host(f"{home}/{PLUGIN_FOLDER}")
        plugins.mkdir(parents=True)
        shutil.copy2(PLUGIN, plugins / PLUGIN.name)
        self.session = MeshLab(self.screen, self.procs, self.in_root(mesh), name, home)
        return self.session

    def stop(self) -> None:
        if self.session is not None:
            self.session.close()
            shutil.copy2(self.session.log_path, self.out / self.session.log_path.name)
            self.session = None

    def shot(self, name: str, box=None) -> Path:
        assert self.session is not None
        return self.session.save_screenshot(self.out / name, box)

    def part(self, name: str, fn) -> None:
        p = Part(name)
        self.parts.append(p)
        t0 = time.time()
        print(f"[gui test] {name} ...", flush=True)
        try:
            fn(p)
            p.ok = True
        except Exception as e:  # a failed check or a GUI that did not do what was expected
            p.error = f"{type(e).__name__}: {e}"
            print(traceback.format_exc(), file=sys.stderr)
            if self.session is not None:
                try:
                    self.shot(f"failed_{name.replace(' ', '_')}.png")
                except Exception:
                    pass
        finally:
            self.stop()
            p.seconds = time.time() - t0
        status = "ok" if p.ok else "FAILED"
        print(f"[gui test] {name}: {status} ({p.seconds:.1f} s)", flush=True)
        for n in p.notes:
            print(f"[gui test]   {n}", flush=True)
        if p.error:
            print(f"[gui test]   {p.error}", flush=True)

    # parts ----------------------------------------------------------------------------------

    def menu_and_chain(self, p: Part) -> None:
        ml = self.start("chain", self.mesh)
        ml.zoom(ZOOM_STEPS)  # the mesh fills the 3D view in the screenshots
        for submenu in dict.fromkeys(m for f in FILTERS for m in f.submenus):
            popups, lines = ml.open_menu([FILTERS_MENU, submenu])
            if submenu == QUALITY:
                box = _union([w.box for w in popups] + [(0, 0, 420, 24)], margin=12, limit=self.screen.size)
                self.shot("gui_menu.png", box)
            ml.close_menus()
            expected = [f.menu for f in FILTERS if submenu in f.submenus]
            missing = [t for t in expected if find_text(lines, t, 0.95) is None]
            ours = [ln.text for ln in lines if normalise(ln.text).startswith(normalise(PREFIX))]
            unknown = [t for t in ours if max(similarity(t, e) for e in expected) < 0.95]
            if missing:
                raise AssertionError(
                    f"not in Filters > {submenu}: {missing} (read: {[ln.text for ln in lines]})"
                )
            if unknown:
                raise AssertionError(
                    f"Filters > {submenu} shows filters that the test does not list there: {unknown}"
                )
            p.notes.append(
                f"Filters > {submenu} lists the {len(expected)} expected filters ({len(lines)} entries read)"
            )

        ref = Reference(self.mesh)
        for i, f in enumerate(CHAIN, 1):
            dialog = ml.filter_dialog(MENU_PATH, f.menu)
            text = ml.read(dialog, lines=True)
            if find_text(text, f.name, 0.95) is None:
                raise AssertionError(f"the dialog of {f.menu!r} does not name {f.name}")
            if i == 1:
                self.shot("gui_dialog.png", _union([dialog.box], 8, self.screen.size))
            outcome, box = ml.apply_dialog(dialog, f.menu)
            if outcome != "applied":
                msg = " ".join(w.text for w in ml.read(box, lines=True))
                raise AssertionError(f"{f.menu} failed in MeshLab: {msg}")
            ml.close_dialog(dialog)
            error = ref.apply(f)
            if error:
                raise AssertionError(f"{f.name} failed in pymeshlab: {error}")
            ply = self.run_dir / f"chain_stage{i}.ply"
            attributes = ml.export(self.in_root(ply))
            summary = compare_export(
                ply, snapshot_of(ref.ms.current_mesh(), attributes), attributes, f"after stage {i}"
            )
            shutil.copy2(ply, self.out / ply.name)
            p.notes.append(f"stage {i} = pymeshlab: {summary}")
            if f is STAGE3:
                self.shot("gui_result.png")  # the smooth regions: selected faces in red
        self.shot("gui_curves.png")
        p.notes.append(self.check_layers(ml, ref))
        curves = list(CURVE_LAYERS)[:2]  # a convex stage 1
        p.notes.append(self.check_labels(ml, [f"{self.mesh.stem} {c}" for c in curves]))
        p.notes.append(self.check_points(ml, ref.ms.mesh_number(), curves)[0])

    def all_stages(self, p: Part) -> None:
        """The all-stages filter with its defaults on a fresh mesh: vertex colours, selection,
        quality, attributes and four new layers, as in pymeshlab."""
        ml = self.start("all_stages", self.mesh)
        ml.zoom(ZOOM_STEPS)
        dialog = ml.filter_dialog(MENU_PATH, ALL_STAGES.menu)
        if find_text(ml.read(dialog, lines=True), ALL_STAGES.name, 0.95) is None:
            raise AssertionError(f"the dialog of {ALL_STAGES.menu!r} does not name {ALL_STAGES.name}")
        outcome, box = ml.apply_dialog(dialog, ALL_STAGES.menu)
        if outcome != "applied":
            raise AssertionError(
                f"{ALL_STAGES.menu} failed in MeshLab: " + " ".join(w.text for w in ml.read(box, lines=True))
            )
        ml.close_dialog(dialog)
        ref = Reference(self.mesh)
        error = ref.apply(ALL_STAGES)
        if error:
            raise AssertionError(f"{ALL_STAGES.name} failed in pymeshlab: {error}")
        self.shot("gui_all_stages.png")
        ply = self.run_dir / "all_stages.ply"
        attributes = ml.export(self.in_root(ply))
        snap = snapshot_of(ref.ms.current_mesh(), attributes)
        summary = compare_export(ply, snap, attributes, "after the all-stages filter")
        shutil.copy2(ply, self.out / ply.name)
        p.notes.append(f"{ALL_STAGES.name} = pymeshlab: {summary}")
        p.notes.append(self.check_layers(ml, ref))
        p.notes.append(self.check_labels(ml, [f"{self.mesh.stem} {c}" for c in CURVE_LAYERS]))
        note, points = self.check_points(
            ml, ref.ms.mesh_number(), list(CURVE_LAYERS), "gui_curves_default.png"
        )
        p.notes.append(note)
        p.notes.append(self.check_coloured_lines(ml, points))

    def check_layers(self, ml: MeshLab, ref: Reference) -> str:
        """The layers that the filters added: MeshLab's info bar gives the current layer's vertex
        count and, in brackets, that of all layers (check_labels reads their names)."""
        total = sum(ref.ms.mesh(i).vertex_number() for i in range(ref.ms.mesh_number()))
        current = ref.ms.current_mesh().vertex_number()
        shown = ml.vertex_counts()
        if shown != (current, total):
            raise AssertionError(
                f"MeshLab's info bar shows {shown} vertices (current layer, all layers); "
                f"pymeshlab has {(current, total)} in {ref.ms.mesh_number()} layers"
            )
        return f"{ref.ms.mesh_number()} layers with {total} vertices in all, as in pymeshlab"

    def saved_files(self, p: Part) -> None:
        """What FeatureResult.save writes, opened in MeshLab: the features PLY (its quality,
        exported back, is the first kind's weight, as pymeshlab reads it) and the cut mesh (its
        faces shown in the region colour, read from the PLY's face colours)."""
        out = self.run_dir / "saved"
        result = meshlab_featreg.extract(self.mesh, cut_mesh=True)
        result.save(out / "mesh")
        features = out / "mesh_features.ply"
        ml = self.start("saved_features", features)
        ply = self.run_dir / "saved_features_export.ply"
        attributes = ml.export(self.in_root(ply))
        ref = pymeshlab.MeshSet()
        ref.load_new_mesh(str(features))
        if not np.allclose(
            ref.current_mesh().vertex_scalar_array(), result.weights[result.kinds[0]], **QUALITY_TOL
        ):
            raise AssertionError("pymeshlab does not read the saved PLY's quality as the first kind's weight")
        p.notes.append(
            "MeshLab reads mesh_features.ply: "
            + compare_export(ply, snapshot_of(ref.current_mesh(), attributes), attributes, "the saved PLY")
        )
        self.stop()
        ml = self.start("saved_cut", out / "mesh_convex_regions_cut.ply")
        ml.zoom(ZOOM_STEPS)
        view = Colours(Image.open(self.shot("gui_cut_mesh.png")).crop(ml.view_box()))
        r, g, b = view.rgb.T
        red = view.count((r > 120) & (r > 2 * g + 20) & (r > 2 * b + 20))
        inside = int((result.cut_meshes["convex"].face_region >= 0).sum())
        if red < 500:
            raise AssertionError(
                f"the cut mesh shows {red} pixels in the region colour: MeshLab did not "
                f"draw its {inside} region faces' colours"
            )
        p.notes.append(f"MeshLab draws the cut mesh's {inside} region faces in their colour ({red} pixels)")

    def check_labels(self, ml: MeshLab, expected: list[str]) -> str:
        """The new layers' labels as MeshLab's layer panel (right of the 3D view) shows them."""
        lines = ml.layer_rows()
        # A row reads "<arrow> <eye> <id> <label> <icons>": the label is a part of the line.
        missing = [t for t in expected if not any(normalise(t) in normalise(ln.text) for ln in lines)]
        if missing:
            raise AssertionError(
                f"the layer panel does not show {missing} (read: {[ln.text for ln in lines]})"
            )
        return f"the layer panel shows {expected}"

    def curve_pixels(self, ml: MeshLab) -> dict[str, int]:
        """Pixels of the 3D view in each curve layer's colour, lit (its points) and flat ("<layer>
        lines": its lines, drawn without lighting), and in MeshLab's grey and in white (lines)."""
        view = Colours(self.screen.screenshot(ml.view_box()))
        counts = {layer: view.lit(c) for layer, c in CURVE_LAYERS.items()}
        counts.update({f"{layer} lines": view.flat(c) for layer, c in CURVE_LAYERS.items()})
        counts.update(grey=view.flat(WIRE_GREY), white=view.flat(WHITE))
        return counts

    def check_points(
        self, ml: MeshLab, layers: int, shown: list[str], name: str | None = None
    ) -> tuple[str, dict[str, int]]:
        """The curve layers as MeshLab draws them by default, with the mesh (layer 0) hidden, since
        the curves lie on its surface and it hides many of them: their points in the layer's
        colour (lit), their lines in MeshLab's grey, and no layer's colour that is not there.
        Returns a note and the pixel counts."""
        ml.hide_layer(0, layers)

        def faults(counts: dict[str, int]) -> str:
            few = [c for c in shown if counts[c] < MIN_PIXELS]
            stray = [c for c in CURVE_LAYERS if c not in shown and counts[c] > MIN_PIXELS // 10]
            if not (few or stray or counts["grey"] < 10 * MIN_PIXELS):
                return ""
            return (
                f"with the mesh hidden, the 3D view shows {counts} pixels: fewer than {MIN_PIXELS} "
                f"in the colour of {few}, more than {MIN_PIXELS // 10} in that of absent {stray}, "
                f"or fewer than {10 * MIN_PIXELS} in MeshLab's line grey {WIRE_GREY}"
            )

        counts = self.settled(ml, lambda c: not faults(c))
        if faults(counts):
            raise AssertionError(faults(counts))
        if name:
            self.shot(name)
        lits = ", ".join(f"{c} {counts[c]}" for c in shown)
        absent = ", ".join(f"{c} {counts[c]}" for c in CURVE_LAYERS if c not in shown)
        return (
            f"mesh hidden: the curve layers' points in their colours (lit pixels: {lits}"
            + (f"; of absent layers: {absent}" if absent else "")
            + f"), their lines in MeshLab's grey ({counts['grey']} pixels)",
            counts,
        )

    def check_coloured_lines(self, ml: MeshLab, before: dict[str, int]) -> str:
        """The README's one click: the ridges layer selected, the wireframe tab of its rendering
        options, "apply to all visible layers" ticked, Color Mesh: every curve layer's lines
        then show in its colour, and none in MeshLab's grey. Vert first, which draws them white
        (that button sets the vertex colour of the triangle wireframe, which these layers lack)."""
        ml.select_layer(f"{self.mesh.stem} ridges")
        words = ml.rendering_tab("wireframe", "Width")  # its Edge Width
        if find_text(words, "ridges", 0.8) is None:
            raise AssertionError(
                f"the rendering options are not the ridges layer's (read: {[w.text for w in words]})"
            )
        apply_all = find_text(words, "layers", 0.8)  # "apply to all visible layers"
        if apply_all is None:
            raise AssertionError(f"no 'apply to all visible layers' (read: {[w.text for w in words]})")
        ml.toggle(ml.check_box_right_of(apply_all))
        lines = [f"{c} lines" for c in CURVE_LAYERS]
        ml.screen.click(ml.word_on_row(words, "Color", "Vert").center)
        vert = self.settled(ml, lambda c: c["grey"] <= before["grey"] // 20)
        coloured = [c for c in lines if vert[c] > 1.2 * before[c] + MIN_PIXELS // 10]
        if vert["white"] < 0.8 * before["grey"] or coloured:
            raise AssertionError(
                f"after Color Vert the 3D view shows {vert} pixels, not white lines where the grey "
                f"ones were ({before['grey']} pixels)"
            )
        ml.screen.click(ml.word_on_row(words, "Color", "Mesh").center)
        after = self.settled(ml, lambda c: c["white"] <= vert["white"] // 20)
        self.shot("gui_curves_coloured.png")
        few = [c for c in lines if after[c] < max(2 * before[c], before[c] + MIN_PIXELS)]
        if few or after["grey"] > before["grey"] // 20:
            raise AssertionError(
                f"after Color Mesh the 3D view shows {after} pixels (before: {before}): the lines of "
                f"{few} are not in their colour, or grey lines are left"
            )
        changes = ", ".join(f"{c} {before[c + ' lines']} -> {after[c + ' lines']}" for c in CURVE_LAYERS)
        return (
            "wireframe tab, apply to all visible layers, Color Mesh: the lines in the layers' colours "
            f"(pixels of each colour, before -> after: {changes}; grey {before['grey']} -> "
            f"{after['grey']}); Color Vert draws them white ({vert['white']} pixels)"
        )

    def settled(self, ml: MeshLab, done, timeout: float = 10) -> dict[str, int]:
        """The curve pixel counts once done(counts) holds (MeshLab has redrawn the 3D view after a
        click), or the last ones after `timeout` seconds."""
        deadline = time.time() + timeout
        while True:
            counts = self.curve_pixels(ml)
            if done(counts) or time.time() > deadline:
                return counts
            time.sleep(0.2)

    def precision_mismatch(self, p: Part) -> None:
        """The double (pymeshlab) build of the plugin in this float MeshLab's plugin folder:
        MeshLab says at start-up that it has the other floating point precision."""
        home = f"{RUN_DIR}/home-mismatch"
        plugins = self.chroot.host(f"{home}/{PLUGIN_FOLDER}")
        plugins.mkdir(parents=True)
        shutil.copy2(meshlab_featreg.plugin_path(), plugins / PLUGIN.name)
        log = open(self.out / "precision_mismatch.log", "wb")
        proc = self.procs.start(
            self.chroot.argv(
                ["meshlab", self.in_root(self.mesh)],
                {
                    "DISPLAY": self.screen.display,
                    "HOME": home,
                    "XDG_RUNTIME_DIR": f"{RUN_DIR}/xdg",
                    "LIBGL_ALWAYS_SOFTWARE": "1",
                },
            ),
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        try:
            title = "Error while loading plugins."
            box = wait_for(
                lambda: next((w for w in self.screen.windows("meshlab") if w.name == title), None),
                60,
                f"the window {title!r}",
            )
            text = " ".join(ln.text for ln in self.screen.read(box.box, lines=True))
            expected = (
                f"{PLUGIN.name} has different floating point precision from the running MeshLab version"
            )
            if coverage(expected, text) < 0.9:
                raise AssertionError(f"MeshLab's plugin error reads {text!r}, not {expected!r}")
            self.screen.screenshot(self.screen.clip(_union([box.box], 8, self.screen.size))).save(
                self.out / "gui_precision_mismatch.png"
            )
            p.notes.append(f"the double build is refused: {text!r}")
        finally:
            self.procs.stop(proc)
            log.close()

    def scripts(self) -> list[Path]:
        shipped = sorted(SHIPPED_SCRIPTS.glob("*.mlx"))
        if shipped:
            return shipped + [self.legacy_script(shipped[0])]
        # No shipped script yet: one saved by pymeshlab, with non-default parameters.
        ms = pymeshlab.MeshSet()
        meshlab_featreg.load()
        ms.load_new_mesh(str(self.mesh))
        ms.apply_filter(STAGE1.name, feature_kind=1)
        ms.apply_filter(STAGE2.name, threshold=0.35)
        ms.apply_filter(STAGE3.name, alpha=0.3)
        ms.apply_filter(STAGE4.name, omega=0.8)
        path = self.run_dir / "pymeshlab_chain.mlx"
        ms.save_filter_script(str(path))
        return [path]

    def legacy_script(self, mlx: Path) -> Path:
        """``mlx`` without the parameters added after the first release, as a script saved then
        has them: MeshLab desktop passes a script's parameter list as it is, and the filters must
        take their defaults for what is missing."""
        tree = ET.parse(mlx)
        for f in tree.getroot().iter("filter"):
            for param in list(f):
                if param.get("name") in ADDED_PARAMETERS:
                    f.remove(param)
        path = self.run_dir / "legacy_chain.mlx"
        tree.write(path, encoding="utf-8")
        return path

    def script(self, p: Part, mlx: Path) -> None:
        local = self.run_dir / mlx.name
        if mlx.resolve() != local.resolve():
            shutil.copy2(mlx, local)
        names = [f.get("name") for f in ET.parse(local).getroot().iter("filter")]
        ml = self.start(f"script_{mlx.stem}", self.mesh)
        ml.click_menu_item([FILTERS_MENU], "Show current filter script")
        dialog = ml.wait_window("Dialog")
        ml.screen.click(ml.button(dialog, "Open").center)
        ml.open_dialog_file("Open Filter Script File", self.in_root(local))
        time.sleep(0.5)
        listed = ml.read(dialog, lines=True)
        absent = [n for n in dict.fromkeys(names) if find_text(listed, n, 0.9) is None]
        ours = [ln for ln in listed if normalise(ln.text).startswith(normalise(PREFIX))]
        if absent or len(ours) != len(names):
            raise AssertionError(
                f"the script dialog does not list the {len(names)} filters of {mlx.name} "
                f"(missing: {absent}; read: {[ln.text for ln in listed]})"
            )
        self.shot(f"gui_script_{mlx.stem}.png", _union([dialog.box], 8, self.screen.size))
        since = len(ml.log())
        ml.screen.click(ml.button(dialog, "Apply").center)

        def done():
            if not ml.alive():
                raise MeshLabError(f"MeshLab exited (code {ml.proc.returncode}) running {mlx.name}")
            box = ml.window_named("Filter Failure")
            if box:
                raise AssertionError(
                    f"{mlx.name} failed in MeshLab: " + " ".join(w.text for w in ml.read(box, lines=True))
                )
            ran = [ln for ln in ml.log()[since:] if ln.startswith("Re-Applied filter")]
            return len(ran) >= len(names)

        wait_for(done, 600, f"the {len(names)} filters of {mlx.name}")
        ml.wait_gone(dialog)
        ref = Reference(self.mesh)
        ref.ms.load_filter_script(str(local))
        ref.ms.apply_filter_script()
        ply = self.run_dir / f"script_{mlx.stem}.ply"
        attributes = ml.export(self.in_root(ply))
        summary = compare_export(
            ply, snapshot_of(ref.ms.current_mesh(), attributes), attributes, f"after {mlx.name}"
        )
        shutil.copy2(ply, self.out / ply.name)
        origin = (
            "shipped"
            if mlx.parent == SHIPPED_SCRIPTS
            else "without the parameters added since the first release"
            if mlx.stem == "legacy_chain"
            else "saved by pymeshlab"
        )
        p.notes.append(f"{mlx.name} ({len(names)} filters, {origin}) = pymeshlab: {summary}")

    def bad_input(self, p: Part, name: str, mesh: Path, steps: list[tuple[Filter, str | None]]) -> None:
        """Applies the steps; where pymeshlab raises, MeshLab must show the same message in its
        failure dialog and stay responsive; where pymeshlab succeeds, MeshLab must too."""
        ml = self.start(name, mesh)
        expected_all = expected_errors(mesh, [f for f, _ in steps])
        for (f, why), expected in zip(steps, expected_all):
            if (expected is None) != (why is None):
                raise AssertionError(
                    f"{f.name} on {name} ({why}): pymeshlab "
                    + ("succeeded" if expected is None else f"failed: {expected}")
                )
            dialog = ml.filter_dialog(MENU_PATH, f.menu)
            outcome, box = ml.apply_dialog(dialog, f.menu)
            if expected is None:
                if outcome != "applied":
                    raise AssertionError(f"{f.menu} failed in MeshLab on {name}")
                ml.close_dialog(dialog)
                continue
            if outcome != "failed":
                raise AssertionError(f"{f.menu} on {name} ({why}) did not fail in MeshLab")
            shown = " ".join(w.text for w in ml.read(box, lines=True))
            c = coverage(expected, shown)
            if c < 0.9:
                raise AssertionError(
                    f"{f.menu} on {name}: the failure dialog shows {shown!r}, "
                    f"not the plugin's message {expected!r} ({c:.0%} of it)"
                )
            if not self.out.joinpath("gui_error.png").exists():
                self.shot("gui_error.png", _union([box.box, dialog.box], 8, self.screen.size))
            ml.dismiss(box)
            ml.close_dialog(dialog)
            ml.check_responsive()
            p.notes.append(
                f"{f.menu.split(':')[0] if f in CHAIN else f.menu} ({why}): "
                "failure dialog with the plugin's message "
                f"({c:.0%} read), MeshLab responsive"
            )

    # driver ---------------------------------------------------------------------------------

    def run(self) -> bool:
        self.prepare()
        t0 = time.time()
        try:
            self.screen = Screen(self.chroot, self.procs)
            self.part("menu and chain", self.menu_and_chain)
            self.part("all stages", self.all_stages)
            for mlx in self.scripts():
                self.part(f"script {mlx.name}", lambda p, m=mlx: self.script(p, m))
            self.part(
                "point cloud",
                lambda p: self.bad_input(p, "point_cloud", self.cloud, [(f, "point cloud") for f in FILTERS]),
            )
            self.part(
                "missing inputs",
                lambda p: self.bad_input(p, "missing_inputs", self.mesh, MISSING_INPUT_STEPS),
            )
            self.part("saved files", self.saved_files)
            self.part("precision mismatch", self.precision_mismatch)
        finally:
            self.stop()
            self.procs.close()
        total = time.time() - t0
        ok = all(p.ok for p in self.parts)
        with open(self.out / "report.txt", "w") as rep:
            for p in self.parts:
                rep.write(f"{p.name}: {'ok' if p.ok else 'FAILED'} ({p.seconds:.1f} s)\n")
                for n in p.notes:
                    rep.write(f"  {n}\n")
                if p.error:
                    rep.write(f"  {p.error}\n")
            rep.write(f"total {total:.1f} s (OCR {self.screen.ocr_seconds:.1f} s)\n")
        print(
            f"[gui test] {'passed' if ok else 'FAILED'}: {sum(p.ok for p in self.parts)}/{len(self.parts)} "
            f"parts in {total:.0f} s (OCR {self.screen.ocr_seconds:.0f} s); "
            f"screenshots and report in {self.out}"
        )
        return ok


def _union(boxes, margin: int, limit) -> tuple[int, int, int, int]:
    x0 = max(0, min(b[0] for b in boxes) - margin)
    y0 = max(0, min(b[1] for b in boxes) - margin)
    x1 = min(limit[0], max(b[2] for b in boxes) + margin)
    y1 = min(limit[1], max(b[3] for b in boxes) + margin)
    return (x0, y0, x1, y1)


def main() -> int:
    if len(sys.argv) > 2 and sys.argv[1] == "--expected-errors":
        return _print_expected_errors(sys.argv[2], sys.argv[3:])
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=REPO / "out" / "gui")
    ap.add_argument("--mesh", type=Path, default=REPO / "sample_meshes" / "registry" / "lion-head.off")
    ap.add_argument("--docs", type=Path, help="copy the README's screenshots here when the test passes")
    args = ap.parse_args()
    # SIGTERM (e.g. from the root's run wrapper or a timeout) unwinds like Ctrl-C, so that every
    # MeshLab and the X server are stopped by the finally blocks.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    root = os.environ.get("FEATREG_GUI_ROOT")
    if not root:
        print("FEATREG_GUI_ROOT is not set: run this through 'make gui-test'", file=sys.stderr)
        return 2
    if not args.mesh.is_file():
        print(f"{args.mesh} missing: run 'make meshes'", file=sys.stderr)
        return 2
    names = {f.name for f in FILTERS}
    if names != set(meshlab_featreg.FILTERS):
        print(
            f"the test's FILTERS {sorted(names)} differ from meshlab_featreg.FILTERS "
            f"{sorted(meshlab_featreg.FILTERS)}: extend the test",
            file=sys.stderr,
        )
        return 1
    test = GuiTest(Path(root), args.out.resolve(), args.mesh)
    ok = test.run()
    if ok and args.docs:
        args.docs.mkdir(parents=True, exist_ok=True)
        script_shots = sorted(args.out.glob("gui_script_*.png"))
        if script_shots:
            shutil.copy2(script_shots[0], args.out / "gui_script.png")
        for name in DOC_SHOTS:
            shutil.copy2(args.out / name, args.docs / name)
        print(f"[gui test] copied {', '.join(DOC_SHOTS)} to {args.docs}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
