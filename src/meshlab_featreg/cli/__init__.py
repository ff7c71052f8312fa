"""The ``meshlab-featreg`` command (also ``python -m meshlab_featreg``).

Subcommands:

- ``extract IN [-o OUTPREFIX] [--kinds convex,concave] [--preset NAME] [--param NAME=VALUE ...]
  [--png FILE] [--save-script FILE.mlx]``: the four stages on one mesh, files as
  :meth:`FeatureResult.save` writes them;
- ``batch IN... -o OUTDIR [--jobs N | --scheduler ADDRESS] [--resume]``: the same on many
  meshes (files, folders, glob patterns) in local worker processes or as tasks on a Dask
  cluster (:mod:`meshlab_featreg.cli.batch`), with a progress bar on stderr; a mesh that fails
  is reported and skipped; a summary table at the end; exit status 1 if any mesh failed;
- ``run-script FILE.mlx IN -o OUT``: replay a MeshLab filter script (this plugin's filters and
  MeshLab's own) on a mesh, with the plugin loaded;
- ``parameters``: the stage parameters, their defaults and the presets.

Errors are reported as one line on stderr (no traceback): exit status 2 for a bad command line,
1 for a failure.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import json
import os
import re
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn, TextIO

from ..filter_scripts import ScriptError, check_script, read_script
from . import batch as _engine  # the module stays meshlab_featreg.cli.batch
from .batch import (
    CONNECT_TIMEOUT,
    MESH_SUFFIXES,
    BatchOutcome,
    Progress,
    default_jobs,
    expand_inputs,
    summary_table,
    unique_prefixes,
)

__all__ = [
    "BatchOutcome",
    "CommandError",
    "MESH_SUFFIXES",
    "Progress",
    "build_parser",
    "expand_inputs",
    "main",
    "summary_lines",
    "summary_table",
    "unique_prefixes",
]

PROG = "meshlab-featreg"


class CommandError(Exception):
    """A failure to report as one line, with exit status 1."""


class UsageError(CommandError):
    """A bad command line (a value out of its range, a bad output name), reported as one line
    with exit status 2, as argparse reports the others."""


def _status(quiet: bool, text: str) -> None:
    """A progress line on stderr, only when stderr is a terminal (not in logs or pipes)."""
    if not quiet and sys.stderr.isatty():
        print(f"{PROG}: {text}", file=sys.stderr, flush=True)


def _print_json(data: Any) -> None:
    print(json.dumps(data, indent=2, default=str))


class _Parser(argparse.ArgumentParser):
    """Usage errors as one line (and a pointer to --help), exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _one_line(e: BaseException) -> str:
    return " ".join(str(e).split()) or type(e).__name__


# ------------------------------------------------------------------------------ arguments


SWITCH_VALUES = {
    "1": True,
    "true": True,
    "yes": True,
    "on": True,
    "0": False,
    "false": False,
    "no": False,
    "off": False,
}


def _parse_param(text: str) -> tuple[str, bool | int | float]:
    """``NAME=VALUE`` with a number as the value (an integer where the parameter needs one, and
    1/0, true/false, yes/no or on/off for a switch such as ``cut_mesh``)."""
    from ..parameters import CONTROLLED, parameter_names, stage_parameters

    name, sep, value = text.partition("=")
    name, value = name.strip(), value.strip()
    if not sep or not name or not value:
        raise argparse.ArgumentTypeError(f"{text!r} is not NAME=VALUE")
    if name in CONTROLLED:
        raise argparse.ArgumentTypeError(f"{name}: set by --kinds, not as a parameter")
    try:
        defaults = {p: v for values in stage_parameters().values() for p, v in values.items()}
    except Exception as e:  # e.g. the plugin is not built
        raise argparse.ArgumentTypeError(_one_line(e)) from None
    if name not in defaults:
        raise argparse.ArgumentTypeError(
            f"{name}: unknown parameter; valid parameters: {', '.join(parameter_names())}"
        )
    if isinstance(defaults[name], bool):
        if value.lower() not in SWITCH_VALUES:
            raise argparse.ArgumentTypeError(f"{name} must be 1 or 0 (true or false), got {value!r}")
        return name, SWITCH_VALUES[value.lower()]
    try:
        number: int | float = int(value) if isinstance(defaults[name], int) else float(value)
    except ValueError:
        kind = "an integer" if isinstance(defaults[name], int) else "a number"
        raise argparse.ArgumentTypeError(f"{name} must be {kind}, got {value!r}") from None
    return name, number


