"""The colours of the suite in Python, written once: those of the plugin (filters/plugin/palette.h,
which the all-stages filter paints on the mesh and the layers; tests/test_all_stages.py checks
that these are those) and the two that only the pictures use; :func:`region_colors` paints the
regions of both kinds on the vertices."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

#: The regions as the paper's Fig. 8 (palette::kRegion), and a vertex in both (palette::kBoth).
REGION = {"convex": (220, 45, 40), "concave": (50, 95, 220)}
BOTH = (150, 60, 175)
#: The surface outside every region (palette::kSurface).
SURFACE = (200, 200, 200)
#: The boundary layers (palette::kBoundary); the pictures draw the curves over the regions in it.
DARK = {"convex": (110, 0, 0), "concave": (0, 20, 100)}
#: The curve layers, ridges and ravines (palette::kCurve).
CURVE = {"convex": (220, 30, 30), "concave": (30, 60, 220)}
#: The boundaries in pictures (``render(boundaries=True)``), bright against the regions.
BOUNDARY_PICTURE = {"convex": (255, 200, 40), "concave": (40, 220, 220)}


def region_colors(
    convex: np.ndarray,
    concave: np.ndarray,
    surface: Sequence[int] = SURFACE,
    colors: Mapping[str, Sequence[int]] = REGION,
    both: Sequence[int] = BOTH,
) -> np.ndarray:
    """Per-vertex RGB (uint8, (n, 3)) of two boolean masks: ``colors["convex"]`` where only
    ``convex`` is set, ``colors["concave"]`` where only ``concave`` is, ``both`` where both are
    and ``surface`` elsewhere (by default the colours of the paper's Fig. 8)."""
    convex, concave = np.asarray(convex, dtype=bool), np.asarray(concave, dtype=bool)
    rgb = np.tile(np.array(surface, dtype=np.uint8), (len(convex), 1))
    rgb[convex & ~concave] = colors["convex"]
    rgb[concave & ~convex] = colors["concave"]
    rgb[convex & concave] = both
    return rgb
