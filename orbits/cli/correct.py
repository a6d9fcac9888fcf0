"""``orbits correct``: correct an initial state and period into a periodic orbit.

Gauss-Newton differential correction with the state transition matrix, a phase condition
(Poincare section through the guess normal to the flow, or the symmetry of --symmetry) and
the Jacobi constant or the period held fixed; planar and spatial states alike.  Synodic barycentric frame; --state and --period are read, and 'state', 'period'
and 'monodromy' (D M D^-1, D = diag(L, L, V, V)) written, in --units (default nondimensional:
one synodic period is 2 pi), with the nondimensional 'state_nd' and 'period_nd' beside them;
the Jacobi constant (--jacobi-constant too), errors and eigenvalues are nondimensional.  The
JSON has 'state', 'period', 'jacobi_constant', 'closure_error' (|X(T) - X0| / |X0 - X_L4|),
'iterations', 'shooting', 'threshold' (the residual threshold met: --tol raised to four
times 'closure_noise', the measured integration noise), 'monodromy_eigenvalues' as [re, im] pairs ordered by distance from 1 (the trivial
pair first), 'stability_index' nu = (trace M - 2)/2, 'rotation_number' theta/2pi of the
nontrivial pair (null off the unit circle), 'monodromy', 'residuals' and 'mass_ratio'.
Non-convergence exits with status 1.
"""

import math

from ..plumbing.cli import Report, add_json, finite_float, int_option, number_list
from .common import add_mass_ratio, add_units, mass_ratio_of, units_of


def add_arguments(p):
    from ..periodic import FIXES, MAX_ITERATIONS

    add_mass_ratio(p)
    p.add_argument("--state", required=True, type=number_list("--state", (4, 6)),
                   metavar="X Y [Z] VX VY [VZ]",
                   help="initial guess, synodic state (x, y, vx, vy) or spatial (x, y, z, vx, "
                        "vy, vz) in --units")
    p.add_argument("--period", required=True,
                   type=finite_float("--period", low=0.0, low_open=True),
                   metavar="T", help="period guess T > 0 in --units (nondimensional: 2 pi per "
                                     "synodic period)")
    p.add_argument("--fix", choices=FIXES, default="jacobi",
                   help="hold the Jacobi constant (default) or the period fixed")
    p.add_argument("--symmetry", choices=("z", "xz-plane", "x-axis"),
                   help="shoot over half the period under a symmetry: z (z -> -z, spatial; "
                        "phase vz = 0), or the fixed set of a reversing symmetry (xz-plane: "
                        "y = vx = vz = 0; x-axis: y = z = vx = 0, spatial); default: the full "
                        "period with the phase section through the guess")
    p.add_argument("--jacobi-constant", type=finite_float("--jacobi-constant"), metavar="C",
                   help="target Jacobi constant with --fix jacobi, nondimensional in every "
                        "--units (default: that of --state)")
    p.add_argument("--tol", type=finite_float("--tol", low=0.0, high=1e-8, low_open=True),
                   default=1e-11,
                   help="convergence threshold on the relative residual, 0 < tol <= 1e-8 "
                        "(default 1e-11)")
    p.add_argument("--max-iterations", type=int_option("--max-iterations", high=MAX_ITERATIONS,
                                                       why="Newton converges in a few"),
                   default=25, help="maximum Newton updates (default 25)")
    add_units(p)
    add_json(p)


def run(args):
    from ..periodic import correct_orbit
    from ..plumbing.errors import InputError

    mu = mass_ratio_of(args)
    un = units_of(args)
    if args.jacobi_constant is not None and args.fix != "jacobi":
        raise InputError("--jacobi-constant applies to --fix jacobi only (with --fix period the "
                         "period is held and the Jacobi constant follows)")
    state = un.state_from(args.state)
    period = un.from_("time", args.period)
    if args.symmetry in ("z", "x-axis") and len(state) != 6:
        raise InputError(f"--symmetry {args.symmetry} needs a spatial --state (six numbers), "
                         f"got {len(state)}")
    orbit = correct_orbit(state, period, mu, fix=args.fix, jacobi_constant=args.jacobi_constant,
                          tol=args.tol, max_iterations=args.max_iterations,
                          symmetry=args.symmetry)
    st = orbit.stability
    spatial = len(state) == 6
    payload, lines = _common(mu, un, args.fix, orbit,
                             "spatial periodic orbit" if spatial else "periodic orbit")
    if spatial:
        payload.update(monodromy_eigenvalues=st.multipliers, stability_indices=st.indices,
                       in_plane_index=st.in_plane_index,
                       out_of_plane_index=st.out_of_plane_index)
        lines.append(
            "stability indices " + ", ".join(f"{complex(v).real:.12g}" for v in st.indices)
            + (f" (in-plane {st.in_plane_index:.12g}, out-of-plane "
               f"{st.out_of_plane_index:.12g})"
               if math.isfinite(st.in_plane_index) and math.isfinite(st.out_of_plane_index)
               else ""))
        return Report(payload, lines)
    payload.update(monodromy_eigenvalues=orbit.monodromy_eigenvalues,
                   stability_index=st.index, rotation_number=st.rotation_number)
    lines += [
        f"stability index {st.index:.12g}"
        + ("" if math.isnan(st.rotation_number) else
           f", rotation number {st.rotation_number:.12g}"),
        "monodromy eigenvalues " + ", ".join(f"{v.real:.12g}{v.imag:+.12g}j"
                                             for v in orbit.monodromy_eigenvalues),
    ]
    return Report(payload, lines)


def _common(mu, un, fix, orbit, kind):
    """The payload and lines every corrected orbit has, planar or spatial."""
    payload = {
        "mass_ratio": mu, "units": un.describe(), "frame": "synodic", "fix": fix,
        "state": un.state_to(orbit.state), "state_nd": orbit.state,
        "period": un.to("time", orbit.period), "period_nd": orbit.period,
        "jacobi_constant": orbit.jacobi_constant,
        "closure_error": orbit.closure_error, "iterations": orbit.iterations,
        "shooting": orbit.shooting, "threshold": orbit.threshold,
        "closure_noise": orbit.closure_noise,
        "monodromy": un.matrix_to(orbit.monodromy), "residuals": list(orbit.residuals),
    }
    lines = [
        f"{kind}, mu = {mu!r}, {orbit.iterations} iterations, "
        f"closure error {orbit.closure_error:.3e} (converged: residual "
        f"{orbit.residuals[-1]:.3e} <= threshold {orbit.threshold:.3e})",
        "state" + ("" if un.name == "nd" else f" ({un.name})") + " = "
        + " ".join(f"{v:.17g}" for v in un.state_to(orbit.state)),
        f"period {un.to('time', orbit.period):.17g}{un.label('time')}, Jacobi constant "
        f"{orbit.jacobi_constant:.17g}",
    ]
    return payload, lines
