"""Physical units, catalogue systems, output frames, trajectory export and collision checks on
the command line (orbits systems / l4 / propagate / correct).

Every expected number is computed here by hand from published constants typed in this file
(DE440 GMs of Park et al. 2021, the Moon's mean distance 384400 km, Jupiter's a = 5.20288700 au
of Standish's Table 1, the IAU au, the Julian year), from closed forms (Kepler's third law, the
L4 linearisation, Routh's value) or from an integration written here with scipy; rotations to
the inertial frames are written out here, not taken from orbits.model.frames.
"""

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from orbits.cli import main

AU_KM = 149597870.7
YEAR_S = 365.25 * 86400.0
MU_EM = 0.012150585609624                          # JPL periodic-orbit catalogue
L_EM = 384400.0                                     # Moon mean distance (km)
T_EM = math.sqrt(L_EM ** 3 / (398600.435507 + 4902.800118))   # DE440 GM Earth + Moon
V_EM = L_EM / T_EM
R_EARTH, R_MOON = 6378.1366, 1737.4                 # IAU 2015 radii (km)
GM_SUN, GM_JUPITER_SYSTEM = 132712440041.279419, 126712764.1
MU_SJ = GM_JUPITER_SYSTEM / (GM_SUN + GM_JUPITER_SYSTEM)
L_SJ = 5.20288700 * AU_KM
T_SJ = math.sqrt(L_SJ ** 3 / (GM_SUN + GM_JUPITER_SYSTEM))
ROUTH = (1.0 - math.sqrt(23.0 / 27.0)) / 2.0


def cli(capsys, *argv):
    """(exit status, parsed JSON or text, stderr)."""
    try:
        code = main(list(argv))
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    if "--json" in argv and code == 0:
        out = json.loads(out)
    return code, out, err


def nums(values):
    """Command-line text of numbers (round-trip exact)."""
    return [repr(float(v)) for v in values]


def l4_long_frequency(mu):
    """Long-period frequency of the L4 linearisation: w^2 = (1 - sqrt(1 - 27 mu (1-mu))) / 2."""
    return math.sqrt((1.0 - math.sqrt(1.0 - 27.0 * mu * (1.0 - mu))) / 2.0)


def rotate(states, times, theta0, centre_x=0.0):
    """Synodic states (m, 4) to non-rotating axes, written out: r_in = R(th)(r - c),
    v_in = R(th)(v + z x (r - c)), th = theta0 + t."""
    out = []
    for (x, y, vx, vy), t in zip(np.atleast_2d(states), np.atleast_1d(times)):
        th = theta0 + t
        c, s = math.cos(th), math.sin(th)
        x = x - centre_x
        wx, wy = vx - y, vy + x
        out.append([c * x - s * y, s * x + c * y, c * wx - s * wy, s * wx + c * wy])
    return np.array(out)


def synodic_field(t, s, mu):
    x, y, vx, vy = s
    r1, r2 = math.hypot(x + mu, y), math.hypot(x - 1 + mu, y)
    ax = 2 * vy + x - (1 - mu) * (x + mu) / r1 ** 3 - mu * (x - 1 + mu) / r2 ** 3
    ay = -2 * vx + y - (1 - mu) * y / r1 ** 3 - mu * y / r2 ** 3
    return [vx, vy, ax, ay]


