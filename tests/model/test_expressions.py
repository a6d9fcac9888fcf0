"""The expression graph and the CR3BP field written in it, against references outside it: the
hand-written barycentric field of tests/reference/cr3bp.py, mpmath at 40 digits, sympy's
Jacobian of the barycentric field, and central finite differences."""

import math

import mpmath as mp
import numpy as np
import pytest
import sympy as sp
from reference import cr3bp as reference

from orbits.model import expression_calculus as calc
from orbits.model import expressions as ex
from orbits.model.equations import S3_HI, S3_LO, cr3bp_centred

MU = 0.012150585609624


def _centred(state, mu):
    d = np.array(state, dtype=float)
    d[0] -= 0.5 - mu
    d[1] -= S3_HI
    return d


def test_nodes_are_shared():
    x, y = ex.var(0), ex.var(1)
    a = (x * y + ex.sqrt(x)) ** -1.5
    b = (y * x + ex.sqrt(x)) ** -1.5
    assert a is b  # hash-consed, commutative operands in a canonical order
    assert ex.param("mass_ratio") is ex.param("mass_ratio")
    assert ex.const(0.0) is not ex.const(-0.0)
    assert (x + x).op == "mul" and (x + x).args[0].value == 2.0
    assert (x - x).op == "const" and (x - x).value == 0.0
    assert (1.0 * x) is x and (x * 0).value == 0.0 and ex.neg(ex.neg(x)) is x
    assert len(ex.topological([a, b, a * 2.0])) == len(ex.topological([a])) + 2


def test_double_double_constant_is_sqrt3_over_2():
    with mp.workdps(40):
        assert abs(mp.mpf(S3_HI) + mp.mpf(S3_LO) - mp.sqrt(3) / 2) < mp.mpf(2) ** -106


def test_evaluate_matches_numpy_and_simplifications_keep_values():
    x, y, z = ex.var(0), ex.var(1), ex.var(2)
    mu = ex.param("m")
    exprs = [x * y - z / (1.0 + x * x), ex.sqrt(x) * y ** 3 - (y + 0.0) * 1.0,
             -(mu * x) + (x - x) * y, ex.select(y - 0.5, x, z), x ** -2.5 + z ** 1.25,
             2.0 - mu / y]
    rng = np.random.default_rng(0)
    s = rng.uniform(0.1, 2.0, size=(3, 50))
    got = calc.evaluate(exprs, s, {"m": 0.3})
    xs, ys, zs = s
    want = [xs * ys - zs / (1.0 + xs * xs), np.sqrt(xs) * (ys * ys * ys) - ys, -(0.3 * xs),
            np.where(ys <= 0.5, xs, zs), xs ** -2.5 + zs ** 1.25, 2.0 - 0.3 / ys]
    np.testing.assert_allclose(got, want, rtol=4e-16, atol=0)


@pytest.mark.parametrize("alpha", [-1.5, -2.5, -0.5, 1.5, 2.0, -3.0])
def test_powm1_is_accurate_relative_to_its_value(alpha):
    # s from 1e-12 (where the direct form loses everything) to -0.999 (near the mass)
    s = np.concatenate([np.geomspace(1e-12, 0.9, 20), -np.geomspace(1e-12, 0.999, 25)])
    u = 1.0 + s  # exact enough for the near branch test below: compare against u itself
    got = calc.powm1_value(s, u, alpha)
    with mp.workdps(40):
        want = np.array([float((1 + mp.mpf(v)) ** mp.mpf(alpha) - 1) if v > -0.5 else
                         float(mp.mpf(w) ** mp.mpf(alpha) - 1) for v, w in zip(s, u)])
    err = np.abs(got - want) / np.abs(want)
    assert err.max() < 8 * 2.0 ** -53, err.max()


