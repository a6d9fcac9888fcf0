"""The circular restricted three-body problem as one description: planar and spatial alike.

Frame and units: synodic barycentric, nondimensional (:mod:`orbits.model.cr3bp`).  A model of
dimension d has states ``(position (d,), velocity (d,))``: (x, y, vx, vy) in the plane,
(x, y, z, vx, vy, vz) in space.  The planar problem is the invariant subspace z = vz = 0 of the
spatial one, so every formula below is written once for positions of any length, with
``|r|^2`` summed over the components present.

What the correctors, continuations and series checks take from a model: its state size, the
vector field ``f(state)`` (and, for the compiled integrators, the same equations as data:
``taylor_equations``) (autonomous: the independent variable t does not appear), the first
integral (the Jacobi constant) with its gradient and a cancellation-free excess over its value
at the equilibrium, the equilibrium L4, and the symmetries (name -> matrix on states, and
whether they reverse time).

Inner layer: inputs are trusted (validated once by the public functions that build a model).
"""

from dataclasses import dataclass
import math

import numpy as np

#: The CR3BP's symmetries on spatial states: name -> (matrix, reverses time).  ``z``: the
#: reflection z -> -z (time kept); ``xz-plane``: (x, -y, z, -vx, vy, -vz) with t -> -t;
#: ``x-axis``: their composition, (x, -y, -z, -vx, vy, vz) with t -> -t.  Omega is even in y
#: and in z, and the Coriolis terms change sign with both y and t, so each maps solutions to
#: solutions.
_SPATIAL_SYMMETRIES = {
    "z": (np.diag([1.0, 1.0, -1.0, 1.0, 1.0, -1.0]), False),
    "xz-plane": (np.diag([1.0, -1.0, 1.0, -1.0, 1.0, -1.0]), True),
    "x-axis": (np.diag([1.0, -1.0, -1.0, -1.0, 1.0, 1.0]), True),
}
#: sqrt(3) / 2 as a double-double (hi + lo, |lo| < ulp(hi) / 2): the y of L4.
_S3_HI, _S3_LO = 0.8660254037844386, 5.0175421109034514e-17
#: In the plane only the xz-plane reflection remains (as the x-axis reflection y -> -y).
_PLANAR_SYMMETRIES = {"xz-plane": (np.diag([1.0, -1.0, -1.0, 1.0]), True)}


@dataclass(frozen=True)
class Symmetry:
    """A linear symmetry ``X -> matrix @ X`` of the equations (with ``t -> -t`` if
    ``reverses_time``)."""

    name: str
    matrix: np.ndarray
    reverses_time: bool


