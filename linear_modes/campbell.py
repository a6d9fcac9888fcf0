"""Campbell diagram of the 4-DOF rigid rotor (Section 5, Eq. 34): the whirl frequencies of
:func:`linear_modes.rotors.rotor` against the spin speed, and the critical speeds where a whirl
line crosses an excitation line ``omega = order * Omega``.  Frequencies and speeds in rad/s;
sign rule and whirl senses as in :mod:`linear_modes.rotors`.
"""

from dataclasses import dataclass

import numpy as np

from orbits.plumbing.checks import check_finite, check_positive
from orbits.plumbing.errors import InputError
from orbits.plumbing.results import Result

from .rotors import _ROTOR_GUARD, _rotor_args, rotor, rotor_eigen
@dataclass(frozen=True)
class CriticalSpeed(Result):
    """A crossing of a whirl line with the excitation line ``omega = order * Omega``.

    Attributes
    ----------
    order : float
        Excitation order (1 for unbalance).
    whirl : str
        ``"forward"`` or ``"backward"``.
    mode : int
        1 for the lower, 2 for the upper line of that whirl.
    speed : float
        Critical spin speed in rad/s.
    frequency : float
        Whirl frequency there, ``order * speed``, rad/s.
    """

    order: float
    whirl: str
    mode: int
    speed: float
    frequency: float


@dataclass(frozen=True)
class CampbellDiagram(Result):
    """Whirl frequencies of the 4-DOF rotor against spin speed.

    Attributes
    ----------
    speeds : ndarray, shape (S,)
        Spin speeds in rad/s.
    forward, backward : ndarray, shape (S, 2)
        Whirl frequencies in rad/s, ascending along axis 1.
    orders : tuple of float
        Excitation orders drawn.
    critical_speeds : tuple of CriticalSpeed
        Crossings with the excitation lines in ``[0, max(speeds)]``, ascending in speed.
    """

    speeds: np.ndarray
    forward: np.ndarray
    backward: np.ndarray
    orders: tuple[float, ...]
    critical_speeds: tuple[CriticalSpeed, ...]

    def plot(self, ax=None):
        """Draw the diagram on ``ax`` (a new Agg figure when None) and return the Axes.

        Forward whirl solid, backward dashed, excitation lines ``omega = e Omega`` dotted,
        critical speeds marked and labelled (rad/s).  Needs matplotlib; save with
        ``orbits.plumbing.figures.save_figure(ax.figure, path)``.
        """
        if ax is None:
            from orbits.plumbing.figures import new_axes

            ax = new_axes(figsize=(7, 5))
        for j in range(2):
            ax.plot(self.speeds, self.forward[:, j], "C0-",
                    label="forward whirl" if j == 0 else None)
            ax.plot(self.speeds, self.backward[:, j], "C1--",
                    label="backward whirl" if j == 0 else None)
        for e in self.orders:
            ax.plot(self.speeds, e * self.speeds, "k:", lw=1, label=f"order {e:g}")
        for c in self.critical_speeds:
            ax.plot(c.speed, c.frequency, "ro", ms=5)
            ax.annotate(f"{c.speed:.4g}", (c.speed, c.frequency), textcoords="offset points",
                        xytext=(4, -12), fontsize=8)
        ax.set_ylim(0, max(self.forward.max(), self.backward.max()) * 1.1)
        ax.set_xlim(self.speeds.min(), self.speeds.max())
        ax.set_xlabel("spin speed Omega (rad/s)")
        ax.set_ylabel("whirl frequency omega (rad/s)")
        ax.set_title("Campbell diagram, 4-DOF rigid rotor")
        ax.legend(loc="upper left", fontsize=8)
        ax.figure.tight_layout()
        return ax


@_ROTOR_GUARD
def critical_speeds(mass, jt, jp, d11, d12, d22, order=1.0):
    """Spin speeds where a whirl line crosses ``omega = order * Omega``.

    On that line the reduced equation of :func:`rotor` becomes a quadratic in ``Omega^2``:

        (m e^2 x - D11)(D22 - (J_t e^2 - sense J_p e) x) + D12^2 = 0,   x = Omega^2, e = order,

    closed form; positive roots ``x`` are the critical speeds.  A forward line has no crossing
    in its tilt mode when ``J_p e >= J_t e^2`` (a disc-like rotor under unbalance).

    Parameters
    ----------
    mass, jt, jp, d11, d12, d22 : float
        As in :func:`rotor`.
    order : float, optional
        Excitation order e > 0 (default 1, synchronous).

    Returns
    -------
    tuple of CriticalSpeed
        Ascending in speed.
    """
    _, m, jt, jp, d11, d12, d22 = _rotor_args(0.0, mass, jt, jp, d11, d12, d22)
    e = check_positive("order", order)
    found = []
    for whirl, sense in (("forward", 1.0), ("backward", -1.0)):
        a = jt * e * e - sense * jp * e
        # -m e^2 a x^2 + (m e^2 D22 + a D11) x + (D12^2 - D11 D22) = 0
        coeffs = [-m * e * e * a, m * e * e * d22 + a * d11, d12 * d12 - d11 * d22]
        if coeffs[0] == 0:
            coeffs = coeffs[1:]
        for x in np.roots(coeffs):
            if abs(x.imag) > 1e-12 * abs(x) or x.real <= 0:
                continue
            speed = float(np.sqrt(x.real))
            freqs = getattr(rotor_eigen(speed, m, jt, jp, d11, d12, d22), whirl)
            # which of the two lines of this whirl passes through (speed, e speed)
            mode = int(np.argmin(np.abs(freqs - e * speed))) + 1
            found.append(CriticalSpeed(order=e, whirl=whirl, mode=mode, speed=speed,
                                       frequency=e * speed))
    return tuple(sorted(found, key=lambda c: c.speed))


@_ROTOR_GUARD
def campbell(speeds, mass, jt, jp, d11, d12, d22, orders=(1.0,)):
    """Campbell diagram of the 4-DOF rotor: whirl frequencies (by substitution) at each spin
    speed and the critical speeds of the given excitation orders.

    Parameters
    ----------
    speeds : array_like
        Spin speeds in rad/s (>= 0, at least two).
    mass, jt, jp, d11, d12, d22 : float
        As in :func:`rotor`.
    orders : sequence of float, optional
        Excitation orders e > 0 (lines ``omega = e Omega``); default ``(1,)``.

    Returns
    -------
    CampbellDiagram
    """
    speeds = check_finite("speeds", speeds)
    if speeds.ndim != 1 or len(speeds) < 2 or np.any(speeds < 0):
        raise InputError("speeds must be at least two finite spin speeds >= 0 (rad/s)")
    if isinstance(orders, (str, bytes)) or not hasattr(orders, "__len__") or len(orders) < 1:
        raise InputError(f"orders must be a sequence of at least one excitation order > 0, "
                         f"got {orders!r}")
    orders = [check_positive("orders", e) for e in orders]
    whirls = [rotor(w, mass, jt, jp, d11, d12, d22) for w in speeds]
    top = float(np.max(speeds))
    crit = [c for e in orders for c in critical_speeds(mass, jt, jp, d11, d12, d22, e)
            if c.speed <= top]
    return CampbellDiagram(speeds=speeds, forward=np.array([w.forward for w in whirls]),
                           backward=np.array([w.backward for w in whirls]),
                           orders=tuple(float(e) for e in orders),
                           critical_speeds=tuple(sorted(crit, key=lambda c: c.speed)))
