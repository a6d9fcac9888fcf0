"""The result protocol: every public result of the integrators, the corrector, stability,
verification, symmetries, systems, the series and linear_modes survives ``to_dict`` -> strict
JSON -> ``from_dict`` unchanged (arrays bit for bit, NaN as NaN), carries ``warnings``, and
draws with ``plot(ax=None)`` where it draws at all.  Each instance is made by the package
itself."""

import dataclasses
import importlib
import inspect
import json
import math

import numpy as np
import pytest

import orbits
from orbits.plumbing import results
from orbits.plumbing.errors import SeriesWarning
from orbits.plumbing.results import Result, array_field, result_differences

from linear_modes import campbell, discrete, rotors, sandwich, timoshenko

# by module path: orbits.periodic re-exports functions under these names
stability = importlib.import_module("orbits.periodic.stability")
spatial_stability = importlib.import_module("orbits.periodic.spatial_stability")
symmetric = importlib.import_module("orbits.periodic.symmetric")

MU = 0.012150585609624
ROTOR = dict(mass=10.0, jt=0.1, jp=0.2, d11=1e6, d12=1e4, d22=1e4)
#: The modules whose public results this file covers.
MODULES = ("orbits.integrate.results", "orbits.periodic.newton", "orbits.periodic.stability",
           "orbits.periodic.spatial_stability", "orbits.periodic.verification",
           "orbits.periodic.symmetric", "orbits.model.systems", "orbits.series.verdict",
           "linear_modes.timoshenko",
           "linear_modes.sandwich", "linear_modes.discrete", "linear_modes.rotors",
           "linear_modes.campbell")


def round_trip(result):
    """``from_dict`` of the strict-JSON text of ``to_dict``."""
    text = json.dumps(result.to_dict(), allow_nan=False)
    return type(result).from_dict(json.loads(text))


@pytest.fixture(scope="module")
def planar_orbit():
    guess = orbits.build_model(MU, "long", 5).orbit(0.01)
    return orbits.correct_orbit(guess.state, guess.period, MU)


@pytest.fixture(scope="module")
def spatial_orbit(planar_orbit):
    """The planar orbit corrected as a 6-state (z = vz = 0): a 6x6 monodromy."""
    x, y, vx, vy = planar_orbit.state
    return orbits.correct_orbit([x, y, 0.0, vx, vy, 0.0], planar_orbit.period, MU)


def _quadruplet_monodromy():
    """A 6x6 matrix with multipliers 1, 1 and a complex quadruplet r e^(+-i t), e^(+-i t) / r,
    coupled in and out of the plane (a similarity by a fixed orthogonal matrix)."""
    def rot(angle, scale):
        c, s = math.cos(angle), math.sin(angle)
        return scale * np.array([[c, -s], [s, c]])

    block = np.zeros((6, 6))
    block[:2, :2] = np.eye(2)
    block[2:4, 2:4], block[4:, 4:] = rot(0.7, 1.3), rot(0.7, 1 / 1.3)
    q = np.linalg.qr(np.arange(36.0).reshape(6, 6) ** 1.5 % 7.0 + np.eye(6))[0]
    return q @ block @ q.T


@pytest.fixture(scope="module")
def series_orbits():
    """Series orbits: unsampled (phases and trajectory None), sampled in 3-D, and one past the
    warning threshold (warnings on the result)."""
    with pytest.warns(SeriesWarning, match="predicted closure error"):
        warned = orbits.build_model(MU, "long", 15).orbit(0.3)
    return {
        "SeriesOrbit": orbits.build_model(MU, "long", 5).orbit(0.01),
        "SeriesOrbit (vertical, sampled)": orbits.build_model(MU, "vertical", 5).orbit(
            0.05, samples=8),
        "SeriesOrbit (warned)": warned,
    }


