"""Seeds of a family continuation: the series orbit (the CLI's and data products' default),
the linear orbit (:func:`orbits.continuation.follow_family`'s default), and the planar and
vertical series orbits as 6-states (:func:`orbits.continuation.follow_spatial_family`)."""

import math

import numpy as np

from ..model import cr3bp

#: Order of the series orbit that seeds a family (:func:`series_seed`).
SEED_ORDER = 9


def series_seed(mass_ratio, family, amplitude=0.01, order=SEED_ORDER):
    """Seed of a family continuation: the analytic (series) orbit at a small amplitude.

    Parameters
    ----------
    mass_ratio : float
        0 < mu < Routh's value.
    family : {'long', 'short'}
    amplitude : float
        eps > 0, first-harmonic amplitude of the tangential (master) coordinate.
    order : int
        Series order (default :data:`SEED_ORDER` = 9).

    Returns
    -------
    orbits.series.verdict.SeriesOrbit
        ``build_model(mass_ratio, family, order).orbit(amplitude)``: its ``state`` (synodic, at
        phase 0) and ``period`` are the guess of :func:`.planar.follow_family`'s first member (pass them
        as ``seed_state`` and ``seed_period``); ``warnings`` says if the amplitude is large for
        the series.
    """
    from ..series.models import build_model

    return build_model(mass_ratio, family, order).orbit(amplitude)


def linear_seed(mass_ratio, family, amplitude):
    """The linear L4 orbit of tangential amplitude ``amplitude`` at phase 0 and its period
    ``2 pi / omega`` (validated mass ratio and family)."""
    state = cr3bp.linear_orbit_state(mass_ratio, family, amplitude)
    return state, 2.0 * math.pi / cr3bp.l4_linearization(mass_ratio).frequency(family)


def planar_seed(mass_ratio, family, amplitude=0.01, order=9):
    """A planar series orbit (long or short) lifted to a 6-state with z = vz = 0."""
    orbit = series_seed(mass_ratio, family, amplitude, order)
    x, y, vx, vy = orbit.state
    return np.array([x, y, 0.0, vx, vy, 0.0]), orbit.period


def vertical_seed(mass_ratio, amplitude=0.05, order=15):
    """The vertical series orbit of z-amplitude ``amplitude``: (state, period)."""
    from ..series.models import build_vertical_model

    orbit = build_vertical_model(mass_ratio, order).orbit(amplitude)
    return orbit.state, orbit.period

