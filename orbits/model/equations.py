"""The CR3BP field as an expression graph, in L4-centred synodic coordinates.

Frame and units: synodic, nondimensional (primary distance 1, mean motion 1, total mass 1),
centred on L4: the state is ``d = X - X_L4`` with ``X_L4 = (1/2 - mu, sqrt(3)/2, 0)`` for the
position and the velocities unchanged; planar ``(dx, dy, vx, vy)``, spatial
``(dx, dy, dz, vx, vy, vz)``; the parameter ``mass_ratio`` is mu.  These are the equations of
the hand-written Taylor recurrences (kept as the tests' reference,
``tests/reference/taylor_recurrences.py``) written once as data, in the same rounding-careful
form (that module's notes derive it):

* offsets primary-to-body ``D1 = 1/2 + dx``, ``D2 = dx - 1/2``, ``Y = (dy + s_hi) + s_lo``
  (``sqrt(3)/2 = s_hi + s_lo`` a double-double), ``Z = dz``;
* ``s_{1,2} = sqrt(3) dy + |d|^2 +- dx = r_{1,2}^2 - 1`` (accurate relative to |d|),
  ``u_i = D_i^2 + Y^2 + Z^2`` (accurate near primary i);
* ``E_i = c_i (r_i^-3 - 1) = c_i powm1(s_i, u_i; -3/2)``, ``c_1 = 1 - mu``, ``c_2 = mu``,
  ``E = E1 + E2``;
* ``ax = 2 vy - fx``, ``ay = -2 vx - fy``, ``az = -dz - E dz`` with the forces
  ``fx = E1 D1 + E2 D2`` and ``fy = E Y`` as ``offset_sum`` (the offsets' zeroth coefficients
  ``1/2 + dx``, ``dx - 1/2``, ``sqrt(3)/2 + dy`` formed as double-doubles).  That is one form
  accurate both near L4 and near a primary, where the hand-written recurrences switch between
  two (near L4 the offsets' rounding, ~5e-17 and the same at every evaluation, would bias the
  tiny net acceleration of a long-period orbit; within ``r^2 <= 1/2`` of a primary the split
  form ``E dx + (E1 - E2) / 2`` cancels), and past the zeroth coefficient it costs one Cauchy
  product per component, as the split form does.  ``u_i`` is used by ``powm1`` only where
  ``s_i <= -1/2`` and for the higher coefficients of ``r_i^2`` (sums of the offsets'
  squares, as in the hand-written recurrences).

The variational equations come from :func:`orbits.model.expression_calculus.variational` on the same
graph.
"""

from .expression_calculus import variational
from .expressions import offset_sum, param, powm1, var

# sqrt(3) / 2 as a double-double (hi + lo, |lo| < ulp(hi) / 2), and sqrt(3) to a double
S3_HI = 0.8660254037844386
S3_LO = 5.0175421109034514e-17
SQRT3 = 1.7320508075688772

MASS_RATIO = "mass_ratio"


def cr3bp_centred(spatial=False, stm=False):
    """The CR3BP field in L4-centred coordinates (module notes).

    Parameters
    ----------
    spatial : bool
        Six states (dx, dy, dz, vx, vy, vz) instead of four (dx, dy, vx, vy).
    stm : bool
        Append the variational equations (the STM row-major after the state: 20 or 42
        components in all).

    Returns
    -------
    tuple of Expr
        The time derivative of each state component; parameter ``"mass_ratio"``.
    """
    npos = 3 if spatial else 2
    dx, dy = var(0), var(1)
    dz = var(2) if spatial else None
    vx, vy = var(npos), var(npos + 1)
    mu = param(MASS_RATIO)
    c1, c2 = 1.0 - mu, mu
    dd = dx * dx + dy * dy
    if spatial:
        dd = dd + dz * dz
    common = SQRT3 * dy + dd
    s1 = common + dx
    s2 = common - dx
    d1 = 0.5 + dx
    d2 = dx - 0.5
    y = (dy + S3_HI) + S3_LO
    u1 = d1 * d1 + y * y
    u2 = d2 * d2 + y * y
    if spatial:
        u1 = u1 + dz * dz
        u2 = u2 + dz * dz
    e1 = c1 * powm1(s1, u1, -1.5)
    e2 = c2 * powm1(s2, u2, -1.5)
    e = e1 + e2
    fx = offset_sum(dx, (e1, e2), (0.5, -0.5))  # E1 D1 + E2 D2
    fy = offset_sum(dy, (e,), ((S3_HI, S3_LO),))  # E Y
    ax = 2.0 * vy - fx
    ay = -2.0 * vx - fy
    if spatial:
        vz = var(5)
        field = (vx, vy, vz, ax, ay, -dz - e * dz)
    else:
        field = (vx, vy, ax, ay)
    return variational(field) if stm else field

