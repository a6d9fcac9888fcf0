"""Figures of the order-convergence studies and of orbits about L4 (matplotlib imported only
when drawing).

Every plot is in the synodic barycentric frame, nondimensional units (see
:mod:`orbits.model.cr3bp`).
"""

import numpy as np

from .errors import InputError
from .figures import new_axes


def plot_convergence(rows, ax=None):
    """Draw an order-convergence study: log10 error against series order, one line per amplitude.

    One panel per error present in the rows: the closure error ``|X(T) - X0| / |X0 - X_L4|``
    always, ``|period_error|`` and ``state_error`` when the sweep corrected the orbits.  Failed
    cases (NaN errors) are left out of their line.  With several mass ratios or families in
    the rows each (mass ratio, family, amplitude) gets its own line.

    Parameters
    ----------
    rows : ndarray of orbits.products.studies.ROW_DTYPE
        As returned by :func:`orbits.products.studies.convergence_sweep`.
    ax : sequence of matplotlib Axes, optional
        One Axes per panel; a new figure (Agg canvas, no pyplot) when None.

    Returns
    -------
    ndarray of matplotlib Axes
        The panels drawn on; save with
        ``orbits.plumbing.figures.save_figure(axes[0].figure, path)``.
    """
    rows = np.asarray(rows)
    panels = [("closure_error", "log10 closure error |X(T) - X0| / |X0 - X_L4|")]
    if np.isfinite(rows["period_error"]).any():
        panels.append(("period_error", "log10 |relative period error|"))
    if np.isfinite(rows["state_error"]).any():
        panels.append(("state_error", "log10 relative state error"))
    groups = sorted({(float(r["mass_ratio"]), str(r["family"])) for r in rows})
    axes = np.atleast_1d(new_axes(len(panels), figsize=(5.0 * len(panels) + 1.0, 4.5))
                         if ax is None else ax)
    if len(axes) < len(panels):
        raise InputError(f"ax must hold {len(panels)} Axes for these rows, got {len(axes)}")
    for ax, (name, label) in zip(axes, panels):
        for mu, fam in groups:
            sel = rows[(rows["mass_ratio"] == mu) & (rows["family"] == fam)]
            for amp in sorted(set(sel["amplitude"].tolist())):
                line = sel[sel["amplitude"] == amp]
                line = line[np.argsort(line["order"], kind="stable")]
                err = np.abs(line[name])
                # an exact zero would be -inf: put it at the floor of double precision
                err = np.where(err == 0.0, 1e-17, err)
                ok = np.isfinite(err)
                tag = (f"eps = {amp:g}" if len(groups) == 1
                       else f"{fam}, mu = {mu:.6g}, eps = {amp:g}")
                ax.plot(line["order"][ok], np.log10(err[ok]), "o-", ms=4, label=tag)
        ax.set_xlabel("series order N")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    title = (f"{groups[0][1]}-period family, mu = {groups[0][0]:.6g}" if len(groups) == 1
             else "L4 series")
    axes[0].set_title(f"order convergence: {title}")
    axes[0].legend(loc="best", fontsize=8)
    axes[0].figure.tight_layout()
    return axes


def plot_orbit(trajectory, mass_ratio, ax=None, label=None):
    """Draw an orbit about L4 with L4 and the primaries, synodic barycentric frame.

    A planar trajectory (4 columns) is drawn in the (x, y) plane; a spatial one (6 columns) as
    its three projections (x, y), (x, z) and (y, z).

    Parameters
    ----------
    trajectory : array_like (n, 4) or (n, 6)
        Synodic states along the orbit (nondimensional).
    mass_ratio : float
        0 < mu <= 1/2: places L4 at (1/2 - mu, sqrt(3)/2, 0) and the primaries at (-mu, 0, 0)
        and (1 - mu, 0, 0).
    ax : matplotlib Axes or sequence of 3 Axes, optional
        Where to draw (one Axes for a planar orbit, three for a spatial one); a new figure
        when None.
    label : str, optional
        Legend label of the orbit.

    Returns
    -------
    ndarray of matplotlib Axes
    """
    traj = np.asarray(trajectory, dtype=float)
    if traj.ndim != 2 or traj.shape[1] not in (4, 6):
        raise InputError(f"trajectory must have shape (n, 4) or (n, 6), got {traj.shape}")
    mu = float(mass_ratio)
    spatial = traj.shape[1] == 6
    planes = [(0, 1)] + ([(0, 2), (1, 2)] if spatial else [])
    axes = np.atleast_1d(new_axes(len(planes), figsize=(5.0 * len(planes), 4.5))
                         if ax is None else ax)
    if len(axes) != len(planes):
        raise InputError(f"ax must hold {len(planes)} Axes for this trajectory, got {len(axes)}")
    names = "xyz"
    points = {"L4": (0.5 - mu, np.sqrt(3.0) / 2.0, 0.0), "primary": (-mu, 0.0, 0.0),
              "secondary": (1.0 - mu, 0.0, 0.0)}
    styles = {"L4": "k+", "primary": "o", "secondary": "o"}
    for axis, (i, j) in zip(axes, planes):
        axis.plot(traj[:, i], traj[:, j], lw=1.0, label=label)
        for name, point in points.items():
            axis.plot(point[i], point[j], styles[name], ms=8 if name == "L4" else 5, label=name)
        axis.set_xlabel(f"{names[i]} (synodic)")
        axis.set_ylabel(f"{names[j]} (synodic)")
        axis.set_aspect("equal", adjustable="datalim")
        axis.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[0].figure.tight_layout()
    return axes