# --------------------------------------------------------------------------------------------
# orbits systems
# --------------------------------------------------------------------------------------------
def test_systems_table_and_json(capsys):
    code, out, _ = cli(capsys, "systems", "--json")
    assert code == 0
    rows = {s["name"]: s for s in out["systems"]}
    assert set(rows) >= {"earth-moon", "sun-earth", "sun-mars", "sun-jupiter", "saturn-titan",
                         "jupiter-europa", "mars-phobos", "pluto-charon"}
    em, sj = rows["earth-moon"], rows["sun-jupiter"]
    assert em["length_km"] == L_EM and em["mass_ratio"] == MU_EM
    assert em["time_s"] == pytest.approx(T_EM, rel=1e-15)
    assert em["time_days"] == pytest.approx(T_EM / 86400, rel=1e-15)
    assert em["radius_secondary_km"] == R_MOON
    assert sj["mass_ratio"] == pytest.approx(MU_SJ, rel=1e-15)
    assert sj["length_km"] == pytest.approx(L_SJ, rel=1e-15)
    # a turn of the synodic frame is Jupiter's sidereal period, 4332.589 d (NASA fact sheet)
    assert sj["synodic_period_days"] == pytest.approx(4332.589, rel=1e-4)
    assert out["routh_mass_ratio"] == pytest.approx(ROUTH, rel=1e-15)
    assert [n for n, s in rows.items() if not s["l4_capable"]] == ["pluto-charon"]
    for s in rows.values():  # every value named by a source
        assert {"mass_ratio", "length_km", "gm_primary", "gm_secondary", "radius_primary_km",
                "radius_secondary_km", "time_s"} <= set(s["sources"])
    code, text, _ = cli(capsys, "systems")
    assert code == 0 and "jupiter-europa" in text and "unstable" in text and "{" not in text


# --------------------------------------------------------------------------------------------
# l4
# --------------------------------------------------------------------------------------------
L4_ARGS = ("l4", "--system", "earth-moon", "--order", "3", "--rtol", "1e-11", "--atol",
           "1e-11")


def test_l4_km_s_is_the_nd_orbit_scaled(capsys):
    _, nd, _ = cli(capsys, *L4_ARGS, "--amplitude", "0.01", "--json")
    # the amplitude given as a length in --units: 0.01 L = 3844 km
    _, km, _ = cli(capsys, *L4_ARGS, "--amplitude", repr(0.01 * L_EM), "--units", "km-s",
                   "--json")
    assert km["amplitude_nd"] == pytest.approx(0.01, rel=1e-15)
    np.testing.assert_allclose(km["state_nd"], nd["state"], rtol=1e-14, atol=1e-16)
    hand = np.array(nd["state"]) * [L_EM, L_EM, V_EM, V_EM]
    np.testing.assert_allclose(km["state"], hand, rtol=1e-14, atol=1e-12)
    assert km["period"] == pytest.approx(nd["period"] * T_EM, rel=1e-14)
    assert km["frequency"] == pytest.approx(nd["frequency"] / T_EM, rel=1e-14)
    assert km["jacobi_constant"] == pytest.approx(nd["jacobi_constant"], rel=1e-15)
    assert km["units"]["length"] == "km" and km["units"]["velocity"] == "km/s"
    assert km["units"]["time"] == "s" and km["units"]["length_km"] == L_EM
    assert nd["units"]["length"] == "nd" and nd["state_nd"] == nd["state"]
    # km-day: velocities in km/day, period in days
    _, kd, _ = cli(capsys, *L4_ARGS, "--amplitude", repr(0.01 * L_EM), "--units", "km-day",
                   "--json")
    assert kd["period"] == pytest.approx(nd["period"] * T_EM / 86400, rel=1e-14)
    assert kd["state"][3] == pytest.approx(nd["state"][3] * V_EM * 86400, rel=1e-13)


def test_sun_jupiter_trojan_period_in_years(capsys):
    # the documented target (at order 5 instead of 15 to stay fast: at eps ~ 2e-7 the
    # amplitude correction of the frequency, O(eps^2), is far below the digits compared)
    code, out, _ = cli(capsys, "l4", "--system", "sun-jupiter", "--family", "long", "--order",
                       "5", "--amplitude", "1e-6", "--units", "au-yr", "--json")
    assert code == 0
    assert out["amplitude_nd"] == pytest.approx(1e-6 * AU_KM / L_SJ, rel=1e-15)
    hand = 2 * math.pi / l4_long_frequency(MU_SJ) * T_SJ / YEAR_S
    assert out["period"] == pytest.approx(hand, rel=1e-9)
    assert out["period"] == pytest.approx(out["period_nd"] * T_SJ / YEAR_S, rel=1e-14)
    assert 140 < out["period"] < 160           # the observed Trojans librate in about 150 yr
    assert out["units"]["time"] == "yr" and out["units"]["length"] == "au"
    # state in au: L4 is 5.2 au from both the Sun and Jupiter
    x, y = out["state"][:2]
    assert math.hypot(x + MU_SJ * L_SJ / AU_KM, y) == pytest.approx(5.20288700, rel=1e-6)


