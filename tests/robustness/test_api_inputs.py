"""The public Python functions of both packages under hostile arguments (hypothesis): only
:class:`InputError` or :class:`NumericalFailure` may escape, within :data:`BOUND` seconds, and a
normal return must not follow a floating-point warning.  Valid sizes and durations are small,
as in the command-line fuzzing (test_cli_fuzz.py), so that no example starts long work."""

import time
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from orbits.plumbing.errors import InputError, NumericalFailure
from robustness_helpers import BOUND, FAST, SLOW, mostly
from robustness_helpers import warm  # noqa: F401  (autouse: the kernels loaded once)


def _hostile_objects(huge_ints=True):
    return st.sampled_from([None, "0.01", "abc", "", [], (), {}, [0.01], [[0.01]], True, False,
                            1j, object(), np.array([]), np.array([0.01, 0.02]),
                            np.array(["a"]), b"1", slice(1), float("nan"), float("inf"),
                            -float("inf")] + ([10**400, -(10**400)] if huge_ints else []))


def number(low, high, tenths=7):
    """A valid number (float, numpy scalar or int) in [low, high], or a hostile value."""
    single = st.floats(max(low, -3.4e38), min(high, 3.4e38))  # within float32's range
    valid = st.one_of(st.floats(low, high), st.floats(low, high).map(np.float64),
                      single.map(np.float32))
    return mostly(valid, st.one_of(st.floats(), _hostile_objects()), tenths)


def integer(low, high, tenths=7, huge=True):
    """A valid integer in [low, high], or a hostile one: zero or negative, past 64 bits (with
    ``huge``), not an int at all -- never a large valid count that would start long work."""
    big = [st.integers(2**63, 10**30)] if huge else []
    return mostly(st.one_of(st.integers(low, high), st.integers(low, high).map(np.int64)),
                  st.one_of(st.integers(-(10**30), 0), *big, st.sampled_from(
                      [0, -1, 2.5, 3.0, "3", True, np.float64(3.0)]),
                      _hostile_objects(huge)), tenths)


def array(shape, low, high, huge_ints=True):
    """A float array of ``shape`` with entries in [low, high], or a hostile array."""
    size = int(np.prod(shape))
    valid = st.lists(st.floats(low, high), min_size=size, max_size=size).map(
        lambda v: np.reshape(v, shape))
    wrong = st.one_of(st.lists(st.floats(), min_size=0, max_size=7).map(np.asarray),
                      st.lists(st.floats(low, high), min_size=size, max_size=size).map(
                          lambda v: [repr(x) for x in v]),
                      st.lists(st.floats(low, high), min_size=size, max_size=size).map(
                          lambda v: np.reshape(v, (1, *shape))), _hostile_objects(huge_ints))
    return mostly(valid, wrong, 7)


MU = number(1e-4, 0.05)
FAMILY = mostly(st.sampled_from(["long", "short"]), st.sampled_from(["LONG", "", None, 1]))
MASTER = mostly(st.sampled_from(["tangential", "radial"]), st.sampled_from(["x", None, 0]))


def _near_l4(huge_ints=True):
    return array((4,), -0.05, 0.05, huge_ints).map(
        lambda s: s + np.array([0.4878494, 0.8660254, 0, 0]) if isinstance(s, np.ndarray)
        and s.shape == (4,) else s)


NEAR_L4 = _near_l4()
#: States for propagate, huge ints (10**400) among the hostile ones: an InputError, not the
#: OverflowError of np.asarray.
PROPAGATED_STATE = NEAR_L4
TOLERANCE = number(1e-14, 1e-6)
SMALL_TIME = number(-10.0, 10.0)


def _call(function, **kwargs):
    """Call; only InputError and NumericalFailure may escape (and in BOUND seconds), and a
    normal return must not follow a floating-point warning (an overflow passed on as a
    result: numpy warns where it should have stopped)."""
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            function(**kwargs)
        except (InputError, NumericalFailure):
            caught = []
    numeric = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)
               or "LinAlgWarning" in w.category.__name__]
    assert not numeric, (numeric, kwargs)
    assert time.perf_counter() - start < BOUND, kwargs


def _api(function, examples, **strategies):
    @settings(examples)
    @given(st.fixed_dictionaries(strategies))
    def check(kwargs):
        _call(function, **kwargs)

    check()


