"""The sympy closed forms at third order against the numeric relation engine.

The closed forms are evaluated at force coefficients derived independently of the package
(tests/reference/l4_expansion.py: sympy derivatives of the written-out potential at L4, in
principal axes found there), so the comparison covers the engine's force expansion and
principal frame as well as its relation solve.
"""

import numpy as np
import pytest

from orbits.series import symbolic
from orbits.series.expansion import force_expansion
from orbits.series.homological import homological_matrix
from orbits.series.relations import build_relations
from reference import l4_expansion


@pytest.mark.parametrize("family", ["long", "short"])
@pytest.mark.parametrize("master", ["tangential", "radial"])
def test_closed_forms_match_numeric_engine(mass_ratio, family, master):
    exp = force_expansion(mass_ratio, 3, master)
    rel = build_relations(exp, family, 3)
    closed = symbolic.third_order_numeric(l4_expansion.planar_arrays(mass_ratio, master, 3),
                                          family)
    # a float64 solve loses about eps * condition: 1e-12 or better except for the radial master
    # on the long family, whose degree-3 system has a condition number up to 1e6 (mu = 0.001);
    # the engine's force coefficients differ from the reference's by a few ulps, which the
    # same condition number amplifies no more (largest error 0.07 of this tolerance)
    w2 = rel.frequency ** 2
    a = rel.f1[0, 1]
    condition = max(np.linalg.cond(homological_matrix(n, w2, a, exp.k2)) for n in (2, 3))
    tol = max(1e-12, 1e-15 * condition)
    for name, arr in (("F1", rel.f1), ("F2", rel.f2), ("g", rel.g)):
        table = closed[name]
        for i in range(4):
            for j in range(4 - i):
                value = table.get((i, j), 0.0)
                assert arr[i, j] == pytest.approx(value, rel=tol, abs=tol)


def test_closed_forms_are_in_the_papers_symbols():
    sym = symbolic.third_order_relations()
    names = {s.name for expr in sym["coefficients"].values() for s in expr.free_symbols}
    assert {"k1", "k2", "omega", "a", "alpha_20", "beta_11"} <= names
    assert all(n[0] in "kaobpq" for n in names)
