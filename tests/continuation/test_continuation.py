"""Family continuation (orbits.continuation): members verified by scipy, stopping at resonances,
continuation in the mass ratio, the CSV, the JSON and the plot.

The evidence is independent of the code under test: a hand-written CR3BP field integrated by
scipy (closure, maximum distance), a monodromy matrix by central differences of that flow
(stability indices at the located stops), the Jacobi constant written out by hand and the L4
frequencies from the closed-form characteristic equation.  Where a family ends (its size, its
Jacobi constant) has no independent value: those literals are marked "regression value from
this package, not an independent reference".
"""

import json
import math
import os
import types
import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from orbits import cli, continuation, periodic
from orbits.model import cr3bp
from orbits.continuation import arclength, events, follow
from orbits.continuation import mass_ratio as mass_ratio_path
from orbits.plumbing import files
from orbits.plumbing.errors import ContinuationWarning, InputError, NumericalFailure

from reference import EARTH_MOON, ROUTH
from reference import cr3bp as reference
from reference.cr3bp import jacobi_constant as hand_jacobi
from reference.cr3bp import l4_frequencies


def linear_frequency(mu, family):
    return l4_frequencies(mu)[0 if family == "long" else 1]


def hand_jacobi_l4(mu):
    """C at L4 at rest (r1 = r2 = 1, |r|^2 = 1 - mu + mu^2)."""
    return 1.0 - mu + mu * mu + 2.0


def sampled_max_distance(state, period, mu, samples=4001):
    """Maximum distance from L4 over one period, sampled densely by scipy."""
    traj = scipy_orbit(state, period, mu, samples=samples)
    return np.linalg.norm(traj[:, :2] - reference.l4(mu)[:2], axis=1).max()


def scipy_orbit(state, period, mu, samples=None):
    t_eval = None if samples is None else np.linspace(0.0, period, samples)
    sol = solve_ivp(reference.field, (0.0, period), np.asarray(state, float), method="DOP853",
                    rtol=1e-12, atol=1e-13, args=(mu,), t_eval=t_eval)
    assert sol.success
    return sol.y.T


def relative_closure(state, period, mu):
    state = np.asarray(state, float)
    final = scipy_orbit(state, period, mu)[-1]
    l4 = reference.l4(mu, spatial=state.size == 6)
    return np.linalg.norm(final - state) / np.linalg.norm(state - l4)


def difference_stability_index(state, period, mu, h=1e-6):
    """(trace M - 2) / 2 of the monodromy M by central differences of the scipy flow (of its
    in-plane 4x4 block for a 6-state in the plane z = vz = 0: the in-plane index)."""
    trace = 0.0
    n = len(state)
    for j in ([0, 1, 3, 4] if n == 6 else range(4)):
        e = np.zeros(n)
        e[j] = h
        plus = scipy_orbit(np.asarray(state) + e, period, mu)[-1]
        minus = scipy_orbit(np.asarray(state) - e, period, mu)[-1]
        trace += (plus[j] - minus[j]) / (2.0 * h)
    return 0.5 * (trace - 2.0)


@pytest.fixture(scope="module")
def short_family():
    return continuation.follow_family(EARTH_MOON, "short", count=40, step=0.05)