@pytest.fixture(scope="module")
def instances(planar_orbit, spatial_orbit, series_orbits):
    """name -> a result made by the package (small, fast calls)."""
    orbit = planar_orbit
    times = np.linspace(0.0, orbit.period, 5)
    prop = orbits.propagate(orbit.state, orbit.period, MU, times=times)
    mass, stiffness = discrete.two_dof_matrices(1.0, 2.0, 3.0, 4.0)
    gyroscopic = np.array([[0.0, -0.4], [0.4, 0.0]])
    return {
        "Propagation": prop,
        "Propagation (stm, samples)": orbits.propagate_stm(orbit.state, 1.0, MU, times=[0.5, 1.0]),
        "Propagation (DOP853)": orbits.propagate(orbit.state, -1.0, MU, method="DOP853"),
        "BatchPropagation": orbits.propagate_batch(np.array([orbit.state, prop.trajectory[2]]),
                                                   [1.0, 2.0], MU, stm=True),
        "BatchPropagation (DOP853)": orbits.propagate_batch([orbit.state], 1.0, MU,
                                                            method="DOP853", rtol=1e-12,
                                                            atol=1e-12),
        "Crossings": orbits.propagate_to_event(orbit.state, MU, "vy", 0.0, count=2, stm=True),
        "Crossings (no stm)": orbits.propagate_to_event(orbit.state, MU, "y", orbit.state[1]),
        "PeriodicOrbit": orbit,
        "PeriodicOrbit (spatial)": spatial_orbit,
        "Stability": orbit.stability,
        "Stability (unstable: NaN rotation number)": stability.stability(
            np.diag([1.0, 1.0, 3.0, 1.0 / 3.0])),
        "SpatialStability": spatial_orbit.stability,
        "SpatialStability (quadruplet: NaN content)": spatial_stability.spatial_stability(
            _quadruplet_monodromy()),
        "Verification": orbits.verify_orbit(orbit.state, orbit.period, MU),
        "Verification (corrected)": orbits.verify_orbit(orbit.state * (1 + 1e-7), orbit.period,
                                                        MU, correct=True),
        "OrbitMatch": symmetric.image_distance(spatial_orbit.state, spatial_orbit.period, MU,
                                               "xz-plane"),
        "ClosestApproach": orbits.closest_approach(prop.trajectory, system="earth-moon",
                                                   times=times),
        "ClosestApproach (no system, no times)": orbits.closest_approach(prop.trajectory, MU),
        "TimoshenkoFrequencies": timoshenko.substitution(0.1, 3),
        "TimoshenkoFrequencies (exact)": timoshenko.exact(0.1, 3),
        "SandwichBeam": sandwich.SandwichBeam(),
        "SandwichFrequencies": sandwich.substitution(3),
        "TwoDofModes": discrete.two_dof(1.0, 2.0, 3.0, 4.0),
        "Modes": discrete.eigen_modes(mass, stiffness),
        "Modes (gyroscopic: complex shapes)": discrete.gyroscopic_eigen_modes(
            mass, gyroscopic, stiffness),
        "Whirl": rotors.rotor(100.0, **ROTOR),
        "CriticalSpeed": campbell.critical_speeds(**ROTOR)[0],
        "CampbellDiagram": campbell.campbell(np.linspace(0.0, 3000.0, 4), **ROTOR,
                                             orders=(1.0, 2.0)),
        **series_orbits,
    }


CASES = ["Propagation", "Propagation (stm, samples)", "Propagation (DOP853)", "BatchPropagation",
         "BatchPropagation (DOP853)", "Crossings", "Crossings (no stm)", "PeriodicOrbit",
         "PeriodicOrbit (spatial)", "Stability", "Stability (unstable: NaN rotation number)",
         "SpatialStability", "SpatialStability (quadruplet: NaN content)", "Verification",
         "Verification (corrected)", "OrbitMatch", "ClosestApproach",
         "ClosestApproach (no system, no times)", "TimoshenkoFrequencies",
         "TimoshenkoFrequencies (exact)", "SandwichBeam", "SandwichFrequencies", "TwoDofModes",
         "Modes", "Modes (gyroscopic: complex shapes)", "Whirl", "CriticalSpeed",
         "CampbellDiagram", "SeriesOrbit", "SeriesOrbit (vertical, sampled)",
         "SeriesOrbit (warned)"]
#: The cases whose maker produces warnings: ``warnings`` is a field, in their JSON.
WARNING_FIELDS = {"SeriesOrbit", "SeriesOrbit (vertical, sampled)", "SeriesOrbit (warned)"}


