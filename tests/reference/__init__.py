"""Independent references for the tests, written once, out of the package's code.

Nothing here imports ``orbits`` or ``linear_modes``: each function is written from the
equations (cited in its docstring), so a test that compares the package with it compares two
derivations, not the code with itself.

Modules
-------
cr3bp
    The CR3BP vector field, planar and spatial, with its variational equations, the Jacobi
    constant, L4 and its characteristic equation, and a scipy integration of them.
closed_forms
    Kepler's two-body motion, the Duffing oscillator's Lindstedt frequency, the Timoshenko
    beam's frequency equation.
l4_expansion
    Taylor coefficients of the effective potential and forces about L4 in the principal-axis
    frame, by sympy from the written-out potential (the inputs of the third-order closed forms).
"""

#: Earth-Moon mass ratio of JPL's three-body periodic-orbit catalogue (typed here from the
#: catalogue, not taken from the package).
EARTH_MOON = 0.012150585609624
#: Routh's critical mass ratio (1 - sqrt(23/27)) / 2 (Routh 1875).
ROUTH = 0.5 * (1.0 - (23.0 / 27.0) ** 0.5)