def test_short_family_earth_moon_to_resonance(short_family):
    fam = short_family
    # every member closes under an independent integrator, and its Jacobi constant is the
    # hand-written one of its state, conserved along the scipy orbit
    for m in fam.members:
        assert relative_closure(m.state, m.period, EARTH_MOON) < 1e-9
        assert m.jacobi_constant == pytest.approx(hand_jacobi(m.state, EARTH_MOON), abs=1e-13)
    half = scipy_orbit(fam.members[5].state, fam.members[5].period / 2, EARTH_MOON)[-1]
    assert hand_jacobi(half, EARTH_MOON) == pytest.approx(fam.members[5].jacobi_constant, abs=1e-11)
    # the first member is in the linear limit: period 2 pi / omega_short, multipliers
    # exp(+-i omega_long T), i.e. rotation number omega_long / omega_short mod 1 (0.3124)
    w_long, w_short = l4_frequencies(EARTH_MOON)
    assert fam.members[0].period == pytest.approx(2 * math.pi / w_short, rel=1e-4)
    assert fam.rotation_numbers[0] == pytest.approx((w_long / w_short) % 1.0, abs=1e-4)
    # it stops at the 1/3 resonance (theta/2pi goes from 0.312 up to 1/3), and says so
    assert fam.stop_kind == "resonance" and fam.resonance == (1, 3)
    assert "1/3" in fam.stop_reason and fam.stop_event == "resonance 1/3"
    assert np.all(fam.rotation_numbers[:-1] < 1.0 / 3.0)
    # the located resonant orbit: nu = cos(2 pi / 3) = -1/2 by a difference monodromy of the
    # scipy flow
    last = fam.members[-1]
    assert difference_stability_index(last.state, last.period, EARTH_MOON) == \
        pytest.approx(-0.5, abs=1e-6)
    # a smooth family: Jacobi constant falls and the size grows monotonically
    assert np.all(np.diff(fam.jacobi_constants) < 0) and np.all(np.diff(fam.max_distances) > 0)
    # regression value from this package, not an independent reference: the resonance lies
    # beyond a distance 0.3 from L4
    assert fam.max_distances.max() > 0.3


def test_max_distance_matches_samples(short_family):
    m = short_family.members[4]
    assert m.max_distance == pytest.approx(sampled_max_distance(m.state, m.period, EARTH_MOON),
                                           rel=1e-4)


def test_max_distance_stop(short_family):
    limit = 0.2
    fam = continuation.follow_family(EARTH_MOON, "short", count=40, step=0.05, max_distance=limit)
    assert fam.stop_kind == "max_distance" and f"{limit:g}" in fam.stop_reason
    assert fam.stop_event == "max-distance"
    assert len(fam.members) < len(short_family.members)
    # the last member is the first to reach the limit, by dense sampling with scipy
    distances = [sampled_max_distance(m.state, m.period, EARTH_MOON) for m in fam.members[-2:]]
    assert distances[0] < limit <= distances[1]
    assert relative_closure(fam.members[-1].state, fam.members[-1].period, EARTH_MOON) < 1e-9


def test_long_family_earth_moon_stops_at_resonance():
    fam = continuation.follow_family(EARTH_MOON, "long", count=60, step=0.05)
    # linear limit: period 2 pi / omega_long, rotation number omega_short / omega_long mod 1
    w_long, w_short = l4_frequencies(EARTH_MOON)
    assert fam.members[0].period == pytest.approx(2 * math.pi / w_long, rel=1e-4)
    assert fam.rotation_numbers[0] == pytest.approx((w_short / w_long) % 1.0, abs=1e-4)
    # theta/2pi rises from 0.2008 to 1/4: nu = cos(pi / 2) = 0 there, by a difference monodromy
    assert fam.stop_kind == "resonance" and fam.resonance == (1, 4)
    last = fam.members[-1]
    assert difference_stability_index(last.state, last.period, EARTH_MOON) == \
        pytest.approx(0.0, abs=2e-6)
    # regression value from this package, not an independent reference: the 1/4 resonance
    # lies beyond distance 0.6
    assert fam.max_distances[-1] > 0.6
    for m in fam.members[::4] + (fam.members[-1],):
        assert relative_closure(m.state, m.period, EARTH_MOON) < 1e-9
    # between members the pair never left the unit circle or crossed a q <= 4 value; the last
    # member is the located crossing, on the critical value nu = 0 itself (its sign rounding)
    nu = fam.column("in_plane_index")
    assert np.all((nu[:-1] > 0.0) & (nu[:-1] < 1.0)) and abs(nu[-1]) < 1e-9


