"""Are the verifier's error figures honest?  Reported vs true closure and period errors.

Run by hand (heyoka required)::

    python benchmarks/bench_honesty.py            # the full table (slow: quadruple precision)
    python benchmarks/bench_honesty.py --quick    # fewer cases
    python benchmarks/bench_honesty.py --no-period  # closures only
    python benchmarks/bench_honesty.py --tol 1e-15  # closure_error / verify_orbit tolerances

For held-out series orbits (``orbits.build_model(mu, family, order=N).orbit(eps)``, the state
and period the ``orbits l4`` command verifies) at Earth-Moon, mu = 1e-5, mu = 3e-6 and
Sun-Earth, it prints

* ``closure``: the reported ``orbits.periodic.closure_error`` (default tolerances), the true
  closure ``|X(T) - X0| / |X0 - X_L4|`` with ``X(T)`` from heyoka's Taylor integrator in
  quadruple precision (``real128``, tol 1e-32; long double at tol 1e-19 is not enough: its
  barycentric field leaves ~1e-15 absolute over T ~ 1390), and their ratio;
* ``disp``: the ratio to the truth of ``|displacement| / |X0 - X_L4|`` of ``propagate`` at the
  same tolerances (the closure formed before rounding to the barycentric frame; printed when
  ``Propagation`` has it);
* ``est``: ``error_estimate`` of ``propagate`` at its default tolerances over its true error
  ``max |X(T) - X_true(T)|``;
* ``period`` (unless ``--no-period``): the reported ``period_error`` of
  ``verify_orbit(..., correct=True)``, the true one ``(T - T*) / T*`` with ``T*`` the period of
  the true orbit at the same Jacobi constant through the same Poincare section, found by
  Gauss-Newton on residuals from the quadruple-precision flow (Jacobian from heyoka's
  long-double variational equations, tol 1e-19: a Newton step needs only a few digits; the
  Jacobi row uses the cancellation-free excess of :func:`jacobi_excess_ld`), and their ratio;
  also ``|T_reported - T*| / T*``, how far the reported true period is from the truth.

Target: every ratio within a factor 3 of 1.  The load average is printed.
"""

import argparse
import math
import os
import sys
import time
import warnings

import numpy as np

import orbits
from orbits.model import cr3bp, systems
from orbits.periodic import closure_error, verify_orbit

# the hand-written CR3BP kept once in the tests (tests/reference)
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
from reference import cr3bp as reference_field  # noqa: E402

import heyoka as hy

LD = np.longdouble
Q = hy.real128
S3 = LD("0.86602540378443864676372317075293618")  # sqrt(3) / 2

SYSTEMS = [("earth-moon", systems.get_system("earth-moon").mass_ratio), ("mu=1e-5", 1e-5),
           ("mu=3e-6", 3e-6), ("sun-earth", systems.get_system("sun-earth").mass_ratio)]


def _field(m):
    return reference_field.heyoka_equations(hy, m)


