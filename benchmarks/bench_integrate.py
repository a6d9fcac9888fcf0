"""Benchmark of orbits.integrate (Taylor, the default) against heyoka and scipy, side by side.

Run by hand::

    python benchmarks/bench_integrate.py

Cases (Earth-Moon, one period of the order-15 series orbits, long family at eps = 0.05 and
short family at eps = 0.1, from ``orbits.build_model``):

1. state over one period: ours vs heyoka ``taylor_adaptive`` at several tolerances, errors
   against heyoka in x87 long double at tol 1e-19 (or, without heyoka, mpmath's ``odefun`` at 30
   digits); and vs scipy's ``solve_ivp(method="DOP853")`` at rtol = atol = 1e-12 (target
   >= 600x with an error no larger than scipy's: our loosest tolerance whose error is at most
   scipy's).  Our rtol is relative to |X - X_L4| (the Taylor method runs in L4-centred
   coordinates), heyoka's to |X|.  Per tolerance a second row times a ``Propagator`` made
   once (settings validated once, as heyoka's integrator object is made once), a third our
   compiled kernel called directly, to show what the Python side (validation, result object)
   costs;
2. state + STM over one period: ours vs heyoka's variational integrator (``var_ode_sys``);
3. a batch of 1000 and of 100000 states near the long orbit, one period each:
   ``propagate_batch`` (SIMD lanes, threads over groups of rows, ``workers`` = the usable
   cores) vs heyoka's
   ``taylor_adaptive_batch`` (SIMD width ``recommended_simd_size()``) run serially and with
   ``ensemble_propagate_until_batch`` (threads).

Timings are wall-clock, the best of 15 rounds of about 0.05 s each (7 for the batch) of the
whole call (ours: validation and the result object included; heyoka: resetting time and state,
then ``propagate_until``), our rounds and heyoka's interleaved so that both see the same drift
of the machine's speed (other load), after a warm-up (numba cache load or compile, heyoka
JIT).  heyoka is optional (skipped if absent).  The load average is printed.
"""

import math
import os
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

import orbits
from orbits.model import cr3bp, systems
import importlib

import orbits.core
from orbits.integrate import Propagator, propagate, propagate_batch, propagate_stm
from orbits.integrate.limits import DEFAULT_MAX_STEPS, DEFAULT_MIN_RADIUS
from orbits.integrate.api import _usable_cores

# the hand-written CR3BP kept once in the tests (tests/reference)
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
from reference import cr3bp as reference_field  # noqa: E402

try:
    import heyoka as hy
except ImportError:  # optional
    hy = None

MU = systems.SYSTEMS["earth-moon"].mass_ratio
TOLS = (1e-11, 1e-12, 1e-13, 1e-15, 1e-16)
#: Batch sizes (the ensemble of heyoka's is timed on the first only: its copies dominate).
N_BATCH = (1000, 100_000)


def best_time(func, repeat=5, number=1):
    best = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            func()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def number_for(func):
    """Calls per timing round so that a round lasts about 0.05 s."""
    t = best_time(func, repeat=1)
    return max(1, int(0.05 / max(t, 1e-7)))


def paired_times(funcs, repeat=15):
    """Best time per call of each function, their rounds interleaved (on a shared machine the
    speed drifts over seconds, and interleaving exposes every function to the same drift)."""
    numbers = [number_for(f) for f in funcs]
    best = [math.inf] * len(funcs)
    for _ in range(repeat):
        for i, (f, number) in enumerate(zip(funcs, numbers)):
            best[i] = min(best[i], best_time(f, repeat=1, number=number))
    return best


def kernel_call(state, period, tol, core=orbits.core):
    """The compiled Taylor run of ``core`` (an ``orbits.core`` package, by default the
    package's) called directly with the arguments ``propagate`` passes it: the integration
    without the Python side (validation, result object).  A ``core`` with ``single.py`` calls
    the generated stepper through it; an older one its numba ``kernels.taylor_run``, with the
    arguments its revision takes."""
    y0 = np.ascontiguousarray(state, dtype=float)
    n = y0.shape[0]
    no_times, no_rows = np.empty(0), np.empty((0, n))
    abort = np.zeros(1, dtype=np.int64)
    package = core.__name__.rsplit(".", 1)[0]
    try:  # the revision's own generated field, where it has one
        fields = importlib.import_module(package + ".integrate.arguments").field_arguments
    except ModuleNotFoundError:
        fields = getattr(importlib.import_module(package + ".integrate.api"),
                         "_field_arguments", None)
    try:
        single = importlib.import_module(core.__name__ + ".single")
    except ModuleNotFoundError:
        single = None
    if single is not None:
        field = fields(MU, n, "taylor", tol, tol)
        try:  # a list where the revision's run packs one (an older one reads an array)
            start = y0.tolist()
            single.taylor_run(start, 0.0, MU, tol, tol, DEFAULT_MAX_STEPS, DEFAULT_MIN_RADIUS,
                              field, abort)
        except AttributeError:
            start = y0
        return lambda: single.taylor_run(start, period, MU, tol, tol, DEFAULT_MAX_STEPS,
                                         DEFAULT_MIN_RADIUS, field, abort)
    kern = importlib.import_module(core.__name__ + ".kernels")
    y_out, y_move = np.empty(n), np.empty(n)
    # what a kernel of this revision takes beyond the 17 arguments of the first: the generated
    # field (kernels, parameters, origin) and the abort flag (orbits.integrate.interrupt)
    count = kern.taylor_run.py_func.__code__.co_argcount
    extra = (abort,) if count > 17 else ()
    if count > 18:
        extra = (*fields(MU, n, "taylor", tol, tol), *extra)
    return lambda: kern.taylor_run(y0, period, MU, tol, tol, no_times, DEFAULT_MAX_STEPS,
                                   DEFAULT_MIN_RADIUS, y_out, y_move, no_rows, 0, 0.0, 0, 0,
                                   no_times, no_rows, *extra)


