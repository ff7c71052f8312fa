"""Counting the pixels of a colour in a screenshot, as MeshLab draws it: flat (lines, drawn without
lighting, keep their colour exactly) or lit (points are shaded by their normal, so they show
their colour darkened, or slightly brightened where they face the light)."""

from __future__ import annotations

import numpy as np
from PIL import Image

RGB = tuple[int, int, int]

#: Largest difference in any channel from the colour (or from its shaded version).
TOLERANCE = 6
#: The shading factors that count as lit pixels of a colour.
DARKEST, BRIGHTEST = 0.5, 1.3


class Colours:
    """The distinct colours of an image (`rgb`, one row each, as floats) and how many of its
    pixels have each (`n`): a screenshot has few, so counting is done on them."""

    def __init__(self, img: Image.Image):
        a = np.asarray(img.convert("RGB")).reshape(-1, 3).astype(np.int32)
        packed, self.n = np.unique((a[:, 0] << 16) | (a[:, 1] << 8) | a[:, 2], return_counts=True)
        self.rgb = np.stack([packed >> 16, (packed >> 8) & 255, packed & 255], axis=1).astype(float)

    def count(self, which: np.ndarray) -> int:
        """How many pixels have one of the colours `which` selects (a mask over `rgb`)."""
        return int(self.n[which].sum())

    def flat(self, colour: RGB, tol: int = TOLERANCE) -> int:
        """How many pixels have `colour` within `tol` in every channel."""
        return self.count(np.abs(self.rgb - np.asarray(colour, float)).max(axis=1) <= tol)

    def lit(self, colour: RGB, tol: int = TOLERANCE) -> int:
        """How many pixels are `colour` times a shading factor between DARKEST and BRIGHTEST,
        within `tol` in every channel (the factor that brings the colour closest to the pixel)."""
        c = np.asarray(colour, float)
        s = self.rgb @ c / (c @ c)
        near = np.abs(self.rgb - s[:, None] * c).max(axis=1) <= tol
        return self.count(near & (s >= DARKEST) & (s <= BRIGHTEST))