def _parse_kinds(text: str) -> tuple[str, ...]:
    from ..parameters import _check_kinds

    try:
        return _check_kinds(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e).removeprefix("kinds: ")) from None


def _parse_preset(text: str) -> str:
    from ..presets import preset_parameters

    if text.strip().lower() == "custom":
        return text
    try:
        preset_parameters(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"{e}, or custom") from None
    return text


def _parse_view(text: str) -> Any:
    """``auto``, ``AZIMUTH,ELEVATION`` in degrees, or ``X,Y,Z`` (a direction towards the
    viewer, +y up)."""
    if text.strip().lower() == "auto":
        return None
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        values = []
    if len(values) == 2:
        return tuple(values)
    if len(values) == 3 and any(values):
        return {"direction": tuple(values)}
    raise argparse.ArgumentTypeError(f"{text!r} is not 'auto', AZIMUTH,ELEVATION or a direction X,Y,Z")


def _parse_size(text: str) -> tuple[int, int]:
    from ..result import _size

    try:
        w, _, h = text.lower().partition("x")
        return _size((int(w), int(h or w)))
    except ValueError as e:
        raise argparse.ArgumentTypeError(
            _one_line(e) if "pixels" in str(e) else f"{text!r} is not N or WxH pixels"
        ) from None


def _parse_refine(text: str) -> float | str:
    from ..pipeline import check_refine

    try:
        return check_refine(text if text in ("auto", "off") else float(text))
    except ValueError as e:
        raise argparse.ArgumentTypeError(_one_line(e).removeprefix("refine: ")) from None


def _add_pipeline_options(p: argparse.ArgumentParser) -> None:
    from ..presets import PRESET_ORDER

    p.add_argument(
        "--kinds",
        type=_parse_kinds,
        default=("convex", "concave"),
        metavar="KINDS",
        help="convex (ridges), concave (ravines) or convex,concave (default), in the order they run",
    )
    p.add_argument(
        "--preset",
        type=_parse_preset,
        metavar="NAME",
        help="a row of the paper's Table 2 for threshold, lambda1, lambda2, nu, dt, "
        f"alpha and omega: {', '.join(PRESET_ORDER)} (default: the filters' "
        "defaults, the buddha_head row); --param overrides its values",
    )
    p.add_argument(
        "--param",
        type=_parse_param,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a stage parameter by its filter parameter name, e.g. --param "
        "threshold=0.5 --param alpha=0.3 (repeat for several; "
        "'meshlab-featreg parameters' lists them)",
    )
    p.add_argument(
        "--refine",
        type=_parse_refine,
        default="auto",
        metavar="auto|off|PCT",
        help="auto (default): on a coarse CAD tessellation, whose faces span from crease to "
        "crease, run the stages on a copy with its long edges split at their midpoints (the "
        "results stay on the mesh's own vertices); PCT: split the edges longer than PCT%% of "
        "the bounding box diagonal, on any mesh; off: the mesh as given",
    )
    p.add_argument(
        "--no-repair",
        dest="repair",
        action="store_false",
        help="refuse a mesh with duplicated vertices, zero-area faces, non-manifold edges or "
        "inconsistently oriented faces, and run unstitched patches as given (by default the stages "
        "run on a copy that the MeshLab filter the refusal or the log names has repaired)",
    )
    p.add_argument(
        "--size",
        type=_parse_size,
        default=(900, 900),
        metavar="N|WxH",
        help="picture size in pixels (default 900)",
    )
    p.add_argument(
        "--view",
        type=_parse_view,
        default=None,
        metavar="VIEW",
        help="picture view: auto (default), AZIMUTH,ELEVATION in degrees or a "
        "direction X,Y,Z towards the viewer",
    )
    p.add_argument(
        "--boundaries",
        action="store_true",
        help="draw the regions' boundaries in the picture as well as the curves",
    )
    p.add_argument("--flat", action="store_true", help="flat shading in the picture (CAD parts)")