def hy_system(mu):
    return reference_field.heyoka_equations(hy, mu)


def reference(state, period, stm=False):
    """Final state (and STM) at high precision: heyoka long double, else mpmath."""
    if hy is not None:
        ld = np.longdouble
        sys_ = hy_system(ld(MU))
        if stm:
            sys_ = hy.var_ode_sys(sys_, hy.var_args.vars, order=1)
        ta = hy.taylor_adaptive(sys_, np.array(state, dtype=ld), tol=ld(1e-19), fp_type=ld,
                                compact_mode=True)
        ta.propagate_until(ld(period))
        return np.array(ta.state, dtype=ld), "heyoka long double, tol 1e-19"
    import mpmath as mp
    if stm:
        return None, "none (heyoka absent)"
    with mp.workdps(30):
        sol = mp.odefun(reference_field.mp_field(MU), 0, [mp.mpf(float(v)) for v in state])
        return np.array([float(v) for v in sol(period)]), "mpmath odefun, 30 digits"


def err(a, ref):
    return float(np.abs(np.asarray(a, dtype=ref.dtype) - ref).max())


def row(name, seconds, error, base=None):
    ratio = "" if base is None else f"{base / seconds:9.2f}x"
    print(f"  {name:38s} {seconds * 1e6:11.1f} us  err {error:9.2e}  {ratio}")


def single_period(label, state, period):
    print(f"\n1. {label}: one period T = {period:.6f}, state only")
    ref, how = reference(state, period)
    print(f"  reference: {how}")
    ours = {}
    held = {}
    theirs = {}
    kernel_only = {}
    for tol in TOLS:
        func = lambda tol=tol: propagate(state, period, MU, rtol=tol, atol=tol)  # noqa: E731
        error = err(func().state, ref)
        prop = Propagator(MU, rtol=tol, atol=tol)
        own = lambda prop=prop: prop.propagate(state, period)  # noqa: E731
        kernel = kernel_call(state, period, tol)
        if hy is None:
            ours[tol], held[tol], kernel_only[tol] = (
                (t, error) for t in paired_times([func, own, kernel]))
            continue
        ta = hy.taylor_adaptive(hy_system(MU), list(state), tol=tol)

        def run(ta=ta):
            ta.time = 0.0
            ta.state[:] = state
            ta.propagate_until(period)
        run()
        t_o, t_p, t_k, t_h = paired_times([func, own, kernel, run])
        ours[tol] = (t_o, error)
        held[tol] = (t_p, error)
        kernel_only[tol] = (t_k, error)
        theirs[tol] = (t_h, err(ta.state, ref))
    for tol in TOLS:
        t_h = theirs.get(tol, (None,))[0]
        row(f"ours   taylor tol {tol:g}", *ours[tol], base=t_h)
        row("  ours, a Propagator (settings validated once)", *held[tol], base=t_h)
        row("  ours, the kernel alone (no validation)", *kernel_only[tol], base=t_h)
        if tol in theirs:
            row(f"heyoka taylor tol {tol:g}", *theirs[tol])
    if theirs:
        # equal accuracy: for each error level reached, the fastest of our runs at least as
        # accurate against the fastest of heyoka's
        for name, runs in (("propagate", ours), ("Propagator", held)):
            for tol, (_, e_o) in runs.items():
                t_o = min(t for t, e in runs.values() if e <= e_o)
                ok = [t for t, e in theirs.values() if e <= e_o]
                if ok:
                    print(f"  equal accuracy (err <= {e_o:.2e}), {name}: ours {t_o * 1e6:.1f} us, "
                          f"heyoka {min(ok) * 1e6:.1f} us -> {min(ok) / t_o:.2f}x")
                else:
                    print(f"  equal accuracy (err <= {e_o:.2e}), {name}: heyoka never reaches it")
    sp = lambda: solve_ivp(lambda t, y: cr3bp.acceleration(y, MU), (0.0, period),  # noqa: E731
                           state, method="DOP853", rtol=1e-12, atol=1e-12)
    sol = sp()
    e_s = err(sol.y[:, -1], ref)
    # scipy is timed apart: right after a solve_ivp call our next calls run slower for a
    # while, so interleaving would penalise ours
    t_s = best_time(sp, repeat=5)
    row("scipy DOP853 rtol=atol=1e-12", t_s, e_s)
    # the target: our loosest tolerance (fewest steps, lowest order) whose error is no larger
    # than scipy's
    tol = max(k for k, v in ours.items() if v[1] <= e_s)
    t_o, e_o = ours[tol]
    print(f"  ours (tol {tol:g}, the loosest with error <= scipy's) vs scipy: {t_s / t_o:.0f}x "
          f"faster (target >= 600x), error {e_o:.2e} vs {e_s:.2e}")
    return ours, theirs