def test_l4_frame_and_units_of_state_and_trajectory(capsys, tmp_path):
    path = tmp_path / "traj.csv"
    _, nd, _ = cli(capsys, *L4_ARGS, "--amplitude", "0.01", "--samples", "16", "--json")
    code, out, _ = cli(capsys, *L4_ARGS, "--amplitude", repr(0.01 * L_EM), "--units", "km-s",
                       "--frame", "secondary", "--epoch-angle", "0.4", "--samples", "16",
                       "--csv", str(path), "--json")
    assert code == 0 and out["frame"] == "secondary" and out["epoch_angle"] == 0.4
    scale = np.array([L_EM, L_EM, V_EM, V_EM])
    hand0 = rotate(nd["state"], 0.0, 0.4, centre_x=1 - MU_EM)[0] * scale
    np.testing.assert_allclose(out["state"], hand0, rtol=1e-13, atol=1e-9)
    # trajectory: times = phase / frequency, then the hand rotation about the Moon
    times_nd = np.array(nd["phases"]) / nd["frequency"]
    np.testing.assert_allclose(out["times"], times_nd * T_EM, rtol=1e-13)
    hand = rotate(nd["trajectory"], times_nd, 0.4, centre_x=1 - MU_EM) * scale
    np.testing.assert_allclose(out["trajectory"], hand, rtol=1e-12, atol=1e-8)
    # closest approach to each primary, in km, against the samples' own distances
    traj = np.array(nd["trajectory"])
    for which, cx in (("primary", -MU_EM), ("secondary", 1 - MU_EM)):
        sampled = np.hypot(traj[:, 0] - cx, traj[:, 1]).min()
        ca = out["closest_approach"][which]
        assert ca["distance"] == pytest.approx(ca["distance_nd"] * L_EM, rel=1e-15)
        assert sampled - 1e-3 < ca["distance_nd"] <= sampled      # refined between samples
    assert out["closest_approach"]["secondary"]["body"] == "Moon"
    # the CSV: provenance header, columns, the JSON's numbers
    text = path.read_text()
    header = [line for line in text.splitlines() if line.startswith("#")]
    assert any(line.startswith("# command: orbits l4") for line in header)
    assert any("frame: inertial (non-rotating, centred on the Moon)" in line for line in header)
    assert any("units: km-s (length km, time s, velocity km/s)" in line for line in header)
    rows = [line for line in text.splitlines() if not line.startswith("#")]
    assert rows[0] == "t,x,y,vx,vy" and len(rows) == 17
    table = np.array([[float(v) for v in row.split(",")] for row in rows[1:]])
    np.testing.assert_array_equal(table[:, 0], out["times"])
    np.testing.assert_array_equal(table[:, 1:], out["trajectory"])


# --------------------------------------------------------------------------------------------
# propagate
# --------------------------------------------------------------------------------------------
STATE = [0.49, 0.86, 0.01, -0.02]