def _add_batch_parser(sub: Any) -> None:
    """The ``batch`` subcommand and its options (:mod:`meshlab_featreg.cli.batch` runs it)."""
    ba = sub.add_parser(
        "batch",
        help="the four stages on many meshes, in parallel",
        description="Run 'extract' on many meshes in parallel worker processes, "
        "or as tasks on a Dask cluster (--scheduler). IN: mesh files, folders "
        "(their mesh files, not recursive) or glob patterns ('**' recurses). Per "
        "mesh the files of 'extract' go into OUTDIR (and a picture with --png), "
        "each written atomically, then OUTDIR/<name>_manifest.json, which marks "
        "the set complete; OUTDIR/batch_summary.csv gets the table printed at "
        "the end. A mesh that fails is reported and skipped; the exit status is "
        "1 if any failed.",
    )
    ba.add_argument("inputs", nargs="+", metavar="IN", help="mesh files, folders or globs")
    ba.add_argument(
        "-o",
        "--output",
        required=True,
        type=Path,
        metavar="OUTDIR",
        help="output folder (created if missing)",
    )
    ba.add_argument(
        "-j",
        "--jobs",
        type=_positive_int,
        default=None,
        metavar="N",
        help=f"local worker processes (default: the number of cores, {default_jobs()})",
    )
    ba.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run each mesh as a task on the Dask cluster of this scheduler (e.g. "
        "tcp://host:8786); its workers need meshlab-featreg installed and the "
        "files on a shared filesystem at the same paths (needs "
        "'pip install meshlab-featreg[cluster]')",
    )
    ba.add_argument(
        "--connect-timeout",
        type=float,
        default=CONNECT_TIMEOUT,
        metavar="SECONDS",
        help=f"give up on reaching the scheduler after this long (default {CONNECT_TIMEOUT:g})",
    )
    ba.add_argument(
        "--resume",
        action="store_true",
        help="skip the meshes whose outputs in OUTDIR are complete and were made "
        "from the same input file, options and package version",
    )
    ba.add_argument(
        "--timeout",
        type=float,
        default=None,
        metavar="SECONDS",
        help="give up on a mesh after this long (default: no limit)",
    )
    _add_pipeline_options(ba)
    ba.add_argument("--png", action="store_true", help="also write OUTDIR/<name>.png")
    ba.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    _add_output_options(
        ba,
        quiet="print nothing but errors (no table, no progress bar)",
        json="print one JSON record per mesh (mesh, status, row or error) instead of the table",
    )


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog=PROG,
        description="Smooth feature regions and feature curves (ridges "
        "and ravines) of triangle meshes: the four stages of the meshlab-featreg "
        "MeshLab filters, on one mesh, on many, or as a MeshLab filter script.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    _add_extract_parser(sub)
    _add_batch_parser(sub)
    _add_run_script_parser(sub)
    _add_listing_parsers(sub)
    return parser


def _add_output_options(p: argparse.ArgumentParser, quiet: str, json: str) -> None:
    """-q and --json, which every subcommand has."""
    p.add_argument("-q", "--quiet", action="store_true", help=quiet)
    p.add_argument("--json", action="store_true", help=json)


def _add_extract_parser(sub: Any) -> None:
    ex = sub.add_parser(
        "extract",
        help="the four stages on one mesh",
        description="Run the four stages (feature weights, raw regions, smooth "
        "regions, curves) for each kind on one mesh and write "
        "OUTPREFIX_features.ply (every per-vertex result as a property), "
        "OUTPREFIX_<kind>_boundaries.obj, OUTPREFIX_ridges.obj, "
        "OUTPREFIX_ravines.obj and OUTPREFIX_summary.json.",
    )
    ex.add_argument("input", type=Path, metavar="IN", help="mesh file (any format MeshLab reads)")
    ex.add_argument(
        "-o",
        "--output",
        metavar="OUTPREFIX",
        help="prefix of the files written (default: IN's name in the current "
        "folder; a folder: IN's name in it)",
    )
    _add_pipeline_options(ex)
    ex.add_argument(
        "--png",
        type=Path,
        metavar="FILE",
        help="also write a picture: regions red (convex) and blue (concave), curves drawn over them",
    )
    ex.add_argument(
        "--save-script",
        type=Path,
        metavar="FILE.mlx",
        help="also write the filter chain that ran as a MeshLab filter script",
    )
    _add_output_options(
        ex,
        quiet="print nothing but errors",
        json="print a machine-readable summary (files, counts, seconds) as JSON instead",
    )


