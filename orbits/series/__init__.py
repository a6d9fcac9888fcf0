"""The series engine: force expansion about L4 -> invariant relations of the slaves as
polynomials of the master's coordinate and velocity -> reduced (Duffing-like) equation ->
Lindstedt-Poincare series -> the series model and the verdict on each orbit.

:mod:`.relations` is the one relation engine over a chosen master mode (long, short or
vertical), :mod:`.models` the one model class built on it; :mod:`.verdict` holds the orbit
result and its predicted closure error; :mod:`.symbolic` and :mod:`.symbolic_vertical` are
exact sympy derivations of the low orders, for checking.
"""