def test_count_and_jacobi_change_limits():
    fam = continuation.follow_family(0.001, "short", count=5, step=0.05, max_jacobi_change=2e-3)
    assert fam.stop_kind == "count" and len(fam.members) == 5
    assert np.all(np.abs(np.diff(fam.jacobi_constants)) <= 2e-3)
    for m in fam.members:
        assert relative_closure(m.state, m.period, 0.001) < 1e-9


@pytest.mark.parametrize("step", [0.1, 0.03])
def test_short_family_mu_0001_stops_at_plus_one(step):
    # for mu = 0.001 the short family grows to huge orbits (period -> 2 pi) until the nontrivial
    # multipliers reach +1; whatever the step, it stops there instead of sliding onto another branch
    fam = continuation.follow_family(0.001, "short", count=300, step=step)
    # (a turning point: a fold, or the pitchfork where the family meets its mirror image
    # about L5, 'reached_family'; or a located +1 crossing)
    assert fam.stop_kind in ("turning", "reached_family", "bifurcation")
    assert fam.stop_event in ("fold", "pitchfork", "branch-point") and "+1" in fam.stop_reason
    last = fam.members[-1]
    # within the touch distance 1e-4 of +1, by a difference monodromy of the scipy flow
    assert difference_stability_index(last.state, last.period, 0.001) > 1.0 - 1.2e-4
    # regression values from this package, not an independent reference: where the family
    # ends, and its size there
    assert last.jacobi_constant == pytest.approx(1.7955, abs=2e-3)
    assert fam.max_distances[-1] > 2.5
    assert np.all(np.diff(fam.jacobi_constants) < 0)
    assert relative_closure(last.state, last.period, 0.001) < 1e-9


def test_seed_parameter_and_bad_input():
    mu = EARTH_MOON
    omega = cr3bp.l4_linearization(mu).frequency_short
    state = cr3bp.linear_orbit_state(mu, "short", 0.02)
    fam = continuation.follow_family(mu, "short", count=2, seed_state=state,
                                     seed_period=2 * math.pi / omega)
    first = fam.members[0]
    assert relative_closure(first.state, first.period, mu) < 1e-9
    assert first.max_distance == pytest.approx(sampled_max_distance(first.state, first.period, mu),
                                               rel=1e-4)
    # corrected at the seed's Jacobi constant, so near the seed's size
    assert first.jacobi_constant == pytest.approx(hand_jacobi(state, mu), abs=1e-12)
    with pytest.raises(InputError, match="seed"):
        continuation.follow_family(mu, "short", seed_state=state)
    with pytest.raises(InputError, match="mass_ratio"):
        continuation.follow_family(0.05, "short")
    with pytest.raises(InputError, match="family"):
        continuation.follow_family(mu, "medium")
    with pytest.raises(InputError, match="step"):
        continuation.follow_family(mu, "long", step=-0.1)


@pytest.mark.parametrize("kwargs, match", [
    (dict(count=True), r"count must be an integer >= 1"),
    (dict(count=2.5), "count"),
    (dict(count=0), "count"),
    (dict(max_iterations="a"), r"max_iterations must be an integer >= 1"),
    (dict(max_iterations=0), "max_iterations"),
    (dict(max_resonance_order=1), r"max_resonance_order must be an integer >= 2"),
    (dict(tol=0.0), "tol"),
    (dict(rtol=1e-6), "rtol.*accurate integration"),
    (dict(atol=True), "atol"),
    (dict(step=True), "step"),
    (dict(max_distance=-1.0), "max_distance"),
    (dict(seed_amplitude=0.0), "seed_amplitude"),
    (dict(seed_state=[0.5, 0.8, 0.0], seed_period=6.0), "seed_state"),
    (dict(seed_state=[0.48, 0.87, 0.0, 0.0], seed_period=-6.0), "seed_period"),
])
def test_follow_family_refuses_bad_parameters(kwargs, match, monkeypatch):
    def no_work(*args, **kw):
        raise AssertionError("work started before the input was checked")

    monkeypatch.setattr(follow, "correct_orbit", no_work)
    with pytest.raises(InputError, match=match):
        continuation.follow_family(EARTH_MOON, "short", **kwargs)