def test_propagate_km_s_round_trip_and_inertial(capsys, tmp_path):
    _, nd, _ = cli(capsys, "propagate", "--state", *nums(STATE), "--time", "3",
                   "--samples", "5", "--stm", "--json")
    km_state = np.array(STATE) * [L_EM, L_EM, V_EM, V_EM]
    path = tmp_path / "p.csv"
    code, out, _ = cli(capsys, "propagate", "--system", "earth-moon", "--units", "km-s",
                       "--state", *nums(km_state), "--time", repr(3 * T_EM),
                       "--samples", "5", "--stm", "--frame", "inertial", "--epoch-angle",
                       "-1.1", "--csv", str(path), "--json")
    assert code == 0
    assert out["time_nd"] == pytest.approx(3.0, rel=1e-15)
    np.testing.assert_allclose(out["initial_state_nd"], STATE, rtol=1e-15)
    np.testing.assert_allclose(out["state_nd"], nd["state"], rtol=1e-12)   # same orbit
    scale = np.array([L_EM, L_EM, V_EM, V_EM])
    hand = rotate(nd["state"], 3.0, -1.1)[0] * scale
    np.testing.assert_allclose(out["state"], hand, rtol=1e-11)
    hand = rotate(nd["trajectory"], nd["times"], -1.1) * scale
    np.testing.assert_allclose(out["trajectory"], hand, rtol=1e-11, atol=1e-7)
    np.testing.assert_allclose(out["times"], np.linspace(0, 3 * T_EM, 5), rtol=1e-15)
    # STM: M(t) Phi M(0)^-1 with M = [[R, 0], [R W, R]], then D Phi D^-1 in km, km/s
    def m(th):
        c, s = math.cos(th), math.sin(th)
        r = np.array([[c, -s], [s, c]])
        return np.block([[r, np.zeros((2, 2))], [r @ np.array([[0, -1], [1, 0]]), r]])
    phi = m(3.0 - 1.1) @ np.array(nd["stm"]) @ np.linalg.inv(m(-1.1))
    phi = np.diag(scale) @ phi @ np.diag(1 / scale)
    np.testing.assert_allclose(out["stm"], phi, rtol=1e-9, atol=1e-9 * np.abs(phi).max())
    assert out["stm"][0][2] == pytest.approx(phi[0, 2], rel=1e-9)   # carries seconds
    rows = [line.split(",") for line in path.read_text().splitlines() if line[0] != "#"]
    assert rows[0] == ["t", "x", "y", "vx", "vy"]
    np.testing.assert_array_equal(np.array(rows[1:], float)[:, 1:], out["trajectory"])


def inertial_field(t, s, mu, theta0):
    """Barycentric inertial frame: the primaries move on circles at angle theta0 + t."""
    x, y, vx, vy = s
    c, sn = math.cos(theta0 + t), math.sin(theta0 + t)
    d1 = (x + mu * c, y + mu * sn)
    d2 = (x - (1 - mu) * c, y - (1 - mu) * sn)
    r1, r2 = math.hypot(*d1), math.hypot(*d2)
    return [vx, vy, -(1 - mu) * d1[0] / r1 ** 3 - mu * d2[0] / r2 ** 3,
            -(1 - mu) * d1[1] / r1 ** 3 - mu * d2[1] / r2 ** 3]


def test_propagate_inertial_output_obeys_the_inertial_equations(capsys):
    # the primary-centred output, plus the primary's own circular motion, is a solution of the
    # barycentric inertial equations integrated here
    theta0, times = 0.6, np.linspace(0.0, 4.0, 9)
    code, out, _ = cli(capsys, "propagate", "--state", *nums(STATE), "--time", "4",
                       "--samples", "9", "--frame", "primary", "--epoch-angle", "0.6",
                       "--json")
    assert code == 0
    th = theta0 + times
    primary = -MU_EM * np.column_stack([np.cos(th), np.sin(th), -np.sin(th), np.cos(th)])
    bary = np.array(out["trajectory"]) + primary
    sol = solve_ivp(inertial_field, (0.0, 4.0), bary[0], method="DOP853", rtol=1e-12,
                    atol=1e-12, args=(MU_EM, theta0), t_eval=times)
    np.testing.assert_allclose(bary, sol.y.T, rtol=0, atol=1e-9)
    # and at t = 0 the barycentric inertial state is the synodic one rotated by theta0
    np.testing.assert_allclose(bary[0], rotate(STATE, 0.0, theta0)[0], rtol=1e-15, atol=1e-16)


@pytest.mark.parametrize("units, factor", [
    ("au-day", (AU_KM, 86400.0)), ("au-yr", (AU_KM, YEAR_S)), ("km-day", (1.0, 86400.0))])
