"""The spatial data products of ``orbits data``, computed for
:func:`orbits.products.data.generate_data`, which writes them with the planar ones as one group.

``earth-moon_vertical_convergence.csv``
    Order-convergence table of the vertical series
    (:func:`orbits.products.studies.convergence_sweep` with the correction against the true
    orbit).
``earth-moon_vertical_third_order.csv``
    The degree-<=3 coefficients of the vertical relations ``xi, eta, xi', eta' = P1..P4(zeta,
    zeta')`` and of the reduced equation ``zeta'' = g(zeta, zeta')`` from the numeric engine
    (:mod:`orbits.series.relations`) beside the sympy closed forms
    (:func:`orbits.series.symbolic_vertical.third_order_numeric`).
``earth-moon_vertical_family.csv``, ``earth-moon_axial_family.csv``
    The vertical family from its series orbit, continued through its branch point, and the
    axial family emanating from that branch point (:func:`orbits.continuation.switch_branch`,
    :mod:`orbits.continuation.axial`) up to the pitchfork where it reaches the L1 halo family;
    JPL catalogue layout (:mod:`orbits.continuation.family`).
``earth-moon_bifurcations.csv``
    The bifurcations located along the long and short families (the runs of their family files,
    to their first bifurcation or resonance q <= 4), the vertical family and the axial family
    (with the pitchfork where it ends).
"""


from .. import continuation
from . import studies
from ..plumbing import files
from ..plumbing.results import csv_text
from ..series.polynomials import monomials

#: The axial family's data product.
AXIAL_FILE = "earth-moon_axial_family.csv"
VERTICAL_THIRD_ORDER_COLUMNS = ("relation", "i", "j", "coefficient", "sympy", "difference")
_RELATIONS = ("P1 (xi)", "P2 (eta)", "P3 (xi')", "P4 (eta')")


def vertical_third_order_text(mass_ratio, command, parameters):
    """CSV text of the third-order vertical coefficients, numeric engine beside sympy."""
    from ..series.symbolic_vertical import third_order_numeric  # sympy only here
    from ..series.models import build_vertical_model

    rel = build_vertical_model(mass_ratio, 3).relations
    sym = third_order_numeric(mass_ratio)
    rows = []
    for name, numeric, closed in [*zip(_RELATIONS, rel.p, sym["P"]), ("g", rel.g, sym["g"])]:
        for degree in (1, 2, 3):
            for i, j in monomials(degree):
                value, check = float(numeric[i, j]), float(closed.get((i, j), 0.0))
                rows.append([name, i, j, value, check, value - check])
    header = files.provenance_header(
            "3rd-order vertical relations and reduced equation of L4 (orbits.products.data)", command,
            parameters,
            [f"mass_ratio={mass_ratio!r}; s = zeta = z, v = zeta' (synodic time); xi, eta on "
             "the principal axes at L4 (orbits.model.spatial, tangential master axis)",
             "relation Pk: coordinate = sum c s^i v^j; g: zeta'' = sum c s^i v^j",
             "coefficient: numeric engine (orbits.series.relations); sympy: closed forms of "
             "orbits.series.symbolic_vertical.third_order_numeric; difference = coefficient - sympy"])
    return csv_text(header, VERTICAL_THIRD_ORDER_COLUMNS, rows)


def spatial_families(mass_ratio, params, progress=None):
    """(vertical, axial) Family results for the data products."""
    mu = mass_ratio
    state, period = continuation.vertical_seed(mu, params["vertical_seed_amplitude"],
                                               params["vertical_seed_order"])
    vertical = continuation.follow_spatial_family(
        mu, "vertical", state, period, count=params["vertical_count"],
        step=params["spatial_step"], max_resonance_order=params["max_resonance_order"],
        progress=progress)
    points = [k for k, b in enumerate(vertical.bifurcations) if b.q == 1]
    if not points:
        from ..plumbing.errors import NumericalFailure
        raise NumericalFailure(f"the vertical family has no branch point in "
                               f"{len(vertical.members)} members ({vertical.stop_reason})")
    branch = continuation.switch_branch(vertical, points[0], step=params["branch_step"],
                                        count=params["branch_count"], family="axial",
                                        max_resonance_order=params["max_resonance_order"],
                                        progress=progress)
    return vertical, branch


def spatial_texts(mass_ratio, params, command, system, planar):
    """{file name: text} of the five spatial products (see the module docs); ``planar``: the
    long and short families of the family files, whose bifurcations are listed."""
    mu = mass_ratio
    rows = studies.convergence_sweep(mu, "vertical", params["vertical_orders"],
                                     params["vertical_amplitudes"], correct=True)
    sweep = dict(system=system, mass_ratio=mu, families="vertical",
                 orders="|".join(map(str, params["vertical_orders"])),
                 amplitudes="|".join(map(repr, params["vertical_amplitudes"])), correct=True)
    vertical, branch = spatial_families(mu, params)
    seed = (f"seed: order-{params['vertical_seed_order']} vertical series orbit at z-amplitude "
            f"{params['vertical_seed_amplitude']!r}")
    return {
        "earth-moon_vertical_convergence.csv": studies.convergence_csv_text(rows, command, sweep),
        "earth-moon_vertical_third_order.csv": vertical_third_order_text(
            mu, command, dict(system=system, mass_ratio=mu, order=3)),
        "earth-moon_vertical_family.csv": continuation.family_csv_text(
            vertical, command=f"{command} ({seed})"),
        AXIAL_FILE: continuation.family_csv_text(
            branch, command=f"{command} (the axial family, from the vertical family's first "
                            f"branch point)"),
        "earth-moon_bifurcations.csv": continuation.bifurcations_csv_text(
            [*planar, vertical, branch], command=command),
    }