@pytest.mark.parametrize("family, fix", [("short", "jacobi"), ("long", "distance")])
def test_mass_ratio_continuation(family, fix):
    mu0, mu1 = EARTH_MOON, 0.001
    omega0 = cr3bp.l4_linearization(mu0).frequency(family)
    start = periodic.correct_orbit(cr3bp.linear_orbit_state(mu0, family, 0.04), 2 * math.pi / omega0, mu0)
    path = continuation.continue_in_mass_ratio(start, mu1, steps=8, fix=fix)
    end = path[-1]
    assert end.mass_ratio == mu1 and len(path) == 8
    # the correction at the new mu confirms it (already converged: no update needed)
    again = periodic.correct_orbit(end.state, end.period, mu1)
    assert again.iterations == 0
    assert relative_closure(end.state, end.period, mu1) < 1e-9
    # and it is the same family at the new mu: period near 2 pi / omega(mu1)
    assert end.period == pytest.approx(2 * math.pi / linear_frequency(mu1, family), rel=0.01)
    if fix == "distance":
        d0 = np.linalg.norm(start.state[:2] - cr3bp.l4_position(mu0))
        assert np.linalg.norm(end.state[:2] - cr3bp.l4_position(mu1)) == pytest.approx(d0, rel=1e-9)
    else:
        excess = lambda o, mu: hand_jacobi_l4(mu) - hand_jacobi(o.state, mu)
        assert excess(end, mu1) == pytest.approx(excess(start, mu0), rel=1e-9)


def corrected(mu, family, amplitude):
    omega = cr3bp.l4_linearization(mu).frequency(family)
    return periodic.correct_orbit(cr3bp.linear_orbit_state(mu, family, amplitude),
                                  2 * math.pi / omega, mu)


def jacobi_excess(orbit):
    """C_L4 - C, the energy of an orbit above L4's (written out by hand)."""
    return hand_jacobi_l4(orbit.mass_ratio) - hand_jacobi(orbit.state, orbit.mass_ratio)


@pytest.mark.parametrize("family", ["long", "short"])
def test_mass_ratio_continuation_across_routh(family):
    # 0.037 -> 0.0386 crosses Routh's value 0.0385209, where both linear frequencies reach
    # sqrt(1/2) and L4 turns unstable; the orbits of a fixed energy above L4 go on past it
    mu0, mu1 = 0.037, 0.0386
    start = corrected(mu0, family, 0.02)
    path = continuation.continue_in_mass_ratio(start, mu1, steps=4, fix="jacobi")
    assert [p.mass_ratio < ROUTH for p in path] == [True, True, True, False]
    end = path[-1]
    assert end.mass_ratio == mu1
    # confirmed at the target mu: a correction from it has nothing to update, scipy closes it
    again = periodic.correct_orbit(end.state, end.period, mu1)
    assert again.iterations == 0
    assert relative_closure(end.state, end.period, mu1) < 1e-9
    assert jacobi_excess(end) == pytest.approx(jacobi_excess(start), rel=1e-9)
    # still its own family: the long orbit's period above the linear period at Routh's value,
    # 2 pi sqrt(2), the short one's below
    t_routh = 2 * math.pi * math.sqrt(2.0)
    assert 0.0 < (end.period - t_routh) * (1 if family == "long" else -1) < 0.15


def test_period_scale_continuous_at_routh():
    below = ROUTH * (1.0 - 1e-10)
    for family in ("long", "short"):
        assert mass_ratio_path.frequency_scale(below, family) == pytest.approx(math.sqrt(0.5), abs=1e-4)
        assert mass_ratio_path.frequency_scale(ROUTH, family) == \
            pytest.approx(math.sqrt(0.5), rel=1e-12)
    # below it: the closed-form L4 frequencies
    for family in ("long", "short"):
        assert mass_ratio_path.frequency_scale(EARTH_MOON, family) == \
            pytest.approx(linear_frequency(EARTH_MOON, family), rel=1e-12)
    # above Routh's value: the imaginary part of L4's complex eigenvalues, by numpy's roots of
    # lambda^4 + lambda^2 + 27 mu (1 - mu) / 4
    mu = 0.05
    roots = np.roots([1.0, 0.0, 1.0, 0.0, 27.0 * mu * (1.0 - mu) / 4.0])
    assert mass_ratio_path.frequency_scale(mu, "long") == pytest.approx(np.abs(roots.imag).max(),
                                                                        rel=1e-12)


