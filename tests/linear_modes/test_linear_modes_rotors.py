"""Rotating point mass and 4-DOF rotor: substitution against closed forms and the companion
eigenproblem; Campbell diagram and critical speeds."""

import mpmath
import numpy as np
import pytest

from linear_modes import campbell, rotors
from orbits.plumbing.errors import InputError

ROTOR = dict(mass=10.0, jt=0.8, jp=0.3, d11=1e5, d12=2e3, d22=5e3)     # long rotor
DISC = dict(mass=10.0, jt=0.5, jp=0.8, d11=1e5, d12=-3e3, d22=5e3)     # disc-like, Jp > Jt


@pytest.mark.parametrize("speed", [0.0, 0.5, 1.999, 2.0, 3.0, 40.0])
def test_rotating_mass_closed_form(speed):
    m, k = 2.0, 8.0
    for res in (rotors.rotating_mass(m, k, speed), rotors.rotating_mass_eigen(m, k, speed)):
        assert res.forward[0] == pytest.approx(np.sqrt(k / m) - speed, abs=1e-12)
        assert res.backward[0] == pytest.approx(np.sqrt(k / m) + speed, abs=1e-12)


def test_rotating_mass_matrices_are_eq32_corrected():
    m, g, k = rotors.rotating_mass_matrices(2.0, 8.0, 0.5)
    # the forward circle x = cos t', y = sin t' (y = -i x) at omega = sqrt(k/m) - Omega
    w = 1.5
    v = np.array([1.0, -1j])
    assert np.max(np.abs((k + 1j * w * g - w * w * m) @ v)) < 1e-14
    assert g[0, 1] == -2 * 2.0 * 0.5 and k[0, 0] == 8.0 - 2.0 * 0.25


@pytest.mark.parametrize("params", [ROTOR, DISC])
@pytest.mark.parametrize("speed", [0.0, 30.0, 100.0, 1000.0])
def test_rotor_substitution_equals_eigenproblem(params, speed):
    sub = rotors.rotor(speed, **params)
    eig = rotors.rotor_eigen(speed, **params)
    np.testing.assert_allclose(sub.forward, eig.forward, rtol=1e-12)
    np.testing.assert_allclose(sub.backward, eig.backward, rtol=1e-12)


def hand_companion_whirl(speed, mass, jt, jp, d11, d12, d22):
    """Eq. (34), corrected, written out here, in coordinates (X, Y, phi_y, phi_x):

        m X''  + D11 X + D12 phi_y = 0               (force on the disc, tilt phi_y couples X)
        m Y''  + D11 Y - D12 phi_x = 0               (phi_x tilts the other way: -D12)
        J_t phi_y'' - Omega J_p phi_x' + D12 X + D22 phi_y = 0
        J_t phi_x'' + Omega J_p phi_y' - D12 Y + D22 phi_x = 0

    (the paper prints J_p alone on the gyroscopic terms; the moment is Omega J_p times the
    tilt rate).  First-order form z' = A z, z = (q, q'); eigenvalues i omega, an eigenvector
    is forward when |X + i Y| > |X - i Y| (Y = -i X).  Only for speeds where the eigenvalues
    are distinct."""
    minv = np.diag([1 / mass, 1 / mass, 1 / jt, 1 / jt])
    stiff = np.array([[d11, 0, d12, 0], [0, d11, 0, -d12], [d12, 0, d22, 0],
                      [0, -d12, 0, d22]], dtype=float)
    gyro = np.zeros((4, 4))
    gyro[2, 3], gyro[3, 2] = -speed * jp, speed * jp
    a = np.block([[np.zeros((4, 4)), np.eye(4)], [-minv @ stiff, -minv @ gyro]])
    vals, vecs = np.linalg.eig(a)
    up = vals.imag > 0
    vals, vecs = vals.imag[up], vecs[:, up]
    fwd = np.abs(vecs[0] + 1j * vecs[1]) > np.abs(vecs[0] - 1j * vecs[1])
    return np.sort(vals[fwd]), np.sort(vals[~fwd])


@pytest.mark.parametrize("params", [ROTOR, DISC])
@pytest.mark.parametrize("speed", [0.5, 30.0, 100.0, 1000.0])
def test_rotor_against_hand_written_eq34(params, speed):
    fw, bw = hand_companion_whirl(speed, **params)
    assert len(fw) == 2 and len(bw) == 2
    for res in (rotors.rotor(speed, **params), rotors.rotor_eigen(speed, **params)):
        np.testing.assert_allclose(res.forward, fw, rtol=1e-12)
        np.testing.assert_allclose(res.backward, bw, rtol=1e-12)


