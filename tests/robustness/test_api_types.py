"""Wrong types in the public Python API: every public function of ``orbits`` (the lazy face
and the series model's evaluators) and of ``linear_modes``, called with one argument replaced
by a string, a list of strings, None, a dict, a complex number, a bool where a number is
meant or 2.5 where an integer is meant, raises :class:`InputError` whose message names that
argument -- never a plain TypeError, AttributeError or numpy error, and never an answer.

The valid arguments beside the wrong one are cheap (order 3, two members, one period), so a
function that validated late would show here as slow work before its error.
"""

import functools
import inspect
import warnings

import numpy as np
import pytest

from orbits.plumbing.errors import InputError

MU = 0.012150585609624
#: The linear long-period orbit of amplitude 0.005 about the Earth-Moon L4, and its period.
S4 = np.array([0.4835059525451947, 0.8685021636031239, 0.0001438778845788815,
               0.00025231679604907837])
T_LONG = 21.069795783208846
S6 = np.array([S4[0], S4[1], 1e-3, S4[2], S4[3], 0.0])

M2 = np.array([[2.0, 0.0], [0.0, 1.0]])
K2 = np.array([[3.0, -1.0], [-1.0, 1.0]])
G2 = np.array([[0.0, 1.0], [-1.0, 0.0]])
ROTOR = dict(mass=1.0, jt=1.0, jp=0.5, d11=2.0, d12=0.1, d22=3.0)
BEAM = dict(thickness_ratio=0.1, modes=2, shear_coefficient=0.85, poisson=0.3)
TOLS = dict(rtol=1e-13, atol=1e-13)