def test_mass_ratio_continuation_failure_reports_reached():
    # with the distance from L4 held at 0.02, the long and short orbits meet (their nontrivial
    # multipliers reach +1) near mu = 0.03853: at 0.0386 there is none of that size to find
    mu0, mu1, steps = 0.037, 0.0386, 4
    start = corrected(mu0, "long", 0.02)
    with pytest.raises(NumericalFailure) as info:
        continuation.continue_in_mass_ratio(start, mu1, steps=steps, fix="distance")
    reached = info.value.reached
    assert "step 4 of 4" in str(info.value) and reached["mass_ratio"] == mu1
    third = math.exp(math.log(mu0) + (math.log(mu1) - math.log(mu0)) * 3 / steps)
    assert reached["last_mass_ratio"] == pytest.approx(third, rel=1e-14)
    last = reached["last_orbit"]
    assert last.mass_ratio == reached["last_mass_ratio"]
    assert relative_closure(last.state, last.period, last.mass_ratio) < 1e-9
    d0 = np.linalg.norm(start.state[:2] - cr3bp.l4_position(mu0))
    assert np.linalg.norm(last.state[:2] - cr3bp.l4_position(last.mass_ratio)) == \
        pytest.approx(d0, rel=1e-9)
    assert {"state", "period", "iterations", "residual"} <= set(reached)


@pytest.fixture(scope="module")
def earth_moon_orbit():
    return corrected(EARTH_MOON, "short", 0.02)


@pytest.mark.parametrize("steps", [1, 2, 5])
def test_mass_ratio_continuation_to_the_same_mu_refused(earth_moon_orbit, steps):
    with pytest.raises(InputError, match="mass_ratio must differ from orbit.mass_ratio"):
        continuation.continue_in_mass_ratio(earth_moon_orbit, earth_moon_orbit.mass_ratio,
                                            steps=steps)


@pytest.mark.parametrize("kwargs, match", [
    (dict(tol=0.0), "tol"),
    (dict(tol=1.5), "tol"),
    (dict(rtol=0.5), "rtol.*accurate integration"),
    (dict(atol=1e-6), "atol.*accurate integration"),
    (dict(atol=True), "atol"),
    (dict(max_iterations="a"), r"max_iterations must be an integer >= 1"),
    (dict(max_iterations=0), "max_iterations"),
    (dict(steps=True), "steps"),
    (dict(steps=0), "steps"),
    (dict(fix="energy"), "fix"),
    (dict(mass_ratio=0.7), "mass_ratio"),
    (dict(orbit="not an orbit"), "orbit"),
])
def test_mass_ratio_continuation_bad_input(earth_moon_orbit, kwargs, match):
    args = dict(orbit=earth_moon_orbit, mass_ratio=0.01)
    args.update(kwargs)
    with pytest.raises(InputError, match=match):
        continuation.continue_in_mass_ratio(**args)


def read_csv(path):
    lines = [line for line in open(path).read().splitlines() if not line.startswith("#")]
    names = lines[0].split(",")
    # the 'complex_quadruplet' and 'symmetric' columns are True/False
    rows = np.array([[{"True": 1.0, "False": 0.0}.get(v, None) if v in ("True", "False")
                      else float(v) for v in line.split(",")] for line in lines[1:]])
    return {name: rows[:, k] for k, name in enumerate(names)}


