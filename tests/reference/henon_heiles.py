"""The Henon-Heiles system as a model of the package's protocol, and references for it.

H = (px^2 + py^2)/2 + (x^2 + y^2)/2 + x^2 y - y^3/3 (Henon and Heiles 1964), state
(x, y, px, py).  Written here from the Hamiltonian, without the package: :class:`HenonHeiles`
has what the corrector and the continuation take from a model (the field, its Jacobian, the
first integral with its gradient, the equilibrium), so running it through them shows that
the model is a parameter.

The references are independent of the package's integrators: the period of the orbits on the
y-axis (x = px = 0, an invariant line on which y'' = -y + y^2) by quadrature, and their
stability index from Hill's equation x'' = -(1 + 2 y(t)) x integrated by scipy.
"""

import math

import numpy as np
from scipy.integrate import quad, solve_ivp

#: Escape energy: the saddles of the potential are at H = 1/6.
ESCAPE_ENERGY = 1.0 / 6.0


class HenonHeiles:
    """The Henon-Heiles Hamiltonian system (no parameters)."""

    size = 4
    equilibrium = np.zeros(4)
    symmetries = {}
    parameters = {}
    integral_at_equilibrium = 0.0

    @staticmethod
    def field(s):
        x, y, px, py = s
        return np.array([px, py, -x - 2.0 * x * y, -y - x * x + y * y])

    @staticmethod
    def jacobian(s):
        x, y = s[0], s[1]
        return np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0],
                         [-1.0 - 2.0 * y, -2.0 * x, 0.0, 0.0],
                         [-2.0 * x, -1.0 + 2.0 * y, 0.0, 0.0]])

    @staticmethod
    def first_integral(s):
        x, y, px, py = np.moveaxis(np.asarray(s, dtype=float), -1, 0)
        return 0.5 * (px * px + py * py + x * x + y * y) + x * x * y - y ** 3 / 3.0

    @staticmethod
    def first_integral_gradient(s):
        x, y, px, py = s
        return np.array([x + 2.0 * x * y, y + x * x - y * y, px, py])

    def integral_excess(self, s):
        """H - H(0) = H (no cancellation: H vanishes at the equilibrium), and its terms' size."""
        x, y, px, py = s
        terms = [0.5 * px * px, 0.5 * py * py, 0.5 * x * x, 0.5 * y * y, x * x * y, y ** 3 / 3.0]
        return float(self.first_integral(s)), float(sum(abs(t) for t in terms))

    def distance_from_equilibrium(self, s):
        return float(np.linalg.norm(s))


def turning_points(energy):
    """The roots a < b < c of V(y) = y^2/2 - y^3/3 = energy (0 < energy < 1/6)."""
    roots = np.sort(np.roots([-1.0 / 3.0, 0.5, 0.0, -energy]).real)
    return tuple(float(r) for r in roots)


def y_axis_period(energy):
    """Period of the orbit on the y-axis at ``energy``: ``T = 2 int_a^b dy / sqrt(2 (E - V))``
    with ``E - V = (y - a)(b - y)(c - y) / 3``, made smooth by ``y = (a + b)/2 + (b - a)/2
    sin(theta)``: ``T = 2 int_{-pi/2}^{pi/2} dtheta / sqrt(2 (c - y) / 3)``."""
    a, b, c = turning_points(energy)

    def integrand(theta):
        y = 0.5 * (a + b) + 0.5 * (b - a) * math.sin(theta)
        return 1.0 / math.sqrt(2.0 * (c - y) / 3.0)

    value, _ = quad(integrand, -0.5 * math.pi, 0.5 * math.pi, epsabs=0.0, epsrel=1.2e-14,
                    limit=200)
    return 2.0 * value


def y_axis_state(energy):
    """The orbit on the y-axis at ``energy``, started at its upper turning point y = b."""
    return np.array([0.0, turning_points(energy)[1], 0.0, 0.0])


def y_axis_index(energy):
    """Stability index ``(m11 + m22) / 2`` of the transverse monodromy of the y-axis orbit:
    Hill's equation ``x'' = -(1 + 2 y(t)) x`` over one period beside ``y'' = -y + y^2``
    (scipy's DOP853 at rtol 1e-13)."""
    period = y_axis_period(energy)
    y0 = turning_points(energy)[1]

    def rhs(_t, u):
        y, vy, x1, v1, x2, v2 = u
        k = 1.0 + 2.0 * y
        return [vy, -y + y * y, v1, -k * x1, v2, -k * x2]

    sol = solve_ivp(rhs, (0.0, period), [y0, 0.0, 1.0, 0.0, 0.0, 1.0], method="DOP853",
                    rtol=1e-13, atol=1e-15)
    m = sol.y[2:, -1]
    return 0.5 * (m[0] + m[3])