def _orbits_cases():
    from orbits import (build_model, convergence_sweep, correct_orbit, follow_family,
                        propagate, propagate_stm, verify_orbit)

    return {
        # orders <= 8 when valid: the build grows like order^5
        "build_model": (build_model, dict(mass_ratio=MU, family=FAMILY,
                                          order=integer(1, 8), master=MASTER)),
        # a step budget of <= 2000 steps bounds every duration
        "propagate": (propagate, dict(
            state=PROPAGATED_STATE, duration=mostly(SMALL_TIME, number(-1e300, 1e300), 8),
            mass_ratio=MU, rtol=TOLERANCE, atol=TOLERANCE,
            # a plain int max_steps past 64 bits must be refused before numba (an OverflowError
            # there)
            times=mostly(st.none(), array((3,), -10, 10), 7),
            max_steps=integer(1, 2000, 9),
            min_radius=number(0.0, 0.1), method=mostly(st.sampled_from(["taylor", "DOP853"]),
                                                       st.sampled_from(["rk4", None, 3])))),
        "propagate_stm": (propagate_stm, dict(
            state=PROPAGATED_STATE, duration=SMALL_TIME, mass_ratio=MU, rtol=TOLERANCE, atol=TOLERANCE,
            max_steps=integer(1, 2000, 9))),
        # periods <= 30, at most 3 Newton updates
        "correct_orbit": (correct_orbit, dict(
            state=NEAR_L4, period=number(0.1, 30.0), mass_ratio=MU,
            fix=mostly(st.sampled_from(["jacobi", "period"]), st.sampled_from(["x", None])),
            jacobi_constant=mostly(st.none(), number(2.9, 3.1)), tol=number(1e-12, 1e-8),
            max_iterations=integer(1, 3, 9), rtol=TOLERANCE, atol=TOLERANCE)),
        "verify_orbit": (verify_orbit, dict(
            state=NEAR_L4, period=number(0.1, 30.0), mass_ratio=MU,
            correct=st.sampled_from([False, False, True, "yes"]), rtol=TOLERANCE,
            atol=TOLERANCE)),
        # two members at most when the count is valid (a member is about a second)
        "follow_family": (follow_family, dict(
            mass_ratio=MU, family=FAMILY, count=mostly(st.just(2), integer(2, 2, 0), 3),
            step=number(1e-4, 0.1), max_jacobi_change=mostly(st.none(), number(1e-6, 1.0)),
            seed_amplitude=number(1e-4, 0.05), max_resonance_order=integer(2, 10),
            max_distance=mostly(st.none(), number(1e-3, 1.0)), tol=number(1e-12, 1e-8),
            max_iterations=integer(1, 12), rtol=TOLERANCE, atol=TOLERANCE)),
        # at most 4 x 3 cases of order <= 6, serially
        "convergence_sweep": (convergence_sweep, dict(
            mass_ratio=MU, family=FAMILY,
            orders=mostly(st.lists(st.integers(1, 6), min_size=1, max_size=4),
                          st.one_of(integer(1, 6, 0), st.lists(integer(1, 6), max_size=3))),
            amplitudes=mostly(st.lists(st.floats(1e-6, 0.5), min_size=1, max_size=3),
                              st.one_of(number(1e-6, 0.5, 0),
                                        st.lists(number(1e-6, 0.5), max_size=3))),
            correct=st.just(False), master=MASTER, rtol=TOLERANCE, atol=TOLERANCE)),
    }


POSITIVE_NUMBER = number(1e-3, 1e3)


def _linear_modes_cases():
    from linear_modes import campbell as diagrams
    from linear_modes import discrete, rotors, sandwich, timoshenko

    rotor = dict(mass=POSITIVE_NUMBER, jt=POSITIVE_NUMBER, jp=POSITIVE_NUMBER,
                 d11=POSITIVE_NUMBER, d12=number(-10.0, 10.0), d22=POSITIVE_NUMBER)
    beam = dict(thickness_ratio=number(1e-6, 0.99), modes=integer(1, 30),
                shear_coefficient=POSITIVE_NUMBER, poisson=number(-0.99, 0.49))
    return {
        "two_dof": (discrete.two_dof, dict(m1=POSITIVE_NUMBER, m2=POSITIVE_NUMBER,
                                           k1=POSITIVE_NUMBER, k2=POSITIVE_NUMBER)),
        "substitution_modes": (discrete.substitution_modes, dict(
            mass=array((3, 3), -10, 10), stiffness=array((3, 3), -10, 10),
            master=integer(0, 2))),
        "eigen_modes": (discrete.eigen_modes, dict(
            mass=array((2, 2), -10, 10), stiffness=array((2, 2), -10, 10))),
        "timoshenko.substitution": (timoshenko.substitution, beam),
        "timoshenko.exact": (timoshenko.exact, beam),
        "timoshenko.ritz": (timoshenko.ritz, {**beam, "modes": integer(1, 8)}),
        "timoshenko.angular_frequencies": (timoshenko.angular_frequencies, dict(
            frequency_parameters=array((3,), 0.1, 10), youngs_modulus=POSITIVE_NUMBER,
            density=POSITIVE_NUMBER, thickness=POSITIVE_NUMBER, length=POSITIVE_NUMBER)),
        "sandwich.substitution": (sandwich.substitution, dict(
            modes=integer(1, 20), beam=mostly(st.none(), st.just(sandwich.SandwichBeam())))),
        "sandwich.beam": (sandwich.SandwichBeam, dict(
            youngs_modulus=number(1e9, 1e12), core_shear_modulus=number(1e6, 1e9),
            face_density=POSITIVE_NUMBER, core_density=POSITIVE_NUMBER,
            face_thickness=number(1e-4, 1e-2), core_thickness=number(1e-3, 1e-1),
            length=number(0.1, 10.0))),
        "rotating_mass": (rotors.rotating_mass, dict(mass=POSITIVE_NUMBER,
                                                     stiffness=POSITIVE_NUMBER,
                                                     speed=number(0.0, 1e3))),
        "rotor": (rotors.rotor, {**rotor, "speed": number(0.0, 1e3)}),
        "rotor_eigen": (rotors.rotor_eigen, {**rotor, "speed": number(0.0, 1e3)}),
        "critical_speeds": (diagrams.critical_speeds, {**rotor, "order": number(0.1, 5.0)}),
        "campbell": (diagrams.campbell, {**rotor, "speeds": array((5,), 0.0, 100.0),
                                       "orders": mostly(st.just((1.0,)),
                                                        st.lists(number(0.1, 5.0),
                                                                 max_size=3))}),
    }