def test_csv_written_and_read_back(short_family, tmp_path):
    path = tmp_path / "family.csv"
    continuation.write_family_csv(short_family, path, command="orbits family --family short")
    text = path.read_text()
    comments = [line for line in text.splitlines() if line.startswith("#")]
    assert any("command: orbits family --family short" in c for c in comments)
    import importlib.metadata
    assert any(importlib.metadata.version("l4orbits") in c for c in comments)
    assert any("parameters:" in c and "step=0.05" in c for c in comments)
    data = read_csv(path)
    assert len(data["period"]) == len(short_family.members)
    assert np.allclose(data["period"], short_family.periods, rtol=0, atol=0)
    assert np.allclose(np.column_stack([data[k] for k in ("x", "y", "z", "vx", "vy", "vz")]),
                       short_family.states, rtol=0, atol=0)
    # a planar family: z = vz = 0 up to the corrector's rounding
    assert np.abs(short_family.states[:, [2, 5]]).max() < 1e-15
    assert list(os.listdir(tmp_path)) == ["family.csv"]


def test_interrupted_csv_write_leaves_nothing(short_family, tmp_path, monkeypatch):
    """The rename of the finished temporary file fails: no partial or temporary file stays and
    an existing file is left as it was."""
    path = tmp_path / "family.csv"
    written = []

    def failing_replace(src, dst):
        # the temporary file is complete when the rename comes
        written.append(open(src).read())
        raise OSError("interrupted (simulated)")

    monkeypatch.setattr(files.os, "replace", failing_replace)
    with pytest.raises(OSError, match="simulated"):
        continuation.write_family_csv(short_family, path)
    assert os.listdir(tmp_path) == []
    path.write_text("old\n")
    with pytest.raises(OSError, match="simulated"):
        continuation.write_family_csv(short_family, path)
    assert path.read_text() == "old\n" and os.listdir(tmp_path) == ["family.csv"]
    # what would have been written: the whole table (header, columns, every member)
    lines = written[0].splitlines()
    body = [line for line in lines if not line.startswith("#")]
    assert body[0] == ",".join(continuation.CSV_COLUMNS)
    assert len(body) == 1 + len(short_family.members)
    period = continuation.CSV_COLUMNS.index("period")
    assert float(body[-1].split(",")[period]) == short_family.members[-1].period


def test_plot(short_family, tmp_path):
    pytest.importorskip("matplotlib")
    from orbits.plumbing.figures import new_axes, save_figure

    axes = short_family.plot()
    assert len(axes) == 3
    ax_orb, _, ax_nu = axes
    n = len(short_family.members)
    # one drawn orbit per member, closed (scipy agrees on the end point), around L4
    first = ax_orb.lines[0].get_xydata()
    assert len(ax_orb.lines) == n + 3
    assert np.allclose(first[0], first[-1], atol=1e-9)
    assert np.allclose(first[0], short_family.members[0].state[:2], atol=0)
    assert np.allclose(ax_orb.lines[n].get_xydata()[0], [0.5 - EARTH_MOON, math.sqrt(3) / 2])
    # the stability indices against the Jacobi constant, titled with the stop kind
    assert np.array_equal(ax_nu.lines[0].get_xdata(), short_family.jacobi_constants)
    assert np.array_equal(ax_nu.lines[0].get_ydata(), short_family.column("indices")[:, 0])
    assert "stop: resonance" in ax_nu.get_title()
    out = tmp_path / "family.png"
    save_figure(axes[0].figure, out)
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000
    assert os.listdir(tmp_path) == ["family.png"]
    # on given axes: the same Axes come back, drawn on
    given = new_axes(3)
    assert list(short_family.plot(ax=given, samples=50)) == list(given)
    assert len(given[0].lines) == n + 3
    with pytest.raises(InputError, match="three Axes"):
        short_family.plot(ax=given[0])


