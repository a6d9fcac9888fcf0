"""`orbits family` and `orbits convergence` with --units, and the minimum distances to the
primaries of family members (planar and spatial).

Expected numbers are computed here: the Earth-Moon scales from the Moon's mean distance
384400 km and Kepler's third law with the DE440 GM of the Earth-Moon system (Park et al. 2021,
GM_Earth + GM_Moon = 398600.435507 + 4902.800118 = 403503.235625 km^3/s^2), the day 86400 s;
distances from the scipy integration of the hand-written field (tests/reference) minimised
here, and the closed form of the equilateral point L4 (distance 1 from both primaries).
"""

import csv
import io
import json
import math
from contextlib import redirect_stdout

import numpy as np
import pytest
from reference import cr3bp as reference
from scipy.optimize import minimize_scalar

from orbits.cli import main
from orbits.continuation.family import orbit_geometry
from cli_helpers import exit_code

MU = 0.012150585609624                              # JPL periodic-orbit catalogue, Earth-Moon
L_KM = 384400.0                                     # Moon mean distance (km)
GM_EM = 403503.235625                               # DE440 GM Earth + Moon (km^3/s^2)
T_S = math.sqrt(L_KM ** 3 / GM_EM)                  # Kepler: 1 / mean motion (s)
DAY_S = 86400.0
XYZ = ("x", "y", "z", "vx", "vy", "vz")


def state_of(member, suffix=""):
    """The state (x, y, z, vx, vy, vz) of a member's JSON (``suffix`` '_nd': nondimensional)."""
    return np.array([member[k + suffix] for k in XYZ])