class Truth:
    """Long-double heyoka integrators (state, and state + STM) of one mass ratio."""

    def __init__(self, mu):
        self.mu = LD(mu)
        self.ta = hy.taylor_adaptive(_field(hy.par[0]), np.zeros(4, LD), tol=LD(1e-19),
                                     fp_type=LD, compact_mode=True, pars=np.array([self.mu]))
        var = hy.var_ode_sys(_field(hy.par[0]), hy.var_args.vars, order=1)
        self.tv = hy.taylor_adaptive(var, np.zeros(4, LD), tol=LD(1e-19), fp_type=LD,
                                     compact_mode=True, pars=np.array([self.mu]))
        self.ic_var = np.array(self.tv.state)
        self.tq = None

    def flow(self, state, period):
        """X(T) - X0 in quadruple precision (heyoka real128, tol 1e-32), rounded to long
        double: the long-double barycentric field has a rounding floor of its own (~1e-15
        absolute over T ~ 1390, 2^-11 of double's), as large as the errors measured here."""
        if self.tq is None:
            self.tq = hy.taylor_adaptive(_field(hy.par[0]), np.zeros(4, Q), tol=Q(1e-32),
                                         fp_type=Q, compact_mode=True,
                                         pars=np.array([Q(float(self.mu))]))
        state = np.asarray(state, LD)
        x0 = [Q(float(v)) + Q(float(v - LD(float(v)))) for v in state]  # exact from long double
        self.tq.time = Q(0)
        self.tq.state[:] = np.array(x0)
        self.tq.propagate_until(Q(period))
        return state + np.array([LD(float(a - b)) for a, b in zip(self.tq.state, x0)], LD)

    def flow_stm(self, state, period):
        ic = self.ic_var.copy()
        ic[:4] = np.asarray(state, LD)
        self.tv.time = LD(0)
        self.tv.state[:] = ic
        self.tv.propagate_until(LD(period))
        s = np.array(self.tv.state, LD)
        return s[:4], s[4:20].reshape(4, 4).astype(float)

    def rates(self, s):
        mu = self.mu
        x, y, vx, vy = s
        r1 = ((x + mu) ** 2 + y * y) ** LD(1.5)
        r2 = ((x - 1 + mu) ** 2 + y * y) ** LD(1.5)
        return np.array([vx, vy, x + 2 * vy - (1 - mu) * (x + mu) / r1 - mu * (x - 1 + mu) / r2,
                         y - 2 * vx - (1 - mu) * y / r1 - mu * y / r2], LD)


def jacobi_excess_ld(s, mu):
    """C(X) - C(L4) in long double without cancellation: with xi = x - x_L4, eta = y - y_L4 and
    s_i = r_i^2 - 1 = +-xi + sqrt(3) eta + xi^2 + eta^2, C - C_L4 = sum_i 2 c_i q(s_i) - v^2,
    q(s) = 1/r - 1 + s/2 = s^2 (2 + r) / (2 r (1 + r)^2) (c_1 = 1 - mu, c_2 = mu)."""
    xi = s[0] - (LD(0.5) - mu)
    eta = s[1] - S3
    common = 2 * S3 * eta + xi * xi + eta * eta
    total = -(s[2] * s[2] + s[3] * s[3])
    for c, si in ((1 - mu, common + xi), (mu, common - xi)):
        r = np.sqrt(1 + si)
        total += 2 * c * si * si * (2 + r) / (2 * r * (1 + r) ** 2)
    return total


def true_orbit(truth, ref, period, start_state, start_period):
    """Gauss-Newton on long-double residuals: periodicity, phase n . (X0 - X_ref) = 0 and the
    Jacobi excess of ``ref`` (the section and Jacobi constant of ``correct_orbit``)."""
    mu = truth.mu
    ref = np.asarray(ref, LD)
    f_ref = truth.rates(ref).astype(float)
    normal = f_ref / np.linalg.norm(f_ref)
    c_ref = jacobi_excess_ld(ref, mu)
    amp = float(np.linalg.norm((ref - np.asarray(cr3bp.l4_state(float(mu)), LD)).astype(float)))
    x0 = np.asarray(start_state, LD)
    t = LD(start_period)
    res_norm = math.inf
    for _ in range(8):
        # residual from the quadruple-precision flow, Jacobian from the long-double STM
        xt, phi = truth.flow(x0, t), truth.flow_stm(x0, t)[1]
        res = np.concatenate([xt - x0, [np.dot(np.asarray(normal, LD), x0 - ref),
                                         jacobi_excess_ld(x0, mu) - c_ref]])
        res_norm = float(np.abs(res.astype(float)).max()) / amp  # before this step
        grad = _jacobi_grad(x0.astype(float), float(mu))
        jac = np.zeros((6, 5))
        jac[:4, :4] = phi - np.eye(4)
        jac[:4, 4] = truth.rates(xt).astype(float)
        jac[4, :4] = normal
        jac[5, :4] = grad
        step = np.linalg.lstsq(jac, -res.astype(float), rcond=None)[0]
        x0 = x0 + np.asarray(step[:4], LD)
        t = t + LD(step[4])
        if np.abs(step).max() < 1e-17 * max(1.0, float(t)):
            break
    return x0, t, res_norm


def _jacobi_grad(s, mu):
    acc = cr3bp.acceleration(s, mu)
    return 2.0 * np.array([acc[2] - 2.0 * s[3], acc[3] + 2.0 * s[2], -s[2], -s[3]])