def test_to_dict_is_the_cli_json(short_family):
    out = short_family.to_dict()
    # the keys of every family, planar or spatial
    assert list(out) == ["mass_ratio", "family", "count", "stop_kind", "stop_event",
                         "stop_reason", "resonance", "reached_family", "members",
                         "bifurcations", "warnings", "parameters"]
    assert out["count"] == len(short_family.members) and out["resonance"] == [1, 3]
    assert out["stop_event"] == "resonance 1/3"
    assert [b["event"] for b in out["bifurcations"]] == ["resonance 1/3"]
    member = out["members"][-1]
    assert list(member) == list(continuation.CSV_COLUMNS)
    last = short_family.members[-1]
    assert [member[k] for k in ("stability_index_1", "stability_index_2")] == list(last.indices)
    assert member["in_plane_index"] == last.in_plane_index
    assert [member[k] for k in ("x", "y", "z", "vx", "vy", "vz")] == list(last.state)
    assert member["period"] == last.period
    json.dumps(out, allow_nan=False)


def test_failure_stop_warns_and_keeps_the_warning():
    # no step down to step/1024 keeps the Jacobi constant within 1e-12: the family ends with
    # its seed, says why, and a library user sees it as a ContinuationWarning
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fam = continuation.follow_family(EARTH_MOON, "short", count=4, step=0.05,
                                         max_jacobi_change=1e-12)
    assert fam.stop_kind == "failure" and len(fam.members) == 1
    assert "smallest step" in fam.stop_reason and "Jacobi change too large" in fam.stop_reason
    # 0.05 halved until below 0.05 / 1024: the last step tried is 0.05 / 2^10
    assert f"{0.05 / 1024:.3g}" in fam.stop_reason
    issued = [w for w in caught if issubclass(w.category, ContinuationWarning)]
    assert [str(w.message) for w in issued] == list(fam.warnings) and len(issued) == 1
    assert fam.stop_reason in fam.warnings[0]
    assert issued[0].filename == __file__  # attributed to the caller of follow_family


def test_resonance_values_closed_form():
    # theta/2pi = p/q in [0, 1/2], q <= 5, reduced: 0/1, 1/2, 1/3, 1/4, 1/5, 2/5
    got = [(c.p, c.q, c.value) for c in events.resonance_values(5)]
    assert [(p, q) for p, q, _ in got] == [(0, 1), (1, 2), (1, 3), (1, 4), (1, 5), (2, 5)]
    golden = (math.sqrt(5.0) - 1.0) / 4.0  # cos(2 pi / 5)
    assert np.allclose([v for _, _, v in got], [1.0, -1.0, -0.5, 0.0, golden, -golden - 0.5],
                       atol=1e-15)
    assert [c.kind for c in events.resonance_values(3)] == ["bifurcation", "bifurcation",
                                                            "resonance"]


def fake(nu, jacobi=3.0):
    """A stand-in orbit with a vector of stability indices (as a spatial orbit would have)."""
    return types.SimpleNamespace(nu=np.atleast_1d(np.asarray(nu, float)), jacobi_constant=jacobi)


def indexed(nu):
    """A stand-in orbit with a vector of stability indices."""
    return types.SimpleNamespace(stability=types.SimpleNamespace(
        indices=np.atleast_1d(np.asarray(nu, float))))


def test_event_classifier_on_index_vectors():
    clf = events.EventClassifier(4)
    # a second index crossing cos(2 pi / 3) = -1/2 is found and named
    ((_, j, c),) = clf.crossings([0.3, -0.48], [0.31, -0.52])
    assert j == 1 and (c.p, c.q) == (1, 3) and events.kind_of(c) == "resonance 1/3"
    # two crossings in one step: the one nearer the old member comes first (0.01 from 0 vs
    # 0.02 from -1/2)
    first, second = clf.crossings([0.01, -0.48], [-0.01, -0.52])
    assert (first[2].p, first[2].q) == (1, 4) and first[1] == 0
    assert (second[2].p, second[2].q) == (1, 3) and second[1] == 1
    # too large a change of either index is refused, unless it crosses
    assert clf.step_problem(indexed([0.2, 0.7]), indexed([0.2, 0.77]), 0.1) is not None
    assert clf.step_problem(indexed([0.2, 0.7]), indexed([0.2, 0.74]), 0.1) is None
    assert clf.step_problem(indexed([0.2, 0.1]), indexed([0.2, -0.1]), 0.1) is None  # crosses 0
    # near +1 the allowed change is half the gap, never below the touch distance
    assert clf.step_problem(indexed([0.99]), indexed([0.996]), 0.1) is not None
    assert clf.step_problem(indexed([0.99]), indexed([0.994]), 0.1) is None