#: name -> (target, valid keyword arguments, the integer parameters).  A target is
#: "package.module:function", or "model:method" / "vertical:method" for a series model's,
#: "propagator:method" for a Propagator's.
CASES = {
    "build_model": ("orbits:build_model", dict(mass_ratio=MU, family="long", order=3,
                                               master="tangential"), {"order"}),
    "build_vertical_model": ("orbits:build_vertical_model", dict(mass_ratio=MU, order=3),
                             {"order"}),
    "build_torus_model": ("orbits:build_torus_model", dict(mass_ratio=MU,
                                                           modes=("long", "short"), order=3),
                          {"order"}),
    "verify_torus": ("orbits:verify_torus", dict(model="torus", amplitudes=[0.005, 0.002],
                                                 time=5.0, grid=3, periods=20.0, **TOLS),
                     {"grid"}),
    "fit_torus": ("orbits:fit_torus", dict(model="torus", state=S4, check=False, periods=20.0,
                                           **TOLS), ()),
    "closest_approach": ("orbits:closest_approach", dict(
        states=np.array([S4, S4]), mass_ratio=MU, system="earth-moon", times=[0.0, 1.0]), ()),
    "closure_error": ("orbits:closure_error", dict(state=S4, period=T_LONG, mass_ratio=MU,
                                                   **TOLS), ()),
    "continue_in_mass_ratio": ("orbits:continue_in_mass_ratio", dict(
        orbit="corrected", mass_ratio=0.0122, steps=1, fix="distance", tol=1e-10,
        max_iterations=3, **TOLS), {"steps", "max_iterations"}),
    "convergence_sweep": ("orbits:convergence_sweep", dict(
        mass_ratio=MU, family="long", orders=[2], amplitudes=[0.01], correct=False,
        master="tangential", **TOLS), ()),
    "correct_orbit": ("orbits:correct_orbit", dict(
        state=S4, period=T_LONG, mass_ratio=MU, fix="jacobi", tol=1e-10, max_iterations=3,
        min_iterations=0, **TOLS), {"max_iterations", "min_iterations"}),
    "follow_family": ("orbits:follow_family", dict(
        mass_ratio=MU, family="long", count=2, step=0.01, seed_amplitude=0.01,
        max_resonance_order=4, tol=1e-10, max_iterations=5, rtol=1e-12, atol=1e-12),
        {"count", "max_resonance_order", "max_iterations"}),
    "follow_axial_family": ("orbits:follow_axial_family", dict(
        mass_ratio=MU, count=2, step=0.02, side=1, vertical_step=0.05, vertical_count=2),
        {"count", "side", "vertical_count"}),
    "follow_spatial_family": ("orbits:follow_spatial_family", dict(
        mass_ratio=MU, family="long", seed_state=S6, seed_period=T_LONG, count=2, step=0.05,
        max_resonance_order=4, collision_radius=1e-3, tol=1e-11, max_iterations=3, **TOLS),
        {"count", "max_resonance_order", "max_iterations"}),
    "from_units": ("orbits:from_units", dict(value=1.0, quantity="length",
                                             system="earth-moon", units="km-s"), ()),
    "to_units": ("orbits:to_units", dict(value=1.0, quantity="length", system="earth-moon",
                                         units="km-s", to_quantity=False), ()),
    "state_from_units": ("orbits:state_from_units", dict(state=S4, system="earth-moon",
                                                         units="km-s"), ()),
    "state_to_units": ("orbits:state_to_units", dict(state=S4, system="earth-moon",
                                                     units="km-s", to_quantity=False), ()),
    "get_system": ("orbits:get_system", dict(name="earth-moon", l4=False), ()),
    "inertial_to_synodic": ("orbits:inertial_to_synodic", dict(
        state=S4, time=1.0, theta0=0.0, origin="barycentre"), ()),
    "synodic_to_inertial": ("orbits:synodic_to_inertial", dict(
        state=S4, time=1.0, theta0=0.0, origin="barycentre"), ()),
    "jacobi_constant": ("orbits:jacobi_constant", dict(state=S4, mass_ratio=MU), ()),
    "l4_linearization": ("orbits:l4_linearization", dict(mass_ratio=MU), ()),
    "l4_position": ("orbits:l4_position", dict(mass_ratio=MU), ()),
    "linear_orbit_state": ("orbits:linear_orbit_state", dict(
        mass_ratio=MU, family="long", amplitude=0.01, phase=0.0), ()),
    "principal_axes": ("orbits:principal_axes", dict(mass_ratio=MU), ()),
    "principal_to_synodic": ("orbits:principal_to_synodic", dict(
        state=np.zeros(4), mass_ratio=MU, master="tangential"), ()),
    "synodic_to_principal": ("orbits:synodic_to_principal", dict(
        state=S4, mass_ratio=MU, master="tangential"), ()),
    "propagate": ("orbits:propagate", dict(
        state=S4, duration=1.0, mass_ratio=MU, times=[0.5], max_steps=1000, min_radius=1e-6,
        method="taylor", **TOLS), {"max_steps"}),
    "propagate_stm": ("orbits:propagate_stm", dict(
        state=S4, duration=1.0, mass_ratio=MU, times=[0.5], max_steps=1000, min_radius=1e-6,
        method="taylor", **TOLS), {"max_steps"}),
    "Propagator": ("orbits:Propagator", dict(
        mass_ratio=MU, max_steps=1000, min_radius=1e-6, method="taylor", stm=False, **TOLS),
        {"max_steps"}),
    "Propagator.propagate": ("propagator:propagate", dict(
        state=S4, duration=1.0, times=[0.5]), ()),
    "propagate_batch": ("orbits:propagate_batch", dict(
        states=np.array([S4, S4]), duration=1.0, mass_ratio=MU, stm=False, max_steps=1000,
        min_radius=1e-6, raise_on_failure=True, method="taylor", workers=1, **TOLS),
        {"max_steps", "workers"}),
    "propagate_to_event": ("orbits:propagate_to_event", dict(
        state=S4, mass_ratio=MU, component="y", value=float(S4[1]), direction=0,
        max_time=100.0, count=1, stm=False, max_steps=100000, min_radius=1e-6, **TOLS),
        {"direction", "count", "max_steps"}),
    "verify_orbit": ("orbits:verify_orbit", dict(state=S4, period=T_LONG, mass_ratio=MU,
                                                 correct=False, **TOLS), ()),
    **{f"SeriesModel.{name}": (f"model:{name}", dict(amplitude=0.01, **extra),
                               {"samples"} & set(extra))
       for name, extra in (("orbit", dict(samples=3)), ("state", dict(phase=0.0)),
                           ("principal_state", dict(phase=0.0)), ("period", {}),
                           ("frequency", {}), ("defect", {}), ("displacement", {}),
                           ("check_amplitude", {}))},
    "vertical.orbit": ("vertical:orbit", dict(amplitude=0.01, samples=3), {"samples"}),
    "vertical.state": ("vertical:state", dict(amplitude=0.01, phase=0.0), ()),
    # linear_modes
    "two_dof": ("linear_modes.discrete:two_dof", dict(m1=1.0, m2=2.0, k1=3.0, k2=4.0), ()),
    "two_dof_matrices": ("linear_modes.discrete:two_dof_matrices",
                         dict(m1=1.0, m2=2.0, k1=3.0, k2=4.0), ()),
    "eigen_modes": ("linear_modes.discrete:eigen_modes",
                    dict(mass=M2, stiffness=K2, master=0), {"master"}),
    "substitution_modes": ("linear_modes.discrete:substitution_modes",
                           dict(mass=M2, stiffness=K2, master=0), {"master"}),
    "gyroscopic_eigen_modes": ("linear_modes.discrete:gyroscopic_eigen_modes",
                               dict(mass=M2, gyroscopic=G2, stiffness=K2, master=0),
                               {"master"}),
    "gyroscopic_substitution_modes": ("linear_modes.discrete:gyroscopic_substitution_modes",
                                      dict(mass=M2, gyroscopic=G2, stiffness=K2, master=0),
                                      {"master"}),
    "companion_matrix": ("linear_modes.discrete:companion_matrix",
                         dict(mass=M2, gyroscopic=G2, stiffness=K2), ()),
    **{name: (f"linear_modes.rotors:{name}", dict(mass=1.0, stiffness=2.0, speed=0.5), ())
       for name in ("rotating_mass", "rotating_mass_eigen", "rotating_mass_matrices")},
    **{name: (f"linear_modes.rotors:{name}", dict(speed=1.0, **ROTOR), ())
       for name in ("rotor", "rotor_eigen", "rotor_matrices")},
    "campbell": ("linear_modes.campbell:campbell", dict(speeds=[0.0, 1.0, 2.0], orders=(1.0,),
                                                        **ROTOR), ()),
    "critical_speeds": ("linear_modes.campbell:critical_speeds", dict(order=1.0, **ROTOR), ()),
    "SandwichBeam": ("linear_modes.sandwich:SandwichBeam", dict(
        youngs_modulus=2.1e11, core_shear_modulus=2.2e7, face_density=7900.0,
        core_density=60.0, face_thickness=0.002, core_thickness=0.03, length=0.3), ()),
    **{f"sandwich.{name}": (f"linear_modes.sandwich:{name}", dict(modes=2, beam="default"),
                            {"modes"})
       for name in ("ritz", "ritz_matrices", "substitution")},
    "core_rotation_ratio": ("linear_modes.sandwich:core_rotation_ratio", dict(
        beam="default", n=1, angular_frequency=100.0), {"n"}),
    "angular_frequencies": ("linear_modes.timoshenko:angular_frequencies", dict(
        frequency_parameters=[1.0, 2.0], youngs_modulus=2e11, density=7800.0, thickness=0.01,
        length=1.0), ()),
    "assumed_mode_integrals": ("linear_modes.timoshenko:assumed_mode_integrals",
                               dict(modes=2, length=1.0), {"modes"}),
    **{f"timoshenko.{name}": (f"linear_modes.timoshenko:{name}", BEAM, {"modes"})
       for name in ("exact", "ritz", "ritz_matrices", "substitution")},
}

