"""What every figure shares: matplotlib on the Agg backend (imported on first use), the figure
formats, atomic saving.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..exceptions import InputError
from ..io import atomic_write

__all__ = ["pyplot", "figure_format", "save_figure", "FIGURE_FORMATS"]


def pyplot():
    """``matplotlib.pyplot`` on the non-interactive Agg backend, imported on first use (so that a
    command that draws nothing does not pay for matplotlib).

    Returns
    -------
    module
        ``matplotlib.pyplot``.

    Examples
    --------
    >>> plt = pyplot()
    >>> plt.get_backend().lower()
    'agg'
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


#: Figure file types, by suffix.
FIGURE_FORMATS = ("png", "pdf", "svg")


def figure_format(path) -> str:
    """The figure format named by ``path``'s suffix, or an :class:`InputError`.

    The command line calls it before any computation, so that a bad ``--plot`` name fails
    at once.

    Parameters
    ----------
    path : str or Path
        A figure file name.

    Returns
    -------
    str
        ``"png"``, ``"pdf"`` or ``"svg"`` (the suffix in any case).

    Raises
    ------
    InputError
        Another suffix, or none.

    Examples
    --------
    >>> figure_format("runs/fig_6_10.PNG")
    'png'
    >>> figure_format("fig.jpg")
    Traceback (most recent call last):
    ...
    rths_design.exceptions.InputError: fig.jpg: unsupported figure type '.jpg' (use .png, .pdf, .svg)
    """
    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in FIGURE_FORMATS:
        raise InputError(f"{path}: unsupported figure type {repr('.' + fmt) if fmt else '(none)'} "
                         f"(use {', '.join('.' + f for f in FIGURE_FORMATS)})")
    return fmt


def save_figure(fig, path) -> None:
    """Write ``fig`` (PNG, PDF or SVG by suffix) through a temporary file (never half-written).

    The figure is rendered at 110 dpi with a tight bounding box, then closed.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (closed afterwards).
    path : str or Path
        Destination; the suffix gives the format (:func:`figure_format`).

    Returns
    -------
    None

    Raises
    ------
    InputError
        An unsupported suffix (nothing is drawn or written).
    FileFormatError
        The file cannot be written.

    Examples
    --------
    >>> import os, tempfile
    >>> plt = pyplot()
    >>> fig, ax = plt.subplots(figsize=(2, 2))
    >>> _ = ax.plot([0, 1], [0, 1])
    >>> path = os.path.join(tempfile.mkdtemp(), "line.png")
    >>> save_figure(fig, path)
    >>> open(path, "rb").read(4), plt.fignum_exists(fig.number)
    (b'\\x89PNG', False)
    """
    fmt = figure_format(path)
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=110, bbox_inches="tight")
    pyplot().close(fig)
    atomic_write(path, buf.getvalue())


def _db(x):
    return 20 * np.log10(np.maximum(np.abs(x), 1e-300))