def quartic_roots(sense, speed, mass, jt, jp, d11, d12, d22):
    """Positive roots of (m w^2 - D11)(D22 - J_t w^2 + sense Omega J_p w) + D12^2 = 0 in
    50-digit arithmetic, expanded here from Eq. (38)."""
    mpmath.mp.dps = 50
    m, jt, jp, d11, d12, d22, om = (mpmath.mpf(v) for v in (mass, jt, jp, d11, d12, d22, speed))
    g = sense * om * jp
    coeffs = [-m * jt, m * g, m * d22 + d11 * jt, -d11 * g, d12 * d12 - d11 * d22]
    roots = mpmath.polyroots(coeffs, maxsteps=200, extraprec=200)
    return np.sort([float(mpmath.re(r)) for r in roots if mpmath.re(r) > 0])


# with D12 = 0 the translational line sqrt(D11/m) = 100 rad/s meets the forward tilt line
# J_t w^2 - Omega J_p w - D22 = 0 at 0.8e4 - 30 Omega - 5e3 = 0, i.e. at Omega = 100 rad/s
CROSSING = dict(mass=10.0, jt=0.8, jp=0.3, d11=1e5, d22=5e3)


@pytest.mark.parametrize("speed", [100.0, 100.0 * (1 + 1e-9), 100.0 * (1 - 1e-9), 100.000005,
                                   99.9, 200.00001])
def test_rotor_at_translational_tilt_crossing_closed_form(speed):
    jt, jp, d22 = CROSSING["jt"], CROSSING["jp"], CROSSING["d22"]
    root = np.sqrt((speed * jp) ** 2 + 4 * jt * d22)
    tilt_fw = (speed * jp + root) / (2 * jt)
    tilt_bw = 2 * d22 / (speed * jp + root)      # (-Omega J_p + root) / (2 J_t), no cancellation
    trans = np.sqrt(CROSSING["d11"] / CROSSING["mass"])
    for res in (rotors.rotor(speed, d12=0.0, **CROSSING),
                rotors.rotor_eigen(speed, d12=0.0, **CROSSING)):
        np.testing.assert_allclose(res.forward, np.sort([trans, tilt_fw]), rtol=1e-14)
        np.testing.assert_allclose(res.backward, np.sort([trans, tilt_bw]), rtol=1e-14)


@pytest.mark.parametrize("d12", [1e-8, 1e-3, 1.0])
@pytest.mark.parametrize("speed", [100.0, 100.000005])
def test_rotor_near_crossing_weak_coupling(d12, speed):
    # the double root splits by about D12 / sqrt(p1' p2'): a near-double root of the quartic
    for res in (rotors.rotor(speed, d12=d12, **CROSSING),
                rotors.rotor_eigen(speed, d12=d12, **CROSSING)):
        np.testing.assert_allclose(res.forward, quartic_roots(1, speed, d12=d12, **CROSSING),
                                   rtol=1e-13)
        np.testing.assert_allclose(res.backward, quartic_roots(-1, speed, d12=d12, **CROSSING),
                                   rtol=1e-13)


@pytest.mark.parametrize("speed", [1e-9, 1e-6, 1e-3])
def test_rotor_eigen_near_forward_backward_crossing(speed):
    # at small spin the forward and backward lines are within 1e-8 of each other: the
    # eigenproblem must keep them apart, not average them
    for params in (ROTOR, DISC):
        eig = rotors.rotor_eigen(speed, **params)
        np.testing.assert_allclose(eig.forward, quartic_roots(1, speed, **params), rtol=1e-13)
        np.testing.assert_allclose(eig.backward, quartic_roots(-1, speed, **params), rtol=1e-13)


def test_campbell_through_the_crossing():
    diagram = campbell.campbell([0.0, 100.000005, 200.00001], d12=0.0, **CROSSING)
    np.testing.assert_allclose(diagram.forward[1], [100.0, (100.000005 * 0.3 + np.sqrt(
        (100.000005 * 0.3) ** 2 + 4 * 0.8 * 5e3)) / 1.6], rtol=1e-14)


@pytest.mark.parametrize("params", [ROTOR, DISC])
def test_rotor_forward_mode_shape_solves_eq34(params):
    # the substitution's ratios: Y = -i X, phi_x = +i phi_y, phi_y = d3 X (Eq. 39)
    speed = 120.0
    m, g, k = rotors.rotor_matrices(speed, **params)
    res = rotors.rotor(speed, **params)
    for whirl, d1 in (("forward", -1j), ("backward", 1j)):
        for w in getattr(res, whirl):
            d3 = (params["mass"] * w * w - params["d11"]) / params["d12"]
            v = np.array([1.0, d1, d3, -d1 * d3])
            r = (k + 1j * w * g - w * w * m) @ v
            assert np.max(np.abs(r)) < 1e-9 * params["d11"]