#: Parameters that take a bool (True is valid there).
FLAGS = {"correct", "stm", "to_quantity", "l4", "raise_on_failure", "check"}

#: (case, parameter) where any non-empty string is valid (a label of the caller's): the
#: string tried there is the empty one.
LABELS = {("follow_spatial_family", "family")}

WRONG = {"a string": "abc", "a list of strings": ["a", "b"], "None": None, "a dict": {},
         "a complex": 1j, "a bool": True, "2.5": 2.5}

@functools.lru_cache(maxsize=None)
def _resolve(target):
    import importlib

    where, name = target.split(":")
    if where in ("model", "vertical"):
        import orbits

        model = (orbits.build_model(MU, "long", order=3) if where == "model"
                 else orbits.build_vertical_model(MU, order=3))
        return getattr(model, name)
    if where == "propagator":
        import orbits

        return getattr(orbits.Propagator(MU, **TOLS), name)
    return getattr(importlib.import_module(where), name)


@functools.lru_cache(maxsize=None)
def _corrected():
    import orbits

    return orbits.correct_orbit(S4, T_LONG, MU)


@functools.lru_cache(maxsize=None)
def _torus():
    import orbits

    return orbits.build_torus_model(MU, ("long", "short"), 3)


def _valid(kwargs):
    from linear_modes import sandwich

    stand_ins = {"corrected": _corrected, "default": sandwich.SandwichBeam, "torus": _torus}
    return {k: stand_ins[v]() if isinstance(v, str) and k in ("orbit", "beam", "model") else v
            for k, v in kwargs.items()}


def _wrong_values(function, param, integers, free_label=False):
    default = inspect.signature(function).parameters[param].default
    for label, value in WRONG.items():
        if label == "a string" and free_label:
            value = ""
        if label == "2.5" and param not in integers:
            continue
        if label == "a bool" and param in FLAGS:
            continue
        if value is None and default is None:  # None means "not given" there
            continue
        yield label, value


def _params():
    for case, (target, kwargs, integers) in CASES.items():
        for param in kwargs:
            yield pytest.param(case, param, id=f"{case}-{param}")


@pytest.mark.parametrize("case, param", list(_params()))
def test_a_wrong_type_is_an_input_error_naming_the_parameter(case, param):
    target, kwargs, integers = CASES[case]
    function, valid = _resolve(target), _valid(kwargs)
    bad = []
    for label, value in _wrong_values(function, param, frozenset(integers),
                                      (case, param) in LABELS):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # a series verdict, say: not the point here
                function(**{**valid, param: value})
        except InputError as exc:
            if param not in str(exc):
                bad.append(f"{label}: InputError not naming {param}: {exc}")
        except Exception as exc:  # noqa: BLE001 -- what the test is about
            bad.append(f"{label}: {type(exc).__name__}: {exc}")
        else:
            bad.append(f"{label}: accepted")
    assert not bad, "\n".join(bad)


def test_the_cases_cover_the_public_face_of_orbits():
    """Every public function of ``orbits`` (not the result classes) has a case here."""
    import orbits

    functions = {name for name in orbits.__all__
                 if inspect.isfunction(getattr(orbits, name, None))}
    covered = {target.split(":")[1] for target, _, _ in CASES.values()
               if target.startswith("orbits:")}
    assert "propagate" in functions and functions - covered == set()
