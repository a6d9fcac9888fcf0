"""The series engine: force expansion about L4 -> invariant relations of the slaves as
polynomials of the master's coordinate and velocity -> reduced (Duffing-like) equation ->
Lindstedt-Poincare series -> the series model and the verdict on each orbit.

:mod:`.expansion` is the one force expansion (in space, or on its invariant plane z = 0);
:mod:`.modes` the table of master modes (long, short, vertical) and their linear part,
:mod:`.homological` the degree-by-degree solve on the circle and :mod:`.relations` the one
relation engine built on them; :mod:`.models` is the one model class; :mod:`.verdict` holds the
orbit result and its predicted closure error; :mod:`.symbolic` and :mod:`.symbolic_vertical`
are exact sympy derivations of the low orders, for checking.

Several masters (quasi-periodic tori): :mod:`.graded` holds the truncated polynomials in 2m
complex variables, :mod:`.torus_relations` the invariant manifold of m master modes and the
reduced m-DOF equations, :mod:`.torus_lindstedt` the Lindstedt-Poincare series in m
frequencies, :mod:`.torus` the built torus model.
"""
