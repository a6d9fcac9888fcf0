"""The model is a parameter: the Henon-Heiles system (tests/reference/henon_heiles.py, written
from its Hamiltonian without the package) through the package's one corrector and its
pseudo-arclength continuation, nothing in orbits/periodic or orbits/continuation changed.

The orbits on the y-axis (x = px = 0, y'' = -y + y^2) are checked against references
independent of the package's integrators: the period by quadrature of the energy integral,
the stability index from Hill's equation x'' = -(1 + 2 y(t)) x integrated by scipy, and the
energy of their period-doubling (index -1) found by brentq on that reference.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from orbits.continuation import arclength, loop
from orbits.continuation.events import EventClassifier
from orbits.periodic.conditions import combine, jacobi_condition, phase_condition
from orbits.periodic.newton import newton
from reference import henon_heiles as hh

MODEL = hh.HenonHeiles()
SETTINGS = arclength.CorrectorSettings(tol=1e-11, max_iterations=10, rtol=1e-13, atol=1e-13)


def correct(guess, period, energy=None):
    conditions = combine(phase_condition(MODEL, guess),
                         jacobi_condition(MODEL, guess, jacobi_constant=energy)
                         if energy is not None else jacobi_condition(MODEL, guess,
                                                                     jacobi_state=guess))
    return newton(MODEL, guess, period, conditions, tol=1e-11, rtol=1e-13, atol=1e-13)


def test_corrected_y_axis_orbit_against_the_quadrature_period():
    energy = 0.1
    exact = hh.y_axis_state(energy)
    # a guess off the orbit and off its period; the energy row brings it back to H = 0.1
    guess = exact + np.array([0.0, 2e-3, 0.0, 1e-3])
    orbit = correct(guess, 1.01 * hh.y_axis_period(energy), energy)
    assert orbit.jacobi_constant == pytest.approx(energy, abs=1e-14)  # the model's integral
    assert orbit.period == pytest.approx(hh.y_axis_period(energy), rel=1e-11)
    assert np.all(np.abs(orbit.state[[0, 2]]) < 1e-13)  # stays on the invariant y-axis
    assert orbit.closure_error < 1e-10
    # the transverse pair against Hill's equation (the trivial pair is the y block)
    assert orbit.stability.index == pytest.approx(hh.y_axis_index(energy), abs=1e-8)


def test_continuation_of_the_y_axis_family_to_its_period_doubling():
    # the package's loop (loop.steps) and event location (loop.crossings, the classifier of
    # every L4 family) on the Henon-Heiles model, stopping at the first crossing of -1
    start = correct(hh.y_axis_state(0.08), hh.y_axis_period(0.08))

    def corrector(o, tau, ds):
        return arclength.corrector_step(o, tau, ds, SETTINGS)
    classifier = EventClassifier(2)
    controller = arclength.StepController(
        0.1, corrector, [arclength.neighbourhood_problem, classifier.step_problem])
    tau = arclength.tangent(start)
    if tau[-1] < 0.0:  # towards longer periods, i.e. higher energy
        tau = -tau
    members, crossing = [start], None
    for step in loop.steps(start, tau, controller):
        crossing = next(loop.crossings(step, classifier, corrector), None)
        if crossing is not None or len(members) == 200:
            break
        members.append(step.new)
    if crossing is None:
        pytest.fail(f"no period doubling in {len(members)} members")
    assert (crossing.critical.p, crossing.critical.q, crossing.component) == (1, 2, 0)
    located, bracket = crossing.orbit, crossing.bracket
    assert len(members) > 3
    for m in members[1:]:
        energy = m.jacobi_constant
        assert m.period == pytest.approx(hh.y_axis_period(energy), rel=1e-10)
        assert np.all(np.abs(m.state[[0, 2]]) < 1e-12)
        assert m.stability.index == pytest.approx(hh.y_axis_index(energy), abs=1e-7)
    # the period doubling against brentq on the independent index
    reference = brentq(lambda e: hh.y_axis_index(e) + 1.0, 0.13, 0.14, xtol=1e-13)
    assert bracket <= 1e-10
    assert located.stability.index == pytest.approx(-1.0, abs=1e-8)
    assert located.jacobi_constant == pytest.approx(reference, abs=1e-8)


class WithoutIntegral:
    """The same field with no first integral declared (as a model without one, such as a
    non-autonomous problem, would be): the corrector needs only the field and the flow."""

    size, equilibrium, symmetries, parameters = 4, np.zeros(4), {}, {}
    field = staticmethod(hh.HenonHeiles.field)
    jacobian = staticmethod(hh.HenonHeiles.jacobian)

    def distance_from_equilibrium(self, s):
        return float(np.linalg.norm(s))


def test_a_model_without_a_first_integral_corrects_at_fixed_period():
    # with the period held, the phase row alone fixes the orbit (no energy row is needed, nor
    # the integral's drift in the noise): the y-axis orbit of period T(0.1) has energy 0.1
    model = WithoutIntegral()
    guess = hh.y_axis_state(0.1) + np.array([0.0, 1e-3, 0.0, 1e-4])
    orbit = newton(model, guess, hh.y_axis_period(0.1), phase_condition(model, guess),
                   free_period=False, tol=1e-11, rtol=1e-13, atol=1e-13)
    assert orbit.period == hh.y_axis_period(0.1) and orbit.closure_error < 1e-10
    assert math.isnan(orbit.jacobi_constant)  # no first integral to report
    assert hh.HenonHeiles.first_integral(orbit.state) == pytest.approx(0.1, abs=1e-10)
    assert np.all(np.abs(orbit.state[[0, 2]]) < 1e-12)
