"""The colours of the suite in Python, written once: those of the plugin (filters/plugin/palette.h,
which the all-stages filter paints on the mesh and the layers; tests/test_all_stages.py checks
that these are those) and the two that only the pictures use."""

from __future__ import annotations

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