def test_propagate_units_by_hand(capsys, units, factor):
    km_per, s_per = factor
    _, nd, _ = cli(capsys, "propagate", "--state", *nums(STATE), "--time", "1", "--json")
    length, time = L_EM / km_per, T_EM / s_per
    given = np.array(STATE) * [length, length, length / time, length / time]
    code, out, _ = cli(capsys, "propagate", "--units", units, "--state", *nums(given),
                       "--time", repr(time), "--json")
    assert code == 0
    np.testing.assert_allclose(out["state_nd"], nd["state"], rtol=1e-12)
    np.testing.assert_allclose(out["state"], np.array(nd["state"])
                               * [length, length, length / time, length / time], rtol=1e-12)
    assert out["time"] == pytest.approx(time, rel=1e-15)


def lunar_flyby(offset):
    """Start below the Moon moving up; the pass distance grows with ``offset``."""
    return [1 - MU_EM + offset, -0.1, 0.0, 1.0]


def minimum_moon_distance(state):
    sol = solve_ivp(synodic_field, (0, 0.2), state, method="DOP853", rtol=1e-13, atol=1e-13,
                    args=(MU_EM,), dense_output=True)
    t = np.linspace(0.07, 0.11, 40001)
    x, y = sol.sol(t)[:2]
    return np.hypot(x - 1 + MU_EM, y).min()


def test_collision_physical_radii(capsys):
    # passes the Moon at 0.0076 L = 2913 km: outside the Moon (1737 km), inside the Earth's
    # radius (6378 km), the integrator's first guard; no impact
    state = lunar_flyby(0.005)
    code, out, _ = cli(capsys, "propagate", "--state", *nums(state), "--time", "0.2",
                       "--collision-radius", "physical", "--json")
    assert code == 0
    moon = out["collision_radius"]["secondary"]
    assert moon == pytest.approx(R_MOON / L_EM, rel=1e-15)
    assert out["collision_radius"]["primary"] == pytest.approx(R_EARTH / L_EM, rel=1e-15)
    ref = minimum_moon_distance(state)
    assert out["closest_approach"]["secondary"]["distance_nd"] == pytest.approx(ref, rel=1e-7)
    # the --samples output is the same with the collision check's extra dense samples
    argv = ("propagate", "--state", *nums(state), "--time", "0.2", "--samples", "7", "--json")
    _, plain, _ = cli(capsys, *argv)
    _, checked, _ = cli(capsys, *argv, "--collision-radius", "physical")
    assert checked["times"] == plain["times"] and checked["trajectory"] == plain["trajectory"]
    # passes at 0.00442 L = 1698 km: inside the Moon
    code, _, err = cli(capsys, "propagate", "--state", *nums(lunar_flyby(0.001)),
                       "--time", "0.2", "--collision-radius", "physical", "--json")
    assert minimum_moon_distance(lunar_flyby(0.001)) < R_MOON / L_EM
    assert code == 1 and "impact on the Moon" in err and err.count("\n") == 1


def test_collision_radius_in_km(capsys):
    state = lunar_flyby(0.005)
    d_km = float(minimum_moon_distance(state) * L_EM)                # 2912.9 km
    km_state = np.array(state) * [L_EM, L_EM, V_EM, V_EM]
    argv = ("propagate", "--units", "km-s", "--state", *nums(km_state), "--time",
            repr(0.2 * T_EM), "--json", "--collision-radius")
    code, out, _ = cli(capsys, *argv, repr(d_km - 20))
    assert code == 0
    assert out["closest_approach"]["secondary"]["distance"] == pytest.approx(d_km, rel=1e-7)
    code, _, err = cli(capsys, *argv, repr(d_km + 20))
    assert code == 1 and "impact on the Moon" in err and " km" in err