def _add_run_script_parser(sub: Any) -> None:
    rs = sub.add_parser(
        "run-script",
        help="replay a MeshLab filter script (.mlx) on a mesh",
        description="Load IN, apply every filter of FILE.mlx (this plugin's and "
        "MeshLab's own, as saved by MeshLab's Filters > Show current filter "
        "script, pymeshlab's save_filter_script or 'extract --save-script') and "
        "save the current mesh to OUT, with its custom per-vertex attributes "
        "when the format can hold them (PLY). With --layers the other layers "
        "(e.g. the boundary and curve polylines) are saved beside OUT.",
    )
    rs.add_argument(
        "script",
        type=Path,
        metavar="FILE.mlx",
        help="MeshLab filter script, or the name of a shipped one (see 'scripts')",
    )
    rs.add_argument("input", type=Path, metavar="IN", help="mesh file")
    rs.add_argument(
        "-o",
        "--output",
        required=True,
        type=Path,
        metavar="OUT",
        help="mesh file to write (format by its extension)",
    )
    rs.add_argument(
        "--layers",
        action="store_true",
        help="also save every other layer as OUT's name + _<layer name> (edge-only layers as OBJ polylines)",
    )
    _add_output_options(
        rs,
        quiet="print nothing but errors",
        json="print a machine-readable summary (files, filters and their seconds) as JSON",
    )


def _add_listing_parsers(sub: Any) -> None:
    pa = sub.add_parser(
        "parameters",
        help="list the stage parameters, defaults and presets",
        description="List every stage parameter (name, stage filter, default) and "
        "the presets of the paper's Table 2.",
    )
    sc = sub.add_parser(
        "scripts",
        help="list the shipped MeshLab filter scripts",
        description="List the .mlx filter scripts shipped with the package (one per "
        "preset of the paper's Table 2) and where they are; 'run-script NAME IN' "
        "runs one by name.",
    )
    for p in (pa, sc):
        _add_output_options(p, quiet="print nothing (check only)", json="print the list as JSON")


def _version() -> str:
    from .. import __version__

    return __version__


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return n


# -------------------------------------------------------------------------------- extract


def _output_prefix(mesh: Path, output: str | None) -> Path:
    if output is None:
        return Path.cwd() / mesh.stem
    out = Path(output)
    if output.endswith(("/", os.sep)) or out.is_dir():
        return out / mesh.stem
    return out


def _render_options(args: argparse.Namespace) -> dict[str, Any]:
    return {
        "view": args.view,
        "size": args.size,
        "boundaries": args.boundaries,
        "shading": "flat" if args.flat else "smooth",
    }


def summary_lines(result: Any) -> list[str]:
    """The mesh, one line per kind (regions and curves) and the seconds per stage."""
    from ..names import CURVE_NAMES

    lines = [f"{result.name}: {len(result.vertices)} vertices, {len(result.faces)} faces"]
    if result.prepared is not None:
        lines.append(
            f"the stages ran on a copy ({len(result.prepared.vertices)} vertices) prepared by "
            + ", ".join(result.preparation)
            + "; --no-repair and --refine off take the mesh as given"
        )
    elif result.coarse_tessellation:
        lines.append(
            "a coarse CAD tessellation (its faces span from crease to crease, so regions cover whole "
            "faces): --refine PCT runs the stages with the edges longer than PCT% of the diagonal split"
        )
    if result.turned:
        lines.append(
            "the faces point inward: convex and concave are read for the outside "
            "(--param orientation=1 keeps the faces as given)"
        )
    if result.spikes:
        lines.append(
            f"{result.spikes} spikes (vertices that stand out of the surface alone) taken on the surface "
            "of their neighbours (--param ignore_spikes=0 measures them as they are)"
        )
    components, vertices = result.small_components
    if components:
        lines.append(
            f"{components} small components ({vertices} vertices) left out of the weights' unit; if they "
            "are debris, remove them first (pymeshlab: meshing_remove_connected_component_by_face_number)"
        )
    for kind in result.kinds:
        c = result.by_kind[kind].counts()
        lines.append(
            f"{kind}: {c['raw_regions']} raw regions -> {c['regions']} smooth regions "
            f"({c['region_vertices']} vertices, {c['boundaries']} boundaries), "
            f"{c['curves']} {CURVE_NAMES[kind]} ({c['junctions']} junctions, "
            f"length {c['curve_length']:.4g})"
        )
    t = result.timings
    lines.append(
        "seconds: " + ", ".join(f"{k} {v:.3f}" for k, v in t.items()) + f", total {sum(t.values()):.3f}"
    )
    return lines