def stm_period(label, state, period):
    print(f"\n2. {label}: one period with the 4x4 STM")
    ref, how = reference(state, period, stm=True)
    print(f"  reference: {how}")
    for tol in TOLS:
        func = lambda tol=tol: propagate_stm(state, period, MU, rtol=tol, atol=tol)  # noqa: E731
        res = func()
        mine = np.concatenate([res.state, res.stm.ravel()])
        e_o = err(mine, ref) if ref is not None else math.nan
        t_h = None
        if hy is None:
            t_o = paired_times([func])[0]
        else:
            ta = hy.taylor_adaptive(hy.var_ode_sys(hy_system(MU), hy.var_args.vars, order=1),
                                    list(state), tol=tol)
            ic = np.array(ta.state)

            def run(ta=ta, ic=ic):
                ta.time = 0.0
                ta.state[:] = ic
                ta.propagate_until(period)
            run()
            t_o, t_h = paired_times([func, run])
            e_h = err(ta.state, ref)
        row(f"ours   STM tol {tol:g}", t_o, e_o, base=t_h)
        if t_h is not None:
            row(f"heyoka var tol {tol:g}", t_h, e_h)


def batch(state, period, count):
    rng = np.random.default_rng(0)
    states = state + 1e-3 * rng.standard_normal((count, 4))
    repeat = 7 if count <= 10_000 else 3
    print(f"\n3. batch of {count} states near the long orbit, one period each "
          f"(ours: one thread per usable core, {_usable_cores()})")
    for tol in (1e-13, 1e-15):
        func = lambda: propagate_batch(states, period, MU, rtol=tol, atol=tol)  # noqa: E731
        res = func()
        if hy is None:
            t_o = paired_times([func], repeat=repeat)[0]
        else:
            bs = hy.recommended_simd_size()
            ta = hy.taylor_adaptive_batch(hy_system(MU), np.ascontiguousarray(states[:bs].T),
                                          tol=tol)
            chunks = [np.ascontiguousarray(states[k:k + bs].T) for k in range(0, count, bs)]
            out = np.empty_like(states)

            def serial():
                for k, c in enumerate(chunks):
                    ta.set_time(0.0)
                    ta.state[:] = c
                    ta.propagate_until(period)
                    out[k * bs:(k + 1) * bs] = ta.state.T
            serial()
            t_o, t_s = paired_times([func, serial], repeat=repeat)
            def ensemble():
                def gen(tab, i):
                    tab.set_time(0.0)
                    tab.state[:] = chunks[i]
                    return tab
                return hy.ensemble_propagate_until_batch(ta, period, len(chunks), gen)
            t_e = None
            if count == N_BATCH[0]:
                ensemble()
                t_e = best_time(ensemble, repeat=3)
            diff = float(np.abs(out - res.states).max())
        line = f"  tol {tol:g}: ours {t_o * 1e3:8.2f} ms"
        if hy is not None:
            line += f" | heyoka SIMD batch {bs}: serial {t_s * 1e3:8.2f} ms ({t_s / t_o:.2f}x)"
            if t_e is not None:
                line += f", ensemble threads {t_e * 1e3:8.2f} ms ({t_e / t_o:.2f}x)"
            line += f" | max |ours - heyoka| {diff:.1e}"
        print(line)


def main():
    print(f"load average {os.getloadavg()}, {os.cpu_count()} cores; heyoka "
          f"{getattr(hy, '__version__', 'absent')}; ratios > 1: ours faster")
    cases = []
    for family, eps in (("long", 0.05), ("short", 0.1)):
        orb = orbits.build_model(MU, family, order=15).orbit(eps)
        cases.append((f"{family} eps={eps}", np.asarray(orb.state, float), float(orb.period)))
    for label, state, period in cases:  # warm-up: cache load / JIT
        propagate(state, period, MU)
        propagate_stm(state, period, MU)
    propagate_batch(np.tile(cases[0][1], (4, 1)), cases[0][2], MU)
    for label, state, period in cases:
        single_period(label, state, period)
    for label, state, period in cases:
        stm_period(label, state, period)
    for count in N_BATCH:
        batch(cases[0][1], cases[0][2], count)
    print(f"\nload average at the end {os.getloadavg()}")


if __name__ == "__main__":
    main()