@pytest.mark.parametrize("name", CASES)
def test_json_round_trip_gives_an_equal_result(instances, name):
    result = instances[name]
    rebuilt = round_trip(result)
    assert type(rebuilt) is type(result)
    assert result_differences(result, rebuilt) == []
    assert json.dumps(rebuilt.to_dict(), allow_nan=False) == json.dumps(result.to_dict(),
                                                                        allow_nan=False)


def test_the_cases_exercise_what_json_loses(instances):
    """NaN, None, complex and integer arrays and nested results all occur above."""
    assert math.isnan(instances["Stability (unstable: NaN rotation number)"].rotation_number)
    assert np.isnan(instances["SpatialStability (quadruplet: NaN content)"]
                    .out_of_plane_content).all()
    assert instances["Verification"].true_orbit is None
    assert isinstance(instances["Verification (corrected)"].true_orbit, orbits.PeriodicOrbit)
    assert instances["Propagation (DOP853)"].error_estimate is None
    assert instances["BatchPropagation"].steps.dtype == np.int64
    assert instances["Modes (gyroscopic: complex shapes)"].shapes.dtype.kind == "c"
    assert instances["Modes"].shapes.dtype.kind == "f"
    assert instances["PeriodicOrbit"].monodromy_eigenvalues.dtype.kind == "c"
    assert instances["TimoshenkoFrequencies (exact)"].rejected.shape == (0,)
    assert instances["SeriesOrbit"].phases is None and instances["SeriesOrbit"].trajectory is None
    assert instances["SeriesOrbit (vertical, sampled)"].trajectory.shape == (8, 6)
    assert len(instances["SeriesOrbit (warned)"].warnings) == 1


def _public_results():
    found = set()
    for module in map(importlib.import_module, MODULES):
        for name, obj in vars(module).items():
            if (isinstance(obj, type) and issubclass(obj, Result) and obj.__module__ ==
                    module.__name__ and not name.startswith("_")):
                found.add(obj)
    return found


def test_every_public_result_of_these_modules_is_round_tripped(instances):
    covered = {type(instances[name]) for name in CASES}
    assert _public_results() - covered == set()


def test_every_result_has_warnings(instances):
    for name in CASES:
        result = instances[name]
        assert isinstance(result.warnings, tuple), name
        if name in WARNING_FIELDS:  # a field, kept in the JSON as a list of str
            assert round_trip(result).warnings == result.warnings, name
            assert result.to_dict()["warnings"] == list(result.warnings), name
        else:  # no source of warnings: not a field, not in to_dict
            assert result.warnings == (), name
            assert "warnings" not in result.to_dict(), name
    assert instances["SeriesOrbit (warned)"].warnings[0].startswith("amplitude 0.3: predicted")


def test_plots_share_one_signature(instances):
    drawable = {cls for cls in _public_results() if hasattr(cls, "plot")}
    assert drawable == {campbell.CampbellDiagram, orbits.SeriesOrbit}
    for cls in drawable:
        params = list(inspect.signature(cls.plot).parameters.values())
        assert [p.name for p in params] == ["self", "ax"] and params[1].default is None
    pytest.importorskip("matplotlib")
    ax = instances["CampbellDiagram"].plot()
    assert ax.figure is not None and len(ax.lines) > 0
    axes = round_trip(instances["SeriesOrbit (vertical, sampled)"]).plot()
    assert len(axes) == 3 and all(len(a.lines) == 4 for a in axes)  # orbit, L4, primaries


# The comparison itself: each of these differences must be seen.

def test_result_differences_sees_dtype_bits_nan_and_kind():
    a = np.array([1.0, np.nan, 0.0])
    assert result_differences(a, a.copy()) == []
    assert result_differences(a, np.array([1.0, np.nan, -0.0])) == ["value"]
    assert result_differences(a, a.astype(complex)) == ["value"]
    assert result_differences(a, np.array([1.0, 2.0, 0.0])) == ["value"]
    assert result_differences(a, a[None]) == ["value"]
    assert result_differences(math.nan, float("nan")) == []
    assert result_differences(np.float64(2.0), 2.0) == []
    assert result_differences(2, 2.0) == ["value"]
    assert result_differences(None, math.nan) == ["value"]
    assert result_differences((1.0,), [1.0]) == ["value"]
    complex_nan = np.array([complex(np.nan, 1.0)])
    assert result_differences(complex_nan, complex_nan.copy()) == []