def cmd_extract(args: argparse.Namespace) -> int:
    from ..pipeline import extract

    if args.png is not None and args.png.suffix.lower() != ".png":
        raise UsageError(f"--png: {args.png} must end with .png")
    if args.save_script is not None and args.save_script.suffix.lower() != ".mlx":
        raise UsageError(f"--save-script: {args.save_script} must end with .mlx")
    prefix = _output_prefix(args.input, args.output)
    seconds: dict[str, float] = {}
    start = time.perf_counter()
    _status(args.quiet, f"reading {args.input} and running the four stages ({', '.join(args.kinds)})")
    try:
        result = extract(
            args.input,
            kinds=args.kinds,
            preset=args.preset,
            refine=args.refine,
            repair=args.repair,
            **dict(args.param),
        )
    except ValueError as e:
        # A value the filters refuse is a bad command line (exit 2); a mesh they refuse is not.
        head = str(e).split(":", 1)[0].split(" ", 1)[0]
        if head in dict(args.param) or head in ("kinds", "preset"):
            raise UsageError(f"--param {e}" if head in dict(args.param) else str(e)) from None
        raise
    seconds["extract"] = time.perf_counter() - start
    seconds["filters"] = sum(result.timings.values())
    _status(args.quiet, f"saving {prefix}_*")
    start = time.perf_counter()
    paths = result.save(prefix)
    if args.save_script is not None:
        paths.append(result.save_script(args.save_script))
    seconds["save"] = time.perf_counter() - start
    if args.png is not None:
        _status(args.quiet, f"rendering {args.png}")
        start = time.perf_counter()
        paths.append(result.render(args.png, **_render_options(args)))
        seconds["render"] = time.perf_counter() - start
    if args.json:
        _print_json(
            {
                "mesh": str(args.input),
                "files": [str(p) for p in paths],
                "counts": result.counts(),
                "timings": result.timings,
                "seconds": seconds,
            }
        )
    elif not args.quiet:
        for path in paths:
            print(path)
        for line in summary_lines(result):
            print(line)
        print(
            "wall seconds: "
            + ", ".join(f"{k} {v:.3f}" for k, v in seconds.items())
            + " (extract = load + filters + reading the results)"
        )
    return 0


# ---------------------------------------------------------------------------------- batch


def print_table(rows: Sequence[Sequence[str]], stream: TextIO | None = None) -> None:
    """The summary table: names and status left-aligned, numbers right-aligned."""
    widths = [max(len(r[c]) for r in rows) for c in range(len(rows[0]))]
    for r in rows:
        print(
            "  ".join(
                cell.ljust(w) if c < 2 else cell.rjust(w) for c, (cell, w) in enumerate(zip(r, widths))
            ).rstrip(),
            file=stream or sys.stdout,
        )