def test_gyroscopic_stiffening():
    lo, hi = rotors.rotor(10.0, **ROTOR), rotors.rotor(500.0, **ROTOR)
    assert hi.forward[1] > lo.forward[1] and hi.backward[0] < lo.backward[0]


@pytest.mark.parametrize("params", [ROTOR, DISC])
@pytest.mark.parametrize("order", [1.0, 2.0, 0.5])
def test_critical_speeds_lie_on_whirl_lines(params, order):
    crit = campbell.critical_speeds(order=order, **params)
    assert crit
    for c in crit:
        eig = rotors.rotor_eigen(c.speed, **params)
        freqs = getattr(eig, c.whirl)
        assert freqs[c.mode - 1] == pytest.approx(order * c.speed, rel=1e-11)
        assert c.frequency == pytest.approx(order * c.speed, rel=1e-15)


def test_disc_rotor_has_one_forward_synchronous_critical_speed():
    # J_p > J_t: the forward tilt line rises faster than Omega and never meets order 1
    forward = [c for c in campbell.critical_speeds(order=1.0, **DISC) if c.whirl == "forward"]
    assert len(forward) == 1 and forward[0].mode == 1
    assert len([c for c in campbell.critical_speeds(order=1.0, **ROTOR)
                if c.whirl == "forward"]) == 2


def hand_crossings(params, order, speeds):
    """Crossings of each whirl line with omega = order * Omega, counted as sign changes of
    omega_j(Omega) - order * Omega along ``speeds`` from the hand-written Eq. (34)."""
    count = 0
    previous = None
    for speed in speeds:
        fw, bw = hand_companion_whirl(speed, **params)
        gap = np.sign(np.concatenate([fw, bw]) - order * speed)
        if previous is not None:
            count += int(np.sum(gap != previous))
        previous = gap
    return count


def test_campbell_diagram_and_critical_speeds():
    speeds = np.linspace(0, 200, 21)
    diagram = campbell.campbell(speeds, orders=(1.0, 2.0), **ROTOR)
    assert diagram.forward.shape == (21, 2) and diagram.backward.shape == (21, 2)
    fw, bw = hand_companion_whirl(speeds[7], **ROTOR)
    np.testing.assert_allclose(diagram.forward[7], fw, rtol=1e-12)
    np.testing.assert_allclose(diagram.backward[7], bw, rtol=1e-12)
    assert all(c.speed <= 200 for c in diagram.critical_speeds)
    # every crossing in (0.5, 200] rad/s, found by scanning the hand-written equations
    scan = np.linspace(0.5, 200, 800)
    assert len(diagram.critical_speeds) == hand_crossings(ROTOR, 1.0, scan) \
        + hand_crossings(ROTOR, 2.0, scan)


def test_campbell_result_protocol():
    import json

    from orbits.plumbing.figures import figure_bytes
    pytest.importorskip("matplotlib")
    diagram = campbell.campbell(np.linspace(0, 200, 11), orders=(1.0, 2.0), **ROTOR)
    data = diagram.to_dict()
    assert set(data) == {"speeds", "forward", "backward", "orders", "critical_speeds"}
    assert data["critical_speeds"][0] == {
        "order": diagram.critical_speeds[0].order, "whirl": diagram.critical_speeds[0].whirl,
        "mode": diagram.critical_speeds[0].mode, "speed": diagram.critical_speeds[0].speed,
        "frequency": diagram.critical_speeds[0].frequency}
    json.dumps(data, allow_nan=False)
    ax = diagram.plot()
    # two forward and two backward lines, one line per order, one marker per critical speed
    assert len(ax.lines) == 4 + 2 + len(diagram.critical_speeds)
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), diagram.forward[:, 0])
    assert figure_bytes(ax.figure, "c.png")[:8] == b"\x89PNG\r\n\x1a\n"
    # drawing on the caller's Axes returns them
    from orbits.plumbing.figures import new_axes
    left, right = new_axes(ncols=2)
    assert diagram.plot(right) is right and not left.lines


