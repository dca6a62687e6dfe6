"""The matplotlib set-up and the helpers that every figure module shares.

Importing it selects the Agg backend (files only, no display), so the
figure modules draw the same on a headless machine; :func:`save` writes a
figure in each format and closes it; :func:`panel_grid` lays out a grid of
fixed-size panels once.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - the backend must be chosen first
import numpy as np  # noqa: E402

FORMATS = ("png", "pdf")
DPI = 100


def save(fig: Any, folder: Path, name: str, formats: Sequence[str] = FORMATS) -> list[Path]:
    """Write ``fig`` as ``<folder>/<name>.<ext>`` for each format; close it."""
    paths = []
    for ext in formats:
        p = folder / f"{name}.{ext}"
        fig.savefig(p, dpi=DPI)
        paths.append(p)
    plt.close(fig)
    return paths


def panel_grid(
    rows: int, cols: int, panel: tuple[float, float], margins: tuple[float, float, float, float],
    gaps: tuple[float, float] = (0.25, 0.3), **subplot_kw: Any,
) -> tuple[Any, np.ndarray]:
    """A figure of rows x cols panels of a fixed size in inches, laid out once.

    A fixed layout (no ``constrained`` or ``tight`` pass at save time) keeps
    drawing fast: those passes measure every tick label again and again.

    Args:
        rows: Panel rows.
        cols: Panel columns.
        panel: Width and height of one panel in inches.
        margins: Left, right, bottom, top margins in inches.
        gaps: Horizontal and vertical gaps between panels in inches.
        **subplot_kw: Passed to ``Figure.subplots`` (``sharex``, ``sharey``).

    Returns:
        The figure and a 2-D array of axes.
    """
    (pw, ph), (left, right, bottom, top), (gw, gh) = panel, margins, gaps
    width = left + right + cols * pw + (cols - 1) * gw
    height = bottom + top + rows * ph + (rows - 1) * gh
    fig = plt.figure(figsize=(width, height))
    axes = fig.subplots(
        rows, cols, squeeze=False,
        gridspec_kw={"left": left / width, "right": 1 - right / width,
                     "bottom": bottom / height, "top": 1 - top / height,
                     "wspace": gw / pw, "hspace": gh / ph},
        **subplot_kw,
    )  # fmt: skip
    return fig, axes
