"""The models' energies and reduced equations re-derived with sympy from the displacement
fields, against the matrices and relations the package uses."""

import numpy as np
import sympy as sp

from linear_modes import sandwich, timoshenko

x, z, t = sp.symbols("x z t", real=True)
k, s, lam = sp.symbols("k s lambda", real=True)


def second_variation(density, fields):
    """Hessian of a quadratic density in the amplitudes (p, g) of the fields."""
    p, g = sp.symbols("p g", real=True)
    expr = sp.expand(density.subs(fields(p, g)).doit())
    return sp.Matrix(2, 2, lambda i, j: sp.diff(expr, [p, g][i], [p, g][j]))


def sandwich_energies():
    e, gxz, rf, rc, hf, hc = sp.symbols("E G rho_f rho_c h_f h_c", positive=True)
    w = sp.Function("w")(x, t)
    th = sp.Function("theta")(x, t)
    wx = sp.diff(w, x)
    layers = [  # (u, z range, density, modulus role)
        (-hc / 2 * th - (z - hc / 2) * wx, (hc / 2, hc / 2 + hf), rf, "face"),
        (-z * th, (-hc / 2, hc / 2), rc, "core"),
        (hc / 2 * th - (z + hc / 2) * wx, (-hc / 2 - hf, -hc / 2), rf, "face"),
    ]
    kin = pot = 0
    for u, (lo, hi), rho, role in layers:
        kin += sp.integrate(rho * (sp.diff(u, t) ** 2 + sp.diff(w, t) ** 2), (z, lo, hi)) / 2
        if role == "face":
            pot += sp.integrate(e * sp.diff(u, x) ** 2, (z, lo, hi)) / 2
        else:
            gamma = sp.diff(u, z) + wx
            pot += sp.integrate(gxz * gamma ** 2, (z, lo, hi)) / 2
    return (e, gxz, rf, rc, hf, hc), w, th, kin, pot


def test_sandwich_energies_give_appendix_b_and_the_ratio_relation():
    syms, w, th, kin, pot = sandwich_energies()
    beam = sandwich.SandwichBeam()
    values = dict(zip(syms, [beam.youngs_modulus, beam.core_shear_modulus, beam.face_density,
                             beam.core_density, beam.face_thickness, beam.core_thickness]))
    n = 3
    kn = n * np.pi / beam.length

    # amplitudes of w = p sin(kx) cos(t), theta = g cos(kx) cos(t); average over x and t
    def fields(p, g):
        return {w: p * sp.sin(k * x) * sp.cos(t), th: g * sp.cos(k * x) * sp.cos(t)}

    def averaged(density):
        # Hessian in (p, g), averaged over one wavelength and one period
        hess = second_variation(density, fields)
        return hess.applyfunc(lambda f: sp.integrate(f, (x, 0, 2 * sp.pi / k), (t, 0, 2 * sp.pi))
                              * k / (4 * sp.pi ** 2))

    mass, stiff = averaged(kin), averaged(pot)
    mass = np.array(mass.subs(values).subs(k, kn), dtype=float)
    stiff = np.array(stiff.subs(values).subs(k, kn), dtype=float)
    m_pkg, k_pkg = sandwich.ritz_matrices(n, beam)
    idx = [n - 1, 2 * n - 1]
    # package: integrals over [0, L] give L/2; sympy: x- and t-averages give 1/2 * 1/2
    np.testing.assert_allclose(mass * 2 * beam.length, m_pkg[np.ix_(idx, idx)], rtol=1e-12)
    np.testing.assert_allclose(stiff * 2 * beam.length, k_pkg[np.ix_(idx, idx)], rtol=1e-12)

    # the w row with g = lambda k p is the transverse balance that defines lambda
    mass_sym, stiff_sym = sp.Matrix(mass * 4), sp.Matrix(stiff * 4)
    row = (stiff_sym - s * mass_sym) @ sp.Matrix([1, lam * kn])
    lam_w = sp.solve(sp.Eq(row[0], 0), lam)[0]
    for omega in (1000.0, 5000.0):
        ours = sandwich.core_rotation_ratio(beam, n, omega)
        assert abs(float(lam_w.subs(s, omega ** 2)) - ours) <= 1e-12 * max(1.0, abs(ours))


def test_timoshenko_reduced_equation_factorises():
    # units L = rho A = E I = 1; r2 = I/(A L^2), e = E/(kappa G)
    r2, e, b = sp.symbols("r2 e beta", positive=True)
    lam_22 = -s * r2 * e / b ** 2                       # Eq. (22) with kappa
    eq18 = (-s - r2 * b ** 2 * s * (1 + lam) ** 2 + b ** 4 * (1 + lam) ** 2
            + lam ** 2 * b ** 2 / (r2 * e))
    rotational = lam / (r2 * e) + (1 + lam) * (b ** 2 - r2 * s)
    factorised = ((1 + lam) * b ** 2 * rotational).subs(lam, lam_22)
    assert sp.simplify(eq18.subs(lam, lam_22) - factorised) == 0
    # eliminating lambda from the rotational equation gives the exact frequency equation
    freq = sp.expand(sp.numer(sp.together(rotational.subs(lam, lam_22))))
    exact_eq = r2 ** 2 * e * s ** 2 - (1 + r2 * b ** 2 * (1 + e)) * s + b ** 4
    assert sp.simplify(freq / exact_eq).is_constant()
    # and the package's roots are its roots
    res = timoshenko.exact(0.3, 3, 0.9, 0.2)
    vals = {r2: 0.09 / 12, e: 2 * 1.2 / 0.9, b: 2 * sp.pi}
    poly = sp.Poly(exact_eq.subs(vals), s)
    roots = sorted(float(rt) for rt in poly.nroots())
    np.testing.assert_allclose(np.array(roots) ** 0.25,
                               [res.frequencies[1], res.second_spectrum[1]], rtol=1e-12)
