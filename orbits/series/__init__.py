"""The series engine: force expansion about L4 -> invariant relations of the slaves as
polynomials of the master's coordinate and velocity -> reduced (Duffing-like) equation ->
Lindstedt-Poincare series -> the series model and the verdict on each orbit.

:mod:`.planar` builds the long- and short-period families, :mod:`.vertical` the vertical one;
:mod:`.verdict` holds the shared orbit result and its predicted closure error; :mod:`.symbolic`
and :mod:`.symbolic_vertical` are exact sympy derivations of the low orders, for checking.
"""