# --------------------------------------------------------------------------------------------
# correct
# --------------------------------------------------------------------------------------------
def test_correct_in_km_s_is_the_nd_orbit(capsys):
    w = l4_long_frequency(MU_EM)
    _, guess, _ = cli(capsys, *L4_ARGS, "--amplitude", "0.01", "--json")
    argv = ("correct", "--tol", "1e-10", "--json")
    _, nd, _ = cli(capsys, *argv, "--state", *nums(guess["state"]), "--period",
                   repr(guess["period"]))
    km_state = np.array(guess["state"]) * [L_EM, L_EM, V_EM, V_EM]
    code, km, _ = cli(capsys, *argv, "--units", "km-s", "--state", *nums(km_state),
                      "--period", repr(guess["period"] * T_EM))
    assert code == 0
    np.testing.assert_allclose(km["state_nd"], nd["state"], rtol=1e-10)
    assert km["period_nd"] == pytest.approx(nd["period"], rel=1e-10)
    assert km["period"] == pytest.approx(nd["period"] * T_EM, rel=1e-10)
    assert km["period"] == pytest.approx(2 * math.pi / w * T_EM, rel=1e-3)  # near linear
    np.testing.assert_allclose(km["state"], np.array(nd["state"])
                               * [L_EM, L_EM, V_EM, V_EM], rtol=1e-10)
    # monodromy D M D^-1: the position-from-velocity block carries seconds
    assert km["monodromy"][0][2] == pytest.approx(nd["monodromy"][0][2] * T_EM, rel=1e-6)


# --------------------------------------------------------------------------------------------
# bad input: one line, exit 2
# --------------------------------------------------------------------------------------------
PROP = ("propagate", "--state", "0.49", "0.86", "0", "0", "--time", "1")


@pytest.mark.parametrize("argv, match", [
    ((*PROP, "--units", "parsec"), "--units"),
    ((*PROP, "--units", "km"), "length unit"),
    ((*PROP, "--units", "km/s"), "velocity unit"),
    ((*PROP, "--system", "sun-pluto"), "--system"),
    ((*PROP, "--mass-ratio", "0.01", "--units", "km-s"), "no characteristic length"),
    ((*PROP, "--mass-ratio", "0.01", "--collision-radius", "physical"), "--system"),
    ((*PROP, "--collision-radius", "-1"), "--collision-radius"),
    ((*PROP, "--collision-radius", "big"), "--collision-radius"),
    ((*PROP, "--epoch-angle", "1"), "--frame"),
    ((*PROP, "--frame", "galactic"), "--frame"),
    ((*PROP, "--csv", "t.csv"), "--samples"),
    ((*PROP, "--samples", "3", "--csv", "/no/such/dir/t.csv"), "--csv"),
    (("l4", "--system", "pluto-charon"), "0.10877"),
    (("l4", "--units", "km-s", "--amplitude", "1e-4"), "--amplitude"),
    (("l4", "--mass-ratio", "0.001", "--units", "au-yr"), "--system"),
    (("correct", "--state", "0.49", "0.86", "0", "0", "--period", "6", "--units", "yr"),
     "time unit"),
])
def test_bad_input_one_line_exit_2(capsys, argv, match):
    code, out, err = cli(capsys, *argv, "--json")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert match in err and "Traceback" not in err


@pytest.mark.parametrize("command, extra", [
    ("l4", ()), ("family", ("--family", "long", "--csv", "f.csv")),
    ("convergence", ("--family", "long", "--orders", "3", "--amplitudes", "0.01", "--csv",
                     "c.csv"))])
def test_pluto_charon_refused_for_l4_work(capsys, tmp_path, monkeypatch, command, extra):
    monkeypatch.chdir(tmp_path)
    code, _, err = cli(capsys, command, "--system", "pluto-charon", *extra)
    assert code == 2 and err.count("\n") == 1
    mu = 106.1744232879427 / (869.9633756209835 + 106.1744232879427)   # GMs of PLU058
    assert "pluto-charon" in err and f"mass ratio {mu:.6g}" in err
    assert f"Routh's value {ROUTH:.7f}" in err
    assert not list(tmp_path.iterdir())