def test_a_wrong_kind_breaks_the_round_trip(instances):
    """Rebuilding Stability with its complex multipliers declared a float array (the default)
    or a float rotation number declared ``float | None`` is caught."""
    st = instances["Stability (unstable: NaN rotation number)"]

    @dataclasses.dataclass(frozen=True)
    class FloatMultipliers(Result):
        index: float
        rotation_number: float
        on_unit_circle: bool
        multipliers: np.ndarray

    @dataclasses.dataclass(frozen=True)
    class OptionalRotation(Result):
        index: float
        rotation_number: float | None
        on_unit_circle: bool
        multipliers: np.ndarray = array_field(complex)

    data = json.loads(json.dumps(st.to_dict(), allow_nan=False))
    wrong = FloatMultipliers.from_dict(data)
    assert wrong.multipliers.shape == (2, 2)
    assert result_differences(st, stability.Stability(**vars(wrong))) == ["multipliers"]
    wrong = OptionalRotation.from_dict(data)
    assert result_differences(st, stability.Stability(**vars(wrong))) == ["rotation_number"]


def test_an_unsampled_series_orbit_needs_its_optional_arrays(instances):
    """Declared plain arrays, the missing samples of an unsampled orbit come back as NaN
    arrays instead of None."""
    orbit = instances["SeriesOrbit"]

    @dataclasses.dataclass(frozen=True)
    class PlainArrays(Result):
        mass_ratio: float
        amplitude: float
        frequency: float
        period: float
        state: np.ndarray
        jacobi_constant: float
        phases: np.ndarray = None
        trajectory: np.ndarray = None
        warnings: tuple[str, ...] = ()
        defect: float = math.nan

    wrong = PlainArrays.from_dict(json.loads(json.dumps(orbit.to_dict(), allow_nan=False)))
    assert np.isnan(wrong.phases)
    assert result_differences(orbit, orbits.SeriesOrbit(**vars(wrong))) == ["phases",
                                                                           "trajectory"]


def test_from_dict_names_missing_fields_and_ignores_derived_keys():
    with pytest.raises(orbits.InputError, match="lacks multipliers"):
        stability.Stability.from_dict({"index": 0.5, "rotation_number": 0.1,
                                       "on_unit_circle": True})
    with pytest.raises(orbits.InputError, match="mass_ratio"):
        orbits.PeriodicOrbit.from_dict({"state": [0.0] * 4})
    with pytest.raises(orbits.InputError, match="lacks mass_ratio$"):
        data = orbits.build_model(MU, "long", 3).orbit(0.001).to_dict()
        orbits.SeriesOrbit.from_dict({k: v for k, v in data.items() if k != "mass_ratio"})
    beam = sandwich.SandwichBeam.from_dict({**sandwich.SandwichBeam().to_dict(), "extra": 1})
    assert results.results_equal(beam, sandwich.SandwichBeam())


def test_family_json_round_trip_gives_an_equal_family():
    # the vertical family passes its 1/4 resonance at about member 16: members, a located
    # bifurcation (with its tangent) and the parameters all come back equal
    from orbits.continuation import follow_spatial_family, vertical_seed
    from orbits.continuation.family import Family

    mu = 0.012150585609624
    fam = follow_spatial_family(mu, "vertical", *vertical_seed(mu, 0.05), count=20, step=0.05)
    assert fam.bifurcations and fam.members
    rebuilt = round_trip(fam)
    assert result_differences(fam, rebuilt) == []
    assert isinstance(rebuilt, Family) and rebuilt.bifurcations[0].tangent.shape == (7,)
    # and the comparison sees a changed member
    moved = json.loads(json.dumps(fam.to_dict(), allow_nan=False))
    moved["members"][3]["x"] += 1e-15
    assert result_differences(fam, Family.from_dict(moved)) != []