ORBITS_FUNCTIONS = ("build_model", "propagate", "propagate_stm", "correct_orbit",
                    "verify_orbit", "follow_family", "convergence_sweep")
LINEAR_MODES_FUNCTIONS = ("two_dof", "substitution_modes", "eigen_modes",
                          "timoshenko.substitution", "timoshenko.exact", "timoshenko.ritz",
                          "timoshenko.angular_frequencies", "sandwich.substitution",
                          "sandwich.beam", "rotating_mass", "rotor", "rotor_eigen",
                          "critical_speeds", "campbell")
API_FAST = settings(FAST, max_examples=12)


@pytest.mark.parametrize("name", ORBITS_FUNCTIONS)
def test_orbits_functions_raise_only_input_error_or_numerical_failure(name):
    function, strategies = _orbits_cases()[name]
    _api(function, settings(API_FAST, max_examples=4) if name == "follow_family" else API_FAST,
         **strategies)


@pytest.mark.parametrize("name", LINEAR_MODES_FUNCTIONS)
def test_linear_modes_functions_raise_only_input_error_or_numerical_failure(name):
    function, strategies = _linear_modes_cases()[name]
    _api(function, API_FAST, **strategies)


@pytest.mark.slow
@pytest.mark.parametrize("name", ORBITS_FUNCTIONS + LINEAR_MODES_FUNCTIONS)
def test_functions_raise_only_input_error_or_numerical_failure_many(name):
    function, strategies = {**_orbits_cases(), **_linear_modes_cases()}[name]
    _api(function, settings(SLOW, max_examples=30 if name == "follow_family" else 100),
         **strategies)


@pytest.mark.parametrize("bad", [[True, True, False, False], ["0.48", 0.86, 0.0, 0.0],
                                 np.array([0.48 + 0j, 0.86, 0.0, 0.0]),
                                 [0.48, np.bool_(True), 0.0, 0.0]],
                         ids=["booleans", "string", "complex", "numpy-bool"])
def test_states_hold_real_numbers_only(bad):
    # numpy would read True as 1.0 and "0.48" as 0.48: the state is refused, naming it
    import orbits
    with pytest.raises(InputError, match="state must be real numbers"):
        orbits.propagate(bad, 1.0, 0.012150585609624)
    with pytest.raises(InputError, match="state must be real numbers"):
        orbits.jacobi_constant(bad, 0.012150585609624)


@pytest.mark.parametrize("call", [
    lambda o, s: o.verify_orbit(s, 6.3, 0.012150585609624, correct="no"),
    lambda o, s: o.propagate_batch([s], 1.0, 0.012150585609624, stm="yes"),
    lambda o, s: o.propagate_to_event(s, 0.012150585609624, "vy", 0.0, stm=1),
], ids=["verify_orbit-correct", "propagate_batch-stm", "propagate_to_event-stm"])
def test_flags_are_booleans(call):
    import orbits
    state = [0.5 - 0.012150585609624 + 0.01, 3 ** 0.5 / 2, 0.0, 0.0]
    with pytest.raises(InputError, match="must be True or False"):
        call(orbits, state)


def test_unit_conversions_that_overflow_are_refused():
    import orbits
    assert orbits.to_units(1.0, "length", "earth-moon", "km-s") == pytest.approx(384400.0)
    with pytest.raises(InputError, match="overflows"):
        orbits.to_units(1e308, "length", "earth-moon", "km-s")
    with pytest.raises(InputError, match="overflows"):
        orbits.state_to_units([1e308, 0.0, 0.0, 0.0], "earth-moon", "km-s")