def _states(spatial, stm, rng):
    n = 6 if spatial else 4
    base = [0.5 - MU, S3_HI, 0.0][:n // 2] + [0.0] * (n // 2)
    out = []
    for offset in ([0.1, -0.05, 0.02, 0.1, -0.2, 0.03], [1e-7, 2e-7, -1e-7, 3e-7, 1e-7, 0.0],
                   [-0.9, -0.6, 0.05, 0.2, 0.1, 0.0], [0.4, -0.8, 0.0, 0.1, -0.3, 0.05]):
        st = np.array(base) + np.array(offset[:n // 2] + offset[3:3 + n // 2])
        out.append(np.concatenate([st, rng.normal(size=n * n)]) if stm else st)
    return out


@pytest.mark.parametrize("spatial", [False, True])
@pytest.mark.parametrize("stm", [False, True])
def test_field_matches_hand_written_barycentric_field(spatial, stm):
    f = cr3bp_centred(spatial, stm)
    rng = np.random.default_rng(1)
    for state in _states(spatial, stm, rng):
        want = reference.field(0.0, state, MU)
        got = calc.evaluate(f, _centred(state, MU), {"mass_ratio": MU})
        # the barycentric reference rounds its O(1) terms: absolute ~1e-16 of the O(1) scale
        np.testing.assert_allclose(got, want, rtol=0, atol=2e-15 * max(1.0, np.abs(want).max()))


def _mp_acceleration(d, mu):
    with mp.workdps(40):
        mu = mp.mpf(mu)
        x, y = mp.mpf(0.5) - mu + mp.mpf(d[0]), mp.sqrt(3) / 2 + mp.mpf(d[1])
        z = mp.mpf(d[2])
        vx, vy = mp.mpf(d[3]), mp.mpf(d[4])
        r1c = ((x + mu) ** 2 + y ** 2 + z ** 2) ** mp.mpf(1.5)
        r2c = ((x - 1 + mu) ** 2 + y ** 2 + z ** 2) ** mp.mpf(1.5)
        ax = x + 2 * vy - (1 - mu) * (x + mu) / r1c - mu * (x - 1 + mu) / r2c
        ay = y - 2 * vx - (1 - mu) * y / r1c - mu * y / r2c
        az = -(1 - mu) * z / r1c - mu * z / r2c
        return np.array([float(ax), float(ay), float(az)])


@pytest.mark.parametrize("scale", [1e-9, 1e-5, 1e-2, 0.3])
def test_centred_field_rounds_relative_to_the_distance_from_l4(scale):
    # near L4 the accelerations are ~ |d|: the centred form keeps them to a few ulp of |d|,
    # where the barycentric form's O(1) terms leave an absolute ~1e-16 (checked to differ)
    f = cr3bp_centred(True)
    rng = np.random.default_rng(2)
    worst = 0.0
    for _ in range(20):
        d = rng.normal(size=6) * scale
        got = calc.evaluate(f, d, {"mass_ratio": MU})[3:]
        want = _mp_acceleration(d, MU)
        worst = max(worst, np.abs(got - want).max() / np.abs(want).max())
    assert worst < 8e-16, worst
    if scale <= 1e-5:
        bary = reference.field(0.0, d + np.array([0.5 - MU, S3_HI, 0, 0, 0, 0]), MU)[3:]
        assert np.abs(bary - want).max() / np.abs(want).max() > 10 * worst


def _sympy_jacobian(spatial):
    x, y, z, vx, vy, vz, mu = sp.symbols("x y z vx vy vz mu", real=True)
    pos = [x, y, z] if spatial else [x, y]
    vel = [vx, vy, vz] if spatial else [vx, vy]
    r1 = sp.sqrt((x + mu) ** 2 + y ** 2 + (z ** 2 if spatial else 0))
    r2 = sp.sqrt((x - 1 + mu) ** 2 + y ** 2 + (z ** 2 if spatial else 0))
    omega = (x ** 2 + y ** 2) / 2 + (1 - mu) / r1 + mu / r2
    acc = [sp.diff(omega, x) + 2 * vy, sp.diff(omega, y) - 2 * vx]
    if spatial:
        acc.append(sp.diff(omega, z))
    field = sp.Matrix(vel + acc)
    syms = pos + vel
    return sp.lambdify([syms, mu], field.jacobian(syms), "mpmath")


@pytest.mark.parametrize("spatial", [False, True])
def test_jacobian_matches_sympy(spatial):
    f = cr3bp_centred(spatial)
    n = len(f)
    jac = calc.jacobian(f, n)
    flat = [e for row in jac for e in row]
    sym = _sympy_jacobian(spatial)
    rng = np.random.default_rng(3)
    for state in _states(spatial, False, rng):
        got = calc.evaluate(flat, _centred(state, MU), {"mass_ratio": MU}).reshape(n, n)
        with mp.workdps(40):
            want = np.array(sym([mp.mpf(v) for v in state], mp.mpf(MU)).tolist(), dtype=float)
        np.testing.assert_allclose(got, want, rtol=0, atol=4e-15 * np.abs(want).max())


def test_diff_matches_central_differences():
    x, y = ex.var(0), ex.var(1)
    s = x * x + 0.3 * y - 0.2
    exprs = [ex.sqrt(x * y + 1.0) / (x - 3.0), (x * y) ** -2.5, ex.powm1(s, 1.0 + s, -1.5),
             ex.select(x - y, x * y * y, ex.sqrt(y) - x), x ** 1.25 * y,
             ex.offset_sum(x * y, (y * y, -x), (0.5, (0.8660254037844386, 5e-17))),
             ex.dot([(x, y * y, 1), (-(x * x), y, 1), (ex.sqrt(x), y, -1)])]
    p0 = np.array([0.7, 1.3])
    assert exprs[-1].op == "dot" and exprs[-1].value == (1, -1, -1)  # signs pulled out
    for e in exprs:
        for v in range(2):
            d = calc.evaluate([calc.diff(e, v)], p0)[0]
            h = 1e-6
            e1, e2 = np.eye(2)[v] * h, np.eye(2)[v] * 2 * h
            # fourth-order central difference: truncation ~h^4, rounding ~1e-16 / h
            fd = (8 * (calc.evaluate([e], p0 + e1)[0] - calc.evaluate([e], p0 - e1)[0])
                  - (calc.evaluate([e], p0 + e2)[0] - calc.evaluate([e], p0 - e2)[0])) / (12 * h)
            assert abs(d - fd) < 1e-9 * max(1.0, abs(d)), (ex.to_string(e), v, d, fd)


def test_variational_equations_are_j_times_phi():
    f = cr3bp_centred(False)
    v = calc.variational(f)
    assert len(v) == 20 and v[:4] == f
    # d/dt Phi[2][3] (= d ax / d vy row times Phi) at Phi = identity is J[2][3] = 2
    d = np.concatenate([[0.1, -0.05, 0.1, -0.2], np.eye(4).ravel()])
    got = calc.evaluate(v, d, {"mass_ratio": MU})
    jac = np.array([[float(calc.evaluate([e], d[:4], {"mass_ratio": MU})[0]) for e in row]
                    for row in calc.jacobian(f, 4)])
    np.testing.assert_array_equal(got[4:].reshape(4, 4), jac)
    assert jac[2, 3] == 2.0 and jac[3, 2] == -2.0 and jac[0, 2] == 1.0
    assert math.isclose(jac[2, 0], reference.hessian([0.1 + 0.5 - MU, -0.05 + S3_HI], MU)[0, 0],
                        rel_tol=1e-14)


@pytest.mark.parametrize("primary,r", [(2, 1e-3), (2, 0.05), (1, 0.02), (1, 0.5)])
def test_forces_near_a_primary_keep_their_accuracy(primary, r):
    # the offsets stay exact (offset_sum) and r^2 comes from them (powm1's near form), where
    # the split form E dx + (E1 - E2) / 2 of the far field cancels (checked to lose)
    mu = MU
    cx = -mu if primary == 1 else 1.0 - mu
    worst, split_worst = 0.0, 0.0
    for angle in np.linspace(0.1, 6.0, 9):
        d = np.array([cx + r * math.cos(angle) - (0.5 - mu), r * math.sin(angle) - S3_HI,
                      0.2 * r, 0.1, 0.2, 0.0])
        got = calc.evaluate(cr3bp_centred(True), d, {"mass_ratio": mu})[3:]
        want = _mp_acceleration(d, mu)
        worst = max(worst, np.abs(got - want).max() / np.abs(want).max())
        e = np.array([calc.powm1_value(1.7320508075688772 * d[1] + d[:3] @ d[:3] + sg * d[0],
                                     (d[0] + sg * 0.5) ** 2 + (d[1] + S3_HI) ** 2 + d[2] ** 2,
                                     -1.5) for sg in (1.0, -1.0)]) * [1 - mu, mu]
        split = 2 * d[4] - (e.sum() * d[0] + 0.5 * (e[0] - e[1]))
        split_worst = max(split_worst, abs(split - want[0]) / np.abs(want).max())
    assert worst < 1e-15, worst
    if r < 0.1:  # measured: 10x at 0.05 from the Moon, more closer in
        assert split_worst > 5 * worst, (split_worst, worst)