def cmd_batch(args: argparse.Namespace) -> int:
    if args.timeout is not None and args.timeout <= 0:
        raise UsageError(f"--timeout must be positive, got {args.timeout:g}")
    if args.connect_timeout <= 0:
        raise UsageError(f"--connect-timeout must be positive, got {args.connect_timeout:g}")
    if args.scheduler and args.jobs is not None:
        print(
            f"{PROG} batch: warning: --jobs has no effect with --scheduler (the cluster's "
            "workers run the meshes)",
            file=sys.stderr,
        )
    try:
        outcomes = _engine.batch(
            args.inputs,
            args.output,
            args.scheduler,
            jobs=args.jobs,
            timeout=args.timeout,
            kinds=args.kinds,
            preset=args.preset,
            refine=args.refine,
            repair=args.repair,
            png=args.png,
            render=_render_options(args),
            resume=args.resume,
            progress=not (args.no_progress or args.quiet or args.json),
            connect_timeout=args.connect_timeout,
            **dict(args.param),
        )
    except ValueError as e:  # e.g. a parameter value out of range: once, not once per mesh
        message = str(e).removeprefix("paths: ")
        head = message.split(":", 1)[0].split(" ", 1)[0]
        error = UsageError if head in dict(args.param) or head in ("kinds", "preset") else CommandError
        raise error(message) from None
    failed = [o for o in outcomes if o.error is not None]
    if args.json:
        _print_json([{"mesh": o.mesh, "status": o.status, "row": o.row, "error": o.error} for o in outcomes])
    elif not args.quiet:
        print_table(summary_table(outcomes))
    for o in failed:
        print(f"{PROG} batch: failed: {o.mesh}: {o.error}", file=sys.stderr)
    skipped = sum(o.skipped for o in outcomes)
    done = len(outcomes) - len(failed) - skipped
    if not (args.quiet or args.json):
        print(
            f"{len(outcomes)} meshes: {done} done, "
            + (f"{skipped} skipped (complete, --resume), " if skipped else "")
            + f"{len(failed)} failed; results in {args.output}"
        )
    return 1 if failed else 0


# ----------------------------------------------------------------------------- run-script


def _layer_name(label: str, source: str) -> str:
    """A file name part for a layer: its label without the source mesh's name in front
    ("lion-head ridges" -> "ridges", "lion-head convex boundaries(1)" -> "convex_boundaries-1";
    the filters name a layer after the mesh without its extension, older ones with it)."""
    stem, suffix = os.path.splitext(source)
    m = re.match(
        "(?:"
        + re.escape(stem)
        + "|"
        + re.escape(stem.replace(".", "_"))
        + r")(\(\d+\))?(?:"
        + re.escape(suffix)
        + r")?\s+(.*)",
        label,
    )
    if source and m:
        label = m.group(2)
    label = re.sub(r"\((\d+)\)", r"-\1", label.strip())
    keep = "".join(c if c.isalnum() or c in "-_." else "_" for c in label)
    return keep.strip("._-") or "layer"


@contextlib.contextmanager
def _quiet_output() -> Iterator[None]:
    """Silence what the C++ side prints on the process's standard output and error
    (pymeshlab's script reader reports every filter it reads)."""
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:  # no such file descriptors
        yield
        return
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 1)
            os.dup2(null.fileno(), 2)
            yield
    finally:
        try:
            ctypes.CDLL(None).fflush(None)  # C and C++ buffers, while they still go nowhere
        except (OSError, AttributeError):
            pass
        for fd, copy in zip((1, 2), saved):
            os.dup2(copy, fd)
            os.close(copy)