def test_absurd_scales_are_numerical_failures():
    import warnings
    from orbits.plumbing.errors import NumericalFailure

    with warnings.catch_warnings():
        warnings.simplefilter("error")            # no RuntimeWarning on the way
        for call, names in [
                (lambda: rotors.rotor(1e300, **ROTOR), "speed"),
                (lambda: rotors.rotor(1.0, **{**ROTOR, "mass": 1e-300}), "mass"),
                (lambda: rotors.rotor_eigen(1e300, **ROTOR), "speed"),
                (lambda: rotors.rotating_mass(1e-300, 1e300, 1.0), "stiffness"),
                (lambda: campbell.campbell([0.0, 1e300], **ROTOR), "speed"),
                (lambda: campbell.critical_speeds(order=1e300, **ROTOR), "d22")]:
            with pytest.raises(NumericalFailure, match=names) as exc:
                call()
            assert names in exc.value.reached["parameters"]


def test_eigenproblem_refuses_what_it_cannot_resolve():
    from orbits.plumbing.errors import NumericalFailure
    # at Omega = 1e10 the backward tilt whirl is D22 / (Omega J_p) ~ 1.7e-6 rad/s beside a
    # forward whirl of Omega J_p / J_t ~ 3.8e9: eps * spread ~ 0.5, no digit would be right
    with pytest.raises(NumericalFailure, match="slowest whirl"):
        rotors.rotor_eigen(1e10, **ROTOR)
    # the substitution route still gives it, to the 50-digit quartic's roots
    res = rotors.rotor(1e10, **ROTOR)
    np.testing.assert_allclose(res.backward, quartic_roots(-1, 1e10, **ROTOR), rtol=1e-12)
    np.testing.assert_allclose(res.forward, quartic_roots(1, 1e10, **ROTOR), rtol=1e-12)
    # the point mass: k - m Omega^2 would lose k entirely
    with pytest.raises(NumericalFailure, match="stiffness k"):
        rotors.rotating_mass_eigen(1.0, 1.0, 1e100)
    for speed in (1e100, 1e300):       # sqrt(k/m) - Omega, to rounding
        assert rotors.rotating_mass(1.0, 4.0, speed).forward[0] == -speed
    assert rotors.rotating_mass(1.0, 4.0, 1e8).forward[0] == 2.0 - 1e8


def test_bad_input():
    with pytest.raises(InputError, match="mass"):
        rotors.rotating_mass(0.0, 1.0, 1.0)
    with pytest.raises(InputError, match="jt"):
        rotors.rotor(1.0, **{**ROTOR, "jt": -1.0})
    with pytest.raises(InputError, match="positive definite"):
        rotors.rotor(1.0, **{**ROTOR, "d12": 1e6})
    with pytest.raises(InputError, match="speeds"):
        campbell.campbell([1.0], **ROTOR)
    with pytest.raises(InputError, match="orders"):
        campbell.campbell([0.0, 1.0], orders=(1.0, -2.0), **ROTOR)
    with pytest.raises(InputError, match="mass"):
        rotors.rotor(1.0, **{**ROTOR, "mass": "10"})
    with pytest.raises(InputError, match="d12"):
        rotors.rotor(1.0, **{**ROTOR, "d12": True})


def test_negative_speed_is_refused():
    # the spin direction defines +z: forward (y = -i x) would flip meaning for Omega < 0
    for call in (lambda: rotors.rotating_mass(2.0, 8.0, -1.25),
                 lambda: rotors.rotating_mass_eigen(2.0, 8.0, -1.25),
                 lambda: rotors.rotating_mass_matrices(2.0, 8.0, -1.25),
                 lambda: rotors.rotor(-50.0, **ROTOR), lambda: rotors.rotor_eigen(-50.0, **ROTOR),
                 lambda: rotors.rotor_matrices(-50.0, **ROTOR)):
        with pytest.raises(InputError, match="speed must be finite and >= 0"):
            call()


def test_uncoupled_rotor_closed_form():
    # D12 = 0: translation sqrt(D11/m); tilt J_t w^2 -+ Omega J_p w - D22 = 0
    params, speed = {**ROTOR, "d12": 0.0}, 80.0
    jt, jp, d22 = params["jt"], params["jp"], params["d22"]
    tilt_fw = (speed * jp + np.sqrt((speed * jp) ** 2 + 4 * jt * d22)) / (2 * jt)
    tilt_bw = (-speed * jp + np.sqrt((speed * jp) ** 2 + 4 * jt * d22)) / (2 * jt)
    trans = np.sqrt(params["d11"] / params["mass"])
    for res in (rotors.rotor(speed, **params), rotors.rotor_eigen(speed, **params)):
        np.testing.assert_allclose(res.forward, np.sort([trans, tilt_fw]), rtol=1e-12)
        np.testing.assert_allclose(res.backward, np.sort([trans, tilt_bw]), rtol=1e-12)