def cases(quick):
    orders = (9, 15) if quick else (9, 12, 15)
    amps = (0.005, 0.05) if quick else (0.005, 0.02, 0.05)
    for name, mu in SYSTEMS:
        for family in ("long", "short"):
            for order in orders:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    model = orbits.build_model(mu, family, order=order)
                    for eps in amps:
                        try:
                            orb = model.orbit(eps)
                        except Exception as exc:  # past the series' radius: not a case
                            print(f"# {name} {family} N={order} eps={eps}: {exc}")
                            continue
                        yield name, mu, family, order, eps, np.asarray(orb.state, float), \
                            float(orb.period)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--no-period", action="store_true")
    parser.add_argument("--tol", type=float, default=None,
                        help="rtol = atol of closure_error / verify_orbit (default: theirs)")
    args = parser.parse_args()
    tols = {} if args.tol is None else {"rtol": args.tol, "atol": args.tol}
    ptols = {"rtol": 1e-13, "atol": 1e-13} if args.tol is None else tols
    print(f"# orbits from {os.path.dirname(orbits.__file__)}")
    print(f"# load average {os.getloadavg()}")
    truths = {}
    head = (f"{'system':10s} {'fam':5s} {'N':>2s} {'eps':>5s} {'T':>8s} | {'closure':>9s} "
            f"{'true':>9s} {'ratio':>7s} {'disp':>6s} {'est':>6s}")
    if not args.no_period:
        head += f" | {'period_e':>10s} {'true':>10s} {'ratio':>7s} {'dT*/T*':>8s}"
    print(head)
    worst = [math.inf, 0.0, math.inf, 0.0, math.inf, 0.0]
    t0 = time.perf_counter()
    for name, mu, family, order, eps, state, period in cases(args.quick):
        truth = truths.setdefault(mu, Truth(mu))
        amp = np.linalg.norm(state - cr3bp.l4_state(mu))
        reported = closure_error(state, period, mu, **tols)
        final = truth.flow(state, period)
        true = float(np.linalg.norm((final - np.asarray(state, LD)).astype(float)) / amp)
        ratio = reported / true
        worst[0], worst[1] = min(worst[0], ratio), max(worst[1], ratio)
        move = getattr(orbits.propagate(state, period, mu, **ptols), "displacement", None)
        disp = math.nan if move is None else np.linalg.norm(move) / amp / true
        res = orbits.propagate(state, period, mu)
        est = res.error_estimate / float(np.abs((res.state - final).astype(float)).max())
        worst[4], worst[5] = min(worst[4], est), max(worst[5], est)
        line = (f"{name:10s} {family:5s} {order:2d} {eps:5.3f} {period:8.2f} | {reported:9.2e} "
                f"{true:9.2e} {ratio:7.2f} {disp:6.2f} {est:6.2f}")
        if not args.no_period:
            try:
                check = verify_orbit(state, period, mu, correct=True, **tols)
            except Exception as exc:
                print(line + f" | correction failed: {exc}")
                continue
            x_true, t_true, res = true_orbit(truth, state, period, check.true_orbit.state,
                                             check.true_orbit.period)
            pe_true = float((LD(period) - t_true) / t_true)
            pr = check.period_error / pe_true
            worst[2], worst[3] = min(worst[2], pr), max(worst[3], pr)
            dt = float(abs(LD(check.true_orbit.period) - t_true) / t_true)
            line += (f" | {check.period_error:10.2e} {pe_true:10.2e} {pr:7.2f} {dt:8.1e}")
            if res > 1e-15:
                line += f"  (true-orbit Newton residual {res:.1e})"
        print(line, flush=True)
    print(f"# closure ratio range {worst[0]:.3g} .. {worst[1]:.3g}; error_estimate / true "
          f"error {worst[4]:.3g} .. {worst[5]:.3g}" + (
        "" if args.no_period else f"; period-error ratio range {worst[2]:.3g} .. {worst[3]:.3g}"))
    print(f"# {time.perf_counter() - t0:.0f} s, load average {os.getloadavg()}")


if __name__ == "__main__":
    sys.exit(main())