def script_filters(path: Path) -> list[ET.Element]:
    """The filter elements of a MeshLab filter script, in order; ``CommandError`` if the file
    is not one."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        raise CommandError(f"{path} is not a MeshLab filter script: {_one_line(e)}") from None
    if root.tag != "FilterScript":
        raise CommandError(
            f"{path} is not a MeshLab filter script (its root element is <{root.tag}>, not <FilterScript>)"
        )
    filters = [e for e in root if e.tag in ("filter", "xmlfilter")]
    if not filters:
        raise CommandError(f"{path} holds no filter")
    return filters


def apply_script(ms: Any, path: Path, report: TextIO | None = None) -> float:
    """Apply the filters of the script ``path`` to ``ms`` one at a time (so that a failure names
    the filter; the result is that of ``ms.apply_filter_script()``); return the seconds spent.
    ``report``: a line per filter with its time."""
    import pymeshlab

    filters = script_filters(path)
    checked = read_script(path)
    total = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        one = Path(tmp) / "filter.mlx"
        for i, element in enumerate(filters, 1):
            name = element.get("name", "?")
            one.write_text(
                "<!DOCTYPE FilterScript>\n<FilterScript>\n"
                + ET.tostring(element, encoding="unicode")
                + "</FilterScript>\n",
                encoding="utf-8",
            )
            with _quiet_output():
                ms.load_filter_script(str(one))
            start = time.perf_counter()
            try:
                ms.apply_filter_script()
            except pymeshlab.PyMeshLabException as e:
                from ..pipeline import recover_after_failure

                recover_after_failure(ms)
                detail = _one_line(e)
                if "Something really bad happened" in detail:
                    detail = "pymeshlab cannot apply it (unknown filter, or a parameter it does not know)"
                # the line of the parameter the message names (the plugin's start with it)
                lines = [
                    int(a["__line__"])
                    for a in checked[i - 1].params
                    if a.get("name") and re.search(rf"\b{re.escape(a['name'])}\b", detail)
                ]
                raise CommandError(
                    f"{path}:{(lines or [checked[i - 1].line])[0]}: filter {i} of "
                    f"{len(filters)} ({name!r}) failed: {detail}"
                ) from None
            seconds = time.perf_counter() - start
            total += seconds
            if report is not None:
                print(f"{i}/{len(filters)} {name}: {seconds:.3f} s", file=report)
    return total


def cmd_run_script(args: argparse.Namespace) -> int:
    import pymeshlab

    from ..pipeline import load_mesh_file
    from ..plugin import load

    args.script = _script_path(args.script)
    for what, path in (("FILE.mlx", args.script), ("IN", args.input)):
        if not path.is_file():
            raise CommandError(
                f"{what}: {path} does not exist" if not path.exists() else f"{what}: {path} is not a file"
            )
    if not args.output.suffix:
        raise UsageError(f"-o: {args.output} needs a file extension (the format to write)")
    _check_output_format(args.output)
    script_filters(args.script)  # a bad script fails before the mesh is read
    try:
        check_script(args.script)  # so does a value that pymeshlab would replace by its default
    except ScriptError as e:
        raise CommandError(str(e)) from None
    load()
    ms = pymeshlab.MeshSet()
    try:
        load_mesh_file(ms, args.input, f"cannot read {args.input}")
    except ValueError as e:
        raise CommandError(str(e)) from None
    source = ms.current_mesh().label()
    seconds = apply_script(ms, args.script, None if args.quiet or args.json else sys.stdout)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    written = [_save_current(ms, args.output)]
    if args.layers:
        current = ms.current_mesh_id()
        used: set[str] = set()
        for i in range(ms.mesh_number()):
            if not ms.mesh_id_exists(i) or i == current:
                continue
            ms.set_current_mesh(i)
            m = ms.current_mesh()
            suffix = ".obj" if m.face_number() == 0 and m.edge_number() > 0 else args.output.suffix
            name = base = f"{args.output.stem}_{_layer_name(m.label(), source)}"
            k = 1
            while name in used:
                k += 1
                name = f"{base}-{k}"
            used.add(name)
            written.append(_save_current(ms, args.output.with_name(name + suffix)))
        ms.set_current_mesh(current)
    m = ms.current_mesh()
    if args.json:
        _print_json(
            {
                "script": str(args.script),
                "mesh": str(args.input),
                "files": [str(p) for p in written],
                "vertices": m.vertex_number(),
                "faces": m.face_number(),
                "layers": ms.mesh_number(),
                "seconds": seconds,
            }
        )
    elif not args.quiet:
        for path in written:
            print(path)
        print(
            f"{args.script.name} on {args.input.name}: {m.vertex_number()} vertices, "
            f"{m.face_number()} faces, {ms.mesh_number()} layers, {seconds:.3f} s"
        )
    return 0


def _script_path(script: Path) -> Path:
    """FILE.mlx as given, or the shipped script of that name when no such file exists."""
    from ..filter_scripts import SHIPPED_SCRIPTS, shipped_script

    if script.exists() or script.parent != Path("."):
        return script
    name = script.name if script.name.endswith(".mlx") else f"{script.name}.mlx"
    return shipped_script(name) if name in SHIPPED_SCRIPTS else script


def _check_output_format(path: Path) -> None:
    """UsageError when pymeshlab cannot write a mesh with ``path``'s extension (tried on one
    triangle in a scratch folder, before any work)."""
    import numpy as np
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(np.eye(3), np.array([[0, 1, 2]])))
    with tempfile.TemporaryDirectory() as tmp, _quiet_output():
        try:
            ms.save_current_mesh(str(Path(tmp) / f"probe{path.suffix}"))
        except pymeshlab.PyMeshLabException:
            raise UsageError(
                f"-o: {path}: pymeshlab cannot write {path.suffix!r} files (use e.g. .ply, .obj, .off, .stl)"
            ) from None


def _save_current(ms: Any, path: Path) -> Path:
    """Save the current mesh; into formats that can hold them (PLY), with every custom
    per-vertex attribute."""
    import pymeshlab

    try:
        flags = {
            k: True
            for k in ms.filter_parameter_values(path.suffix.lower().lstrip("."))
            if k.startswith("__ca_vs__")
        }
    except pymeshlab.PyMeshLabException:
        flags = {}
    try:
        ms.save_current_mesh(str(path), **flags)
    except pymeshlab.PyMeshLabException as e:
        raise CommandError(f"cannot write {path}: {_one_line(e)}") from None
    return path


# ----------------------------------------------------------------------------- parameters


def cmd_scripts(args: argparse.Namespace) -> int:
    from ..filter_scripts import SHIPPED_SCRIPTS, shipped_script

    rows = [
        {"name": Path(f).stem, "preset": preset, "path": str(shipped_script(f))}
        for f, preset in SHIPPED_SCRIPTS.items()
    ]
    if args.json:
        _print_json(rows)
    elif not args.quiet:
        for r in rows:
            print(f"{r['name']:<14} {r['preset']:<12} {r['path']}")
    return 0


def cmd_parameters(args: argparse.Namespace) -> int:
    from ..names import STAGES
    from ..parameters import stage_parameters
    from ..presets import PRESET_DESCRIPTIONS, PRESET_ORDER, PRESETS

    stage_of = {name: key for key, name in STAGES}
    if args.json:
        _print_json(
            {
                "parameters": [
                    {"name": p, "stage": stage_of[stage], "filter": stage, "default": v}
                    for stage, values in stage_parameters().items()
                    for p, v in values.items()
                ],
                "presets": {k: PRESETS[k] for k in PRESET_ORDER},
            }
        )
        return 0
    if args.quiet:
        return 0
    rows = [("parameter", "stage", "default")]
    for stage, values in stage_parameters().items():
        rows += [
            (p, f"{stage_of[stage]} ({stage})", str(v).lower() if isinstance(v, bool) else f"{v:g}")
            for p, v in values.items()
        ]
    widths = [max(len(r[c]) for r in rows) for c in range(3)]
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
    print("\npresets (--preset NAME; --param overrides their values):")
    names = list(PRESETS[PRESET_ORDER[0]])
    print("  " + "name".ljust(12) + "".join(n.rjust(10) for n in names))
    for preset in PRESET_ORDER:
        print("  " + preset.ljust(12) + "".join(f"{PRESETS[preset][n]:g}".rjust(10) for n in names))
    for preset in PRESET_ORDER:
        print(f"  {preset}: {PRESET_DESCRIPTIONS[preset]}")
    return 0


# ----------------------------------------------------------------------------------- main


COMMANDS = {
    "extract": cmd_extract,
    "batch": cmd_batch,
    "run-script": cmd_run_script,
    "parameters": cmd_parameters,
    "scripts": cmd_scripts,
}


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except KeyboardInterrupt:
        return 130
    if args.command is None:
        print(
            f"{PROG}: error: choose a command: {', '.join(COMMANDS)} (see '{PROG} --help')", file=sys.stderr
        )
        return 2
    prog = f"{PROG} {args.command}"
    if getattr(args, "view", None) is not None and not getattr(args, "png", None):
        print(f"{prog}: warning: --view has no effect without --png", file=sys.stderr)
    try:
        return COMMANDS[args.command](args)
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (e.g. '| head -1'): stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so that the final flush at exit does not fail again
        return 141
    except UsageError as e:
        print(f"{prog}: error: {_one_line(e)}", file=sys.stderr)
        return 2
    except Exception as e:  # any failure: one clear line, no traceback
        print(f"{prog}: error: {_one_line(e)}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
