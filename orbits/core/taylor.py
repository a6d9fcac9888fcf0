"""The adaptive-order Taylor method (Jorba & Zou 2005), generic in the field.

The single-state stepper is generated LLVM code (:mod:`orbits.core.generated.stepper`, one
function for every model and width, compiled once per host, called by
:mod:`orbits.core.single`); the stepper on SIMD lanes (:mod:`orbits.core.lanes`) is numba.

Method
------
At each step the Taylor coefficients ``X[:, k] = x^(k)(t) / k!`` of the solution through the
current state are computed to order ``p`` by automatic differentiation (the kernel generated
from the model's equations, :mod:`orbits.core.generated`).  Order and step follow Jorba & Zou
(Experiment. Math. 14, 2005, Sec. 3.2), with heyoka's safety factor:

* ``eps = atol`` if ``rtol * |x|_inf <= atol`` (absolute mode, scale 1), else ``eps = rtol``
  (relative mode, scale ``|x|_inf``); order ``p = ceil(-ln(eps) / 2 + 1)``.  Here ``x`` is the
  vector in the field's coordinates (centred on ``origin``: for the CR3BP, on L4), so ``rtol``
  is relative to the distance from L4;
* radius ``rho = min((scale / |X[:, p-1]|_inf)^(1/(p-1)), (scale / |X[:, p]|_inf)^(1/p))`` and
  step ``h = rho exp(-2 - 0.7 / (p - 1))``, so the terms decay like ``e^{-2k}`` and the first
  neglected one is about ``eps * scale``.  Every step is accepted (no rejections).

All components (the STM included) enter the norms.  The step ends are summed with
compensated (TwoSum) addition for both the time and the state: the low parts are carried in
``ct`` and ``comp`` so that rounding does not accumulate over long arcs; the field is
evaluated at the rounded state.

Coordinates: the field works in coordinates centred on ``origin`` (a double-double), which the
stepper subtracts from the initial state and the event plane, and adds back to every output
(samples, crossings, final state) with one rounding; the collision guard uses the caller's
coordinates.  Centred on L4, the state near L4 is held to ulp(|d|), not ulp(0.5), and the
field's rounding is relative to |d| (:mod:`orbits.model.equations`).

Dense output and events
-----------------------
Samples inside a step are the Taylor polynomial of that step evaluated at ``tau = t_s - t``.
An event is a crossing of ``y[c] = value`` (``c = ev_comp``) with sign change between the
ends of a step; its time is the root of the step's polynomial, found by safeguarded Newton
iteration to a relative width of a few ulp in ``tau``.  Two crossings inside one step (a
graze) are not detected.  ``ev_dir`` = +1 / -1 keeps only crossings where ``y[c]`` increases /
decreases with time, 0 keeps both; the run stops (status SUCCESS) at the ``ev_max``-th kept
crossing, whose time and state become the result.

Error estimate
--------------
The kernel returns ``sum over steps of (|X[:, p]| |h|^p (|h| / rho) + eps_mach (4 |delta| +
2 |x|))`` plus ``eps_mach |x_end|`` (caller's coordinates): per step the estimated next Taylor
term (truncation), the rounding of the increment ``delta`` and that of the field evaluated at
the rounded (centred) state ``x``, summed linearly.  The linear sum stands for the linear
growth of rounding errors along the track of a stable orbit (an energy error becomes a phase
drift): measured against heyoka in quadruple precision on L4 orbits (Earth-Moon to Sun-Earth,
T from 6 to 1400, ``python benchmarks/bench_honesty.py``), it is 0.4 to 34 times the true
error (the large ratios on short arcs, where the truncation term dominates and is
pessimistic; the smallest on T ~ 1400).  Without the ``2 |x|`` term it would underestimate
the error of long arcs.  It does not model exponential growth: on unstable arcs or close
approaches the error can be larger.
"""

import math


def order_for(tol):
    """Jorba-Zou order for a tolerance: ceil(-ln(tol) / 2 + 1), at least 2."""
    return max(2, math.ceil(-math.log(tol) / 2.0 + 1.0))