def test_locate_on_a_known_function():
    # g(s) = (s - 0.3)^3 + (s - 0.3) has its only root at s = 0.3; located to a bracket of 1e-10
    def g(orbit):
        return (orbit - 0.3) ** 3 + (orbit - 0.3)

    located, s, bracket = arclength.locate(0.0, 1.0, 1.0, g, lambda s: s)
    # ends on a bracket below 1e-10 or on an exact zero of g
    assert s == located and (bracket <= 1e-10 or g(s) == 0.0) and abs(s - 0.3) < 1e-10


def test_step_controller_halves_and_grows():
    tried = []

    def corrector(orbit, tau, ds):
        tried.append(ds)
        if ds > 0.3:
            raise NumericalFailure("too far")
        return types.SimpleNamespace(iterations=2)

    ctrl = arclength.StepController(1.0, corrector)
    new, ds = ctrl.advance(None, None)
    assert tried == [1.0, 0.5, 0.25] and ds == 0.25
    ctrl.accepted(new)
    assert ctrl.ds == 0.375  # grown by 1.5 after an easy correction
    with pytest.raises(arclength.StepUnderflow) as info:
        arclength.StepController(1.0, lambda *a: (_ for _ in ()).throw(NumericalFailure("no"))) \
            .advance(None, None)
    assert info.value.step == 1.0 / 1024 and str(info.value.cause) == "no"


def test_cli_family(tmp_path, capsys):
    csv_path, png_path = tmp_path / "f.csv", tmp_path / "f.png"
    argv = ["family", "--mass-ratio", "0.001", "--family", "long", "--count", "6", "--step", "0.05",
            "--csv", str(csv_path), "--plot", str(png_path), "--json"]
    assert cli.main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["count"] == 6 and out["stop_kind"] == "count"
    # both indices of every member: in-plane and out-of-plane (a planar family in 3-D)
    assert all(math.isfinite(m["in_plane_index"]) and math.isfinite(m["out_of_plane_index"])
               for m in out["members"])
    data = read_csv(csv_path)
    assert np.allclose(data["jacobi_constant"], [m["jacobi_constant"] for m in out["members"]])
    assert "# command: orbits family --mass-ratio 0.001 --family long" in csv_path.read_text()
    assert png_path.stat().st_size > 20000
    for m in out["members"][::2]:
        state = np.array([m[k] for k in ("x", "y", "z", "vx", "vy", "vz")])
        assert relative_closure(state, m["period"], 0.001) < 1e-9


def test_cli_family_bad_input(tmp_path, capsys):
    argv = ["family", "--mass-ratio", "0.05", "--family", "long", "--csv", str(tmp_path / "f.csv")]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Routh" in err
    assert not (tmp_path / "f.csv").exists()
    with pytest.raises(SystemExit) as info:
        cli.main(["family", "--family", "long"])  # --csv is required
    assert info.value.code == 2


@pytest.mark.parametrize("option", ["--csv", "--plot"])
def test_cli_family_bad_output_directory_before_any_work(tmp_path, capsys, monkeypatch, option):
    def no_work(*args, **kwargs):
        raise AssertionError("the continuation ran before the output paths were checked")

    monkeypatch.setattr(continuation, "follow_family", no_work)
    monkeypatch.setattr(continuation, "follow_spatial_family", no_work)
    paths = {"--csv": str(tmp_path / "f.csv"), "--plot": str(tmp_path / "f.png")}
    paths[option] = str(tmp_path / "missing" / os.path.basename(paths[option]))
    argv = ["family", "--family", "long", "--count", "3", "--csv", paths["--csv"],
            "--plot", paths["--plot"]]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and option in err and "does not exist" in err
    assert "Traceback" not in err and os.listdir(tmp_path) == []