def table(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def header(path):
    with open(path) as fh:
        return [line for line in fh if line.startswith("#")]


def run_json(argv, capsys):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def min_distances(state, period, mu, samples=801):
    """Minimum distance to (-mu, 0[, 0]) and (1 - mu, 0[, 0]) along one period: the sample
    minimum of a scipy integration, then a bounded minimisation of the distance over the two
    neighbouring sample intervals (each evaluation integrated from the sample before)."""
    times = np.linspace(0.0, period, samples)
    traj = reference.flow(state, period, mu, times=times)
    n = len(state) // 2
    out = []
    for xc in (-mu, 1.0 - mu):
        centre = np.zeros(n)
        centre[0] = xc
        d = np.linalg.norm(traj[:, :n] - centre, axis=1)
        k = int(np.argmin(d))
        lo, hi = max(k - 1, 0), min(k + 1, samples - 1)

        def dist(t, lo=lo, centre=centre):
            s = traj[lo] if t <= times[lo] else reference.flow(traj[lo], t - times[lo], mu)
            return float(np.linalg.norm(s[:n] - centre))

        res = minimize_scalar(dist, bounds=(times[lo], times[hi]), method="bounded",
                              options={"xatol": 1e-10})
        out.append(min(res.fun, d[k]))
    return out


# --------------------------------------------------------------------------------------------
# the distances themselves
# --------------------------------------------------------------------------------------------
def test_distances_at_l4_are_the_equilateral_side():
    """At the equilibrium L4 (an orbit of any period) both primaries are at distance 1 (the
    equilateral triangle) and the distance from L4 is 0."""
    z, far, d1, d2 = orbit_geometry(reference.l4(MU, spatial=True), 2 * math.pi, MU)
    assert z == pytest.approx(0.0, abs=1e-12) and far == pytest.approx(0.0, abs=1e-12)
    assert (d1, d2) == pytest.approx((1.0, 1.0), abs=1e-12)


# --------------------------------------------------------------------------------------------
# orbits family, a planar family (continued in 3-D with z = 0)
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def planar_km(tmp_path_factory):
    """A short-period family in km-s (seed amplitude 3844 km = 0.01 L) and the same family in
    nondimensional units."""
    tmp = tmp_path_factory.mktemp("family_units")
    out = {}
    for units, amplitude in (("km-s", "3844"), ("nd", "0.01")):
        path = tmp / f"{units}.csv"
        argv = ["family", "--system", "earth-moon", "--family", "short", "--count", "3",
                "--seed-amplitude", amplitude, "--units", units, "--csv", str(path), "--json"]
        buf = io.StringIO()
        with redirect_stdout(buf):
            assert main(argv) == 0
        out[units] = (json.loads(buf.getvalue()), path)
    return out


def test_family_km_s_members_converted_by_hand(planar_km):
    payload, _ = planar_km["km-s"]
    assert payload["units"]["length"] == "km" and payload["units"]["time"] == "s"
    assert payload["units"]["length_km"] == L_KM
    assert payload["units"]["time_s"] == pytest.approx(T_S, rel=1e-15)
    assert payload["seed_amplitude"] == 3844.0
    assert payload["seed_amplitude_nd"] == pytest.approx(0.01, rel=1e-15)
    assert len(payload["members"]) == 3
    for m in payload["members"]:
        nd, dim = state_of(m, "_nd"), state_of(m)
        assert np.allclose(dim[:3], nd[:3] * L_KM, rtol=1e-15, atol=0)
        assert np.allclose(dim[3:], nd[3:] * L_KM / T_S, rtol=1e-14, atol=0)
        assert m["period"] == pytest.approx(m["period_nd"] * T_S, rel=1e-14)
        for key in ("max_distance", "min_distance_primary", "min_distance_secondary"):
            assert m[key] == pytest.approx(m[f"{key}_nd"] * L_KM, rel=1e-15)
        # near L4 the short-period family has the period 2 pi / w_short of the linearisation
        w_short = reference.l4_frequencies(MU)[1]
        assert m["period"] / DAY_S == pytest.approx(2 * math.pi / w_short * T_S / DAY_S,
                                                    rel=1e-3)


def test_family_seed_amplitude_read_in_km(planar_km):
    """3844 km is the nondimensional 0.01: the same members (states, periods) come out."""
    km, _ = planar_km["km-s"]
    nd, _ = planar_km["nd"]
    for a, b in zip(km["members"], nd["members"]):
        assert np.allclose(state_of(a, "_nd"), state_of(b), rtol=1e-10, atol=1e-12)
        assert a["period_nd"] == pytest.approx(b["period"], rel=1e-10)
    assert nd["units"]["units"] == "nd"
    assert all(m["period"] == m["period_nd"] for m in nd["members"])


def test_family_csv_stays_nondimensional_and_says_so(planar_km):
    payload, path = planar_km["km-s"]
    lines = header(path)
    assert any("units: nondimensional" in line and "384400.0 km" in line for line in lines)
    assert any("--seed-amplitude 0.01" in line for line in lines if "command:" in line)
    rows = table(path)
    assert list(rows[0])[-2:] == ["min_distance_primary", "min_distance_secondary"]
    for row, m in zip(rows, payload["members"]):
        assert float(row["period"]) == m["period_nd"]
        assert float(row["max_distance"]) == m["max_distance_nd"]
        assert float(row["min_distance_primary"]) == m["min_distance_primary_nd"]
        assert float(row["min_distance_secondary"]) == m["min_distance_secondary_nd"]
    _, nd_path = planar_km["nd"]
    assert not any("units:" in line for line in header(nd_path))


def test_family_min_distances_against_scipy(planar_km):
    payload, _ = planar_km["km-s"]
    for m in payload["members"]:
        d1, d2 = min_distances(state_of(m, "_nd"), m["period_nd"], MU)
        assert m["min_distance_primary_nd"] == pytest.approx(d1, abs=1e-10)
        assert m["min_distance_secondary_nd"] == pytest.approx(d2, abs=1e-10)
        # an orbit about L4 passes inside the unit distance of L4 from each body
        assert d1 < 1.0 and d2 < 1.0
        assert m["min_distance_primary"] == pytest.approx(d1 * L_KM, abs=1e-10 * L_KM)


def test_family_max_distance_read_in_km(tmp_path, capsys):
    """--max-distance 5000 km = 0.0130073 L: the family stops at the first member past it."""
    payload = run_json(["family", "--system", "earth-moon", "--family", "short", "--count",
                        "10", "--units", "km-s", "--max-distance", "5000", "--csv",
                        str(tmp_path / "f.csv"), "--json"], capsys)
    assert payload["stop_kind"] == "max_distance"
    far = [m["max_distance_nd"] for m in payload["members"]]
    assert far[-1] >= 5000.0 / L_KM > far[-2]
    assert payload["members"][-1]["max_distance"] == pytest.approx(far[-1] * L_KM, rel=1e-15)


# --------------------------------------------------------------------------------------------
# orbits family, spatial
# --------------------------------------------------------------------------------------------
def test_vertical_family_km_day(tmp_path, capsys):
    path = tmp_path / "v.csv"
    payload = run_json(["family", "--system", "earth-moon", "--family", "vertical", "--count",
                        "3", "--units", "km-day", "--csv", str(path), "--json"], capsys)
    assert payload["units"]["velocity"] == "km/day"
    # the default seed amplitude is nondimensional whatever --units (0.01 km would be no orbit)
    assert payload["seed_amplitude_nd"] == 0.01
    assert payload["seed_amplitude"] == pytest.approx(0.01 * L_KM, rel=1e-15)
    rows = table(path)
    assert list(rows[0])[-2:] == ["min_distance_primary", "min_distance_secondary"]
    assert any("units: nondimensional" in line for line in header(path))
    for row, m in zip(rows, payload["members"]):
        state = np.array([float(row[k]) for k in ("x", "y", "z", "vx", "vy", "vz")])
        period = float(row["period"])
        assert m["x_nd"] == state[0] and m["period_nd"] == period
        assert m["z"] == pytest.approx(state[2] * L_KM, rel=1e-15)
        assert m["vz"] == pytest.approx(state[5] * L_KM / T_S * DAY_S, rel=1e-14)
        assert m["period"] == pytest.approx(period * T_S / DAY_S, rel=1e-14)
        assert m["z_amplitude"] == pytest.approx(float(row["z_amplitude"]) * L_KM, rel=1e-15)
        d1, d2 = min_distances(state, period, MU)
        assert float(row["min_distance_primary"]) == pytest.approx(d1, abs=1e-10)
        assert float(row["min_distance_secondary"]) == pytest.approx(d2, abs=1e-10)
        assert m["min_distance_secondary"] == pytest.approx(d2 * L_KM, abs=1e-10 * L_KM)


# --------------------------------------------------------------------------------------------
# orbits convergence
# --------------------------------------------------------------------------------------------
def test_convergence_amplitudes_in_km_and_outputs_in_days(tmp_path, capsys):
    path, nd_path = tmp_path / "c.csv", tmp_path / "nd.csv"
    payload = run_json(["convergence", "--system", "earth-moon", "--family", "long",
                        "--orders", "3", "--amplitudes", "3844", "--units", "km-day",
                        "--quiet", "--csv", str(path), "--json"], capsys)
    nd = run_json(["convergence", "--system", "earth-moon", "--family", "long", "--orders",
                   "3", "--amplitudes", "0.01", "--quiet", "--csv", str(nd_path), "--json"],
                  capsys)
    row, ref = payload["rows"][0], nd["rows"][0]
    assert payload["units"]["time"] == "day"
    assert row["amplitude"] == 3844.0 and row["amplitude_nd"] == pytest.approx(0.01, rel=1e-15)
    assert row["period_nd"] == pytest.approx(ref["period"], rel=1e-12)
    assert row["period"] == pytest.approx(ref["period"] * T_S / DAY_S, rel=1e-12)
    assert row["frequency"] == pytest.approx(ref["frequency"] / T_S * DAY_S, rel=1e-12)
    assert row["radius_of_convergence"] == pytest.approx(ref["radius_of_convergence"] * L_KM,
                                                         rel=1e-12)
    assert row["closure_error"] == pytest.approx(ref["closure_error"], rel=1e-6)
    # the CSV is the nondimensional table, its header saying so
    csv_row = table(path)[0]
    assert float(csv_row["amplitude"]) == pytest.approx(0.01, rel=1e-15)
    assert float(csv_row["period"]) == row["period_nd"]
    assert any("units=nd" in line and "length_unit_km=384400.0" in line
               for line in header(path))


# --------------------------------------------------------------------------------------------
# refusals
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("argv, words", [
    (["family", "--mass-ratio", "0.0121", "--family", "short", "--units", "km-s"],
     "--units km-s needs a catalogue --system"),
    (["convergence", "--mass-ratio", "0.0121", "--family", "long", "--orders", "3",
      "--amplitudes", "0.01", "--units", "au-day"], "--units au-day needs a catalogue --system"),
    (["family", "--system", "earth-moon", "--family", "short", "--units", "km"],
     "a length unit alone"),
    (["convergence", "--system", "pluto-charon", "--family", "long", "--orders", "3",
      "--amplitudes", "100", "--units", "km-s"], "Routh"),
])
def test_bad_units_one_line_exit_2(argv, words, tmp_path, capsys):
    assert exit_code([*argv, "--csv", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err.strip()
    assert words in err and len(err.splitlines()) == 1
    assert not (tmp_path / "x.csv").exists()
