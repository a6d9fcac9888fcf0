"""Figures: axes on demand and saving through the output layer (matplotlib imported only when a
figure is made).

Every ``plot(ax=None)`` method of the package draws on the Axes it is given, or on a new
figure with an Agg canvas (no pyplot, no global backend switch), and returns the Axes.
"""

import io
import os

from .errors import InputError
from .files import atomic_write_bytes

#: File formats the Agg canvas writes, by suffix.
FORMATS = ("png", "pdf", "svg", "eps", "ps", "jpg", "jpeg", "tif", "tiff", "webp")


def check_figure_path(path, option="--plot"):
    """Refuse a figure path whose suffix is not a format matplotlib writes, or matplotlib
    missing; return the format.  The suffix is read from the path as given (a link named
    ``fig.png`` draws PNG whatever its target is called; no suffix, as ``/dev/stdout``, is
    PNG)."""
    fmt = os.path.splitext(os.fspath(path))[1].lstrip(".").lower() or "png"
    if fmt not in FORMATS:
        raise InputError(f"{option}: cannot draw a figure as {fmt!r} "
                         f"(suffix must be one of {', '.join(FORMATS)})")
    try:
        import matplotlib  # noqa: F401
    except ImportError as exc:
        raise InputError(f"{option} needs matplotlib (pip install 'l4orbits[plot]'): {exc}") \
            from None
    return fmt


def new_axes(ncols=1, figsize=None, subplot_kw=None):
    """A new figure (Agg canvas, no pyplot) with ``ncols`` Axes side by side; returns the
    Axes (an array when ``ncols > 1``)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize or (5.5 * ncols, 4.5))
    FigureCanvasAgg(fig)
    return fig.subplots(1, ncols, subplot_kw=subplot_kw)


def figure_bytes(fig, path, dpi=120):
    """``fig`` rendered in the format of ``path``'s suffix (PNG when it has none)."""
    buf = io.BytesIO()
    fig.savefig(buf, format=check_figure_path(path), dpi=dpi)
    return buf.getvalue()


def save_figure(fig, path, dpi=120):
    """Render ``fig`` in the format of ``path``'s suffix and write it by the rules of
    :mod:`orbits.plumbing.files` (a regular file atomically, its mode kept; a special file or
    a hard-linked one in place); return the path."""
    return atomic_write_bytes(path, figure_bytes(fig, path, dpi))