@dataclass(frozen=True)
class CR3BP:
    """The circular restricted three-body problem, planar (``dimension=2``) or spatial (3).

    Attributes
    ----------
    mass_ratio : float
        mu = m2 / (m1 + m2), already validated (0 < mu <= 1/2).
    dimension : {2, 3}
        Number of position coordinates.
    """

    mass_ratio: float
    dimension: int = 2

    #: What the first integral is called (as in results and tables).
    integral_name = "jacobi_constant"

    @property
    def parameters(self):
        """The model's parameters by name."""
        return {"mass_ratio": self.mass_ratio}

    @property
    def size(self):
        """Length of a state: 2 * dimension."""
        return 2 * self.dimension

    @property
    def equilibrium(self):
        """The L4 state, (1/2 - mu, sqrt(3)/2, 0, ...)."""
        out = np.zeros(self.size)
        out[0], out[1] = 0.5 - self.mass_ratio, math.sqrt(3.0) / 2.0
        return out

    @property
    def symmetries(self):
        """name -> :class:`Symmetry` of this dimension."""
        table = _SPATIAL_SYMMETRIES if self.dimension == 3 else _PLANAR_SYMMETRIES
        return {name: Symmetry(name, m, rev) for name, (m, rev) in table.items()}

    def taylor_equations(self, stm=False):
        """The equations of motion as data (:mod:`orbits.model.expressions`), in the coordinates
        the integrators work in: centred on L4 (:mod:`orbits.model.equations`); with ``stm``
        the variational equations follow (the STM row-major).  Parameter: ``mass_ratio``."""
        from .equations import cr3bp_centred

        return cr3bp_centred(self.dimension == 3, stm)

    def taylor_origin(self, stm=False):
        """The origin of the coordinates of :meth:`taylor_equations`, L4, as a double-double:
        row 0 the high parts, row 1 the low parts, shape (2, size) or with ``stm`` (2, size +
        size^2) (zeros past the position: velocities and the STM are not shifted).  The
        integrators shift in and out with it, so that the state near L4 is held to ulp(|X -
        X_L4|), not ulp(1/2)."""
        n = self.size + (self.size ** 2 if stm else 0)
        out = np.zeros((2, n))
        mu = self.mass_ratio
        hi = 0.5 - mu
        b = hi - 0.5
        out[:, 0] = hi, (0.5 - (hi - b)) + (-mu - b)  # TwoSum(1/2, -mu): hi + lo = 1/2 - mu
        out[:, 1] = _S3_HI, _S3_LO
        return out

    def potential_gradient(self, position):
        """grad Omega at positions ``(..., d)``; Omega = (x^2 + y^2)/2 + (1-mu)/r1 + mu/r2."""
        mu = self.mass_ratio
        p = np.asarray(position, dtype=float)
        d1, d2 = p.copy(), p.copy()
        d1[..., 0] += mu
        d2[..., 0] -= 1.0 - mu
        c1 = (1.0 - mu) / np.sum(d1 * d1, axis=-1) ** 1.5
        c2 = mu / np.sum(d2 * d2, axis=-1) ** 1.5
        grad = -(c1[..., None] * d1 + c2[..., None] * d2)
        grad[..., :2] += p[..., :2]
        return grad

    def field(self, state):
        """dX/dt at states ``(..., size)``: (v, grad Omega + Coriolis (2 vy, -2 vx, 0))."""
        s = np.asarray(state, dtype=float)
        d = self.dimension
        acc = self.potential_gradient(s[..., :d])
        acc[..., 0] += 2.0 * s[..., d + 1]
        acc[..., 1] -= 2.0 * s[..., d]
        return np.concatenate([s[..., d:], acc], axis=-1)

    def potential(self, position):
        """Omega = (x^2 + y^2)/2 + (1 - mu)/r1 + mu/r2 at positions ``(..., d)``."""
        mu = self.mass_ratio
        p = np.asarray(position, dtype=float)
        x, y = p[..., 0], p[..., 1]
        rest = np.sum(p[..., 2:] ** 2, axis=-1)
        r1 = np.sqrt((x + mu) ** 2 + y * y + rest)
        r2 = np.sqrt((x - 1.0 + mu) ** 2 + y * y + rest)
        return 0.5 * (x * x + y * y) + (1.0 - mu) / r1 + mu / r2

    def first_integral(self, state):
        """The Jacobi constant ``C = 2 Omega - |v|^2`` of states ``(..., size)``."""
        s = np.asarray(state, dtype=float)
        d = self.dimension
        return 2.0 * self.potential(s[..., :d]) - np.sum(s[..., d:] ** 2, axis=-1)

    def first_integral_gradient(self, state):
        """dC/dX = (2 grad Omega, -2 v) at one state (size,)."""
        s = np.asarray(state, dtype=float)
        d = self.dimension
        return np.concatenate([2.0 * self.potential_gradient(s[:d]), -2.0 * s[d:]])

    def integral_excess(self, state):
        """``C(X) - C(L4)`` without cancellation, and the size of its terms (for its rounding).

        With ``xi = x - x_L4``, ``eta = y - y_L4`` (exact differences) and ``s = r^2 - 1 =
        +-xi + 2 y_L4 eta + xi^2 + eta^2 + z^2`` for each primary (both are at distance 1 from
        L4), the linear and quadratic parts of ``2 Omega`` cancel identically (L4 is an
        equilibrium and ``(1 - mu) + mu = 1``) but for ``z^2`` (the centrifugal term has no z),
        leaving ``C - C_L4 = 2 (1 - mu) q(s1) + 2 mu q(s2) - z^2 - |v|^2`` with
        ``q(s) = 1 / r - 1 + s / 2 = s^2 (2 + r) / (2 r (1 + r)^2)``.
        Evaluated naively, ``C`` (about 3) loses everything below ulp(3) = 4e-16, while
        ``C - C_L4`` of a long-period orbit at small mu is about ``mu amp^2``.
        """
        mu = self.mass_ratio
        x = np.asarray(state, dtype=float)
        d = self.dimension
        xl4 = self.equilibrium
        xi, eta = x[0] - xl4[0], x[1] - xl4[1]
        out_of_plane = float(np.sum(x[2:d] ** 2))
        common = 2.0 * xl4[1] * eta + xi * xi + eta * eta + out_of_plane
        v2 = float(np.sum(x[d:] ** 2)) + out_of_plane
        total, size = -v2, v2
        for weight, s in ((1.0 - mu, common + xi), (mu, common - xi)):
            r = math.sqrt(1.0 + s)
            term = 2.0 * weight * s * s * (2.0 + r) / (2.0 * r * (1.0 + r) ** 2)
            total += term
            size += abs(term)
        return total, size

    @property
    def integral_at_equilibrium(self):
        """C(L4) = 3 - mu (1 - mu) (closed form)."""
        return 3.0 - self.mass_ratio * (1.0 - self.mass_ratio)

    def distance_from_equilibrium(self, state):
        """``|X - X_L4|`` (state 2-norm): the amplitude that makes closures relative."""
        return float(np.linalg.norm(np.asarray(state, dtype=float) - self.equilibrium))


def model_of(state, mass_ratio):
    """The CR3BP model whose states have the length of ``state`` (4: planar, 6: spatial)."""
    return CR3BP(mass_ratio, len(state) // 2)
