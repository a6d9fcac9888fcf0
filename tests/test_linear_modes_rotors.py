"""Rotating point mass and 4-DOF rotor: substitution against closed forms and the companion
eigenproblem; Campbell diagram and critical speeds."""

import numpy as np
import pytest

from linear_modes import rotors
from orbits.errors import InputError

ROTOR = dict(mass=10.0, jt=0.8, jp=0.3, d11=1e5, d12=2e3, d22=5e3)     # long rotor
DISC = dict(mass=10.0, jt=0.5, jp=0.8, d11=1e5, d12=-3e3, d22=5e3)     # disc-like, Jp > Jt


@pytest.mark.parametrize("speed", [0.0, 0.5, 1.999, 2.0, 3.0, -1.25, 40.0])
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
@pytest.mark.parametrize("speed", [0.0, 30.0, 100.0, 1000.0, -50.0])
def test_rotor_substitution_equals_eigenproblem(params, speed):
    sub = rotors.rotor(speed, **params)
    eig = rotors.rotor_eigen(speed, **params)
    np.testing.assert_allclose(sub.forward, eig.forward, rtol=1e-12)
    np.testing.assert_allclose(sub.backward, eig.backward, rtol=1e-12)
    if speed == 0:
        np.testing.assert_allclose(sub.forward, sub.backward, rtol=1e-14)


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
    crit = rotors.critical_speeds(order=order, **params)
    assert crit
    for c in crit:
        eig = rotors.rotor_eigen(c.speed, **params)
        freqs = getattr(eig, c.whirl)
        assert freqs[c.mode - 1] == pytest.approx(order * c.speed, rel=1e-11)
        assert c.frequency == pytest.approx(order * c.speed, rel=1e-15)


def test_disc_rotor_has_one_forward_synchronous_critical_speed():
    # J_p > J_t: the forward tilt line rises faster than Omega and never meets order 1
    forward = [c for c in rotors.critical_speeds(order=1.0, **DISC) if c.whirl == "forward"]
    assert len(forward) == 1 and forward[0].mode == 1
    assert len([c for c in rotors.critical_speeds(order=1.0, **ROTOR)
                if c.whirl == "forward"]) == 2


def test_campbell_and_plot(tmp_path):
    speeds = np.linspace(0, 200, 21)
    diagram = rotors.campbell(speeds, orders=(1.0, 2.0), **ROTOR)
    assert diagram.forward.shape == (21, 2) and diagram.backward.shape == (21, 2)
    np.testing.assert_allclose(diagram.forward[7], rotors.rotor_eigen(speeds[7], **ROTOR).forward,
                               rtol=1e-12)
    assert all(c.speed <= 200 for c in diagram.critical_speeds)
    assert len(diagram.critical_speeds) == 8
    path = rotors.plot_campbell(diagram, tmp_path / "campbell.png")
    assert path.stat().st_size > 1000


def test_bad_input():
    with pytest.raises(InputError, match="mass"):
        rotors.rotating_mass(0.0, 1.0, 1.0)
    with pytest.raises(InputError, match="jt"):
        rotors.rotor(1.0, **{**ROTOR, "jt": -1.0})
    with pytest.raises(InputError, match="positive definite"):
        rotors.rotor(1.0, **{**ROTOR, "d12": 1e6})
    with pytest.raises(InputError, match="speeds"):
        rotors.campbell([1.0], **ROTOR)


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
