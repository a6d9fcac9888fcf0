"""``orbits propagate``: propagate a state of the CR3BP forward in time.

The input --state is synodic barycentric (primaries at (-mu, 0) and (1-mu, 0)); it, --time,
--min-radius and a numeric --collision-radius are read in --units (default nondimensional:
distance 1, mean motion 1, so one synodic period is 2 pi).  The outputs are in --frame (default
synodic) and --units: the JSON has the final 'state' and 'initial_state', 'time', 'steps',
'rejected', 'evaluations', the Jacobi constant of the initial state 'jacobi_constant' and
'jacobi_drift' = C(final) - C(initial) (both nondimensional), 'units', 'frame' and the
nondimensional synodic 'state_nd', 'initial_state_nd', 'time_nd'; with --samples also 'times'
and 'trajectory' (and --csv writes them with a provenance header), with --stm also 'stm' (in
--frame and --units: D Phi D^-1, D = diag(L, L, V, V)); with --samples or --collision-radius
'closest_approach' to each primary.  --collision-radius physical stops at an impact on either
body of the catalogue system (its radii, see 'orbits systems').  Exit status 2 for invalid
input, 1 for a numerical failure (step limit, step underflow, approach to a primary, impact,
overflow).
"""

import argparse

import numpy as np

from ..model import cr3bp
from ..plumbing.cli import Report, add_json, check_outputs, finite_float, int_option, number_list
from ..plumbing.errors import InputError, NumericalFailure
from .common import (add_frame, add_mass_ratio, add_tolerances, add_units, approach_lines,
                     approach_payload, check_csv_needs_samples, command_text, frame_of,
                     mass_ratio_of, system_of, trajectory_csv, units_of)

#: Largest number of samples (memory: 20 doubles a sample with the STM).
MAX_SAMPLES = 1_000_000
#: Largest step budget: about a minute of integration at the default tolerance.
MAX_STEPS = 100_000_000
#: Dense-output samples on which --collision-radius checks the distances between step ends
#: (besides the step-end guard of the integrator, see _propagate).
CHECK_SAMPLES = 4001


def _collision_option(text):
    if text == "physical":
        return text
    try:
        return finite_float("--collision-radius", low=0.0, low_open=True)(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(
            f"--collision-radius must be 'physical' or a radius > 0, got {text!r}") from None


def add_arguments(p):
    from ..integrate import DEFAULT_MAX_STEPS, DEFAULT_MIN_RADIUS

    add_mass_ratio(p)
    p.add_argument("--state", required=True, type=number_list("--state", (4, 6)),
                   metavar="X Y [Z] VX VY [VZ]",
                   help="initial synodic barycentric state, planar (x, y, vx, vy) or spatial "
                        "(x, y, z, vx, vy, vz), in --units")
    p.add_argument("--time", required=True, type=finite_float("--time", low=0.0), metavar="T",
                   help="duration T >= 0 in --units (nondimensional: 2 pi per synodic period)")
    add_tolerances(p, 1e-12)
    p.add_argument("--samples", type=int_option("--samples", low=2, high=MAX_SAMPLES,
                                                why="memory"), metavar="N",
                   help="also report the states at N equally spaced times from 0 to T "
                        f"(2 <= N <= {MAX_SAMPLES})")
    p.add_argument("--csv", metavar="PATH",
                   help="write the --samples trajectory (t, x, y, [z,] vx, vy[, vz] in --frame "
                        "and --units, '#' provenance lines) to this file")
    p.add_argument("--stm", action="store_true",
                   help="also integrate the state transition matrix (row-major in JSON)")
    p.add_argument("--max-steps", type=int_option("--max-steps", high=MAX_STEPS, why="time"),
                   default=DEFAULT_MAX_STEPS,
                   help=f"maximum accepted steps (default {DEFAULT_MAX_STEPS})")
    p.add_argument("--min-radius", type=finite_float("--min-radius", low=0.0),
                   help="numerical guard: stop when closer than this to a primary, a length in "
                        f"--units (default {DEFAULT_MIN_RADIUS:g} nondimensional; 0 disables)")
    p.add_argument("--collision-radius", type=_collision_option, metavar="physical|R",
                   help="stop with exit 1 at an impact: 'physical' uses the radius of each body "
                        "of the catalogue --system, a number R (a length in --units) the same "
                        "radius for both primaries")
    add_units(p)
    add_frame(p)
    add_json(p)


def _collision_radii(args, un, system):
    """(primary, secondary) collision radii, nondimensional, or None."""
    if args.collision_radius is None:
        return None
    if args.collision_radius == "physical":
        if system is None:
            raise InputError("--collision-radius physical needs a catalogue --system (the body "
                             "radii); with --mass-ratio give a radius")
        return system.radius_primary, system.radius_secondary
    r = un.from_("length", args.collision_radius)
    return r, r


def _distances(state, mu):
    pos = np.array(state[:len(state) // 2], float)
    pos[0] += mu
    d1 = float(np.linalg.norm(pos))
    pos[0] -= 1.0
    return d1, float(np.linalg.norm(pos))


def _check_impact(distances, times, radii, un, system):
    """NumericalFailure naming the body when its distance (at its time) is within its
    radius."""
    for which, d, t, r in zip(("primary", "secondary"), distances, times, radii):
        if d <= r:
            body = which if system is None else getattr(system, which)
            when = "" if t is None else f" at t = {un.to('time', t):.12g}{un.label('time')}"
            raise NumericalFailure(
                f"impact on the {body}{when}: distance {un.to('length', d):.9g}"
                f"{un.label('length')} from its centre, within its radius "
                f"{un.to('length', r):.9g}{un.label('length')}", body=body, distance=d,
                time=t)


def _propagate(run_one, state, duration, mu, kwargs, radii, guard, un, system):
    """Propagate; with collision radii the integrator's single ``min_radius`` guard is set
    first to the larger radius (every step end within it of either body stops), and if it
    stopped near the smaller body outside that body's radius (no impact) again with the smaller
    one, so that every step end inside a body is an impact; the distances between step ends
    are checked afterwards on the dense output (:func:`orbits.model.systems.closest_approach`)."""
    if radii is None:
        return run_one(state, duration, mu, min_radius=guard, **kwargs)
    bounds = sorted({max(radii), min(radii)}, reverse=True)
    for k, bound in enumerate(bounds):
        limit = max(bound, guard)
        try:
            return run_one(state, duration, mu, min_radius=limit, **kwargs)
        except NumericalFailure as exc:
            reached = exc.reached.get("state")
            if reached is None:
                raise
            dist = _distances(np.asarray(reached, float), mu)
            t = exc.reached.get("time")
            _check_impact(dist, (t, t), radii, un, system)
            if min(dist) > limit or k == len(bounds) - 1:
                raise  # not the collision guard, or no smaller radius to try
    raise AssertionError("unreachable")


def run(args):
    from .. import integrate
    from ..plumbing.files import atomic_write_text
    from ..model.systems import closest_approach

    mu = mass_ratio_of(args)
    un, frame, system = units_of(args), frame_of(args), system_of(args)
    check_csv_needs_samples(args)
    check_outputs(csv=args.csv)
    state = un.state_from(args.state)
    duration = un.from_("time", args.time)
    guard = (integrate.DEFAULT_MIN_RADIUS if args.min_radius is None
             else un.from_("length", args.min_radius))
    radii = _collision_radii(args, un, system)
    user = None if args.samples is None else np.linspace(0.0, duration, args.samples)
    times = user
    if radii is not None:  # the distance check needs the dense output between step ends
        grid = np.linspace(0.0, duration, CHECK_SAMPLES)
        times = grid if user is None else np.union1d(user, grid)
    run_one = integrate.propagate_stm if args.stm else integrate.propagate
    kwargs = dict(rtol=args.rtol, atol=args.atol, times=times, max_steps=args.max_steps)
    res = _propagate(run_one, state, duration, mu, kwargs, radii, guard, un, system)
    approach = None
    if times is not None:
        approach = closest_approach(res.trajectory, mu, system=system, times=res.times)
        if radii is not None:  # an impact between step ends, seen on the dense output
            _check_impact((approach.distance_primary, approach.distance_secondary),
                          (approach.time_primary, approach.time_secondary), radii, un, system)
    payload, lines = _outputs(args, mu, un, frame, system, state, duration, res, radii, approach)
    if user is not None:
        index = np.searchsorted(res.times, user)
        traj = un.state_to(frame.states(res.trajectory[index], user, mu))
        payload.update(times=un.to("time", user), trajectory=traj)
        if args.csv:
            params = {"mass_ratio": repr(mu), "time_nd": repr(duration),
                      "samples": args.samples, "rtol": args.rtol, "atol": args.atol}
            atomic_write_text(args.csv, trajectory_csv(
                "CR3BP propagation, sampled in time (orbits propagate)",
                command_text("propagate", args), params, payload["times"], traj, un, frame,
                system))
            payload["csv"] = args.csv
            lines.append(f"trajectory ({args.samples} samples) written to {args.csv}")
    return Report(payload, lines)


def _outputs(args, mu, un, frame, system, state, duration, res, radii, approach):
    """The JSON payload and the text lines of a successful propagation."""
    jacobi = cr3bp.jacobi_constant
    c0, c1 = float(jacobi(state, mu)), float(jacobi(res.state, mu))
    final = un.state_to(frame.states(res.state, res.time, mu))
    payload = {
        "mass_ratio": mu, "system": None if system is None else system.name,
        "units": un.describe(), "frame": frame.name, "epoch_angle": frame.epoch_angle,
        "initial_state": un.state_to(frame.states(state, 0.0, mu)), "initial_state_nd": state,
        "state": final, "state_nd": res.state, "time": un.to("time", res.time),
        "time_nd": res.time, "steps": res.steps, "rejected": res.rejected,
        "evaluations": res.evaluations, "rtol": res.rtol, "atol": res.atol,
        "method": res.method, "error_estimate": res.error_estimate,
        "jacobi_constant": c0, "jacobi_drift": c1 - c0,
    }
    if radii is not None:
        payload["collision_radius"] = {"primary": un.to("length", radii[0]),
                                       "secondary": un.to("length", radii[1]),
                                       "primary_nd": radii[0], "secondary_nd": radii[1]}
    if approach is not None:
        payload["closest_approach"] = approach_payload(approach, un, system)
    stm = None
    if args.stm:
        stm = un.matrix_to(frame.stm(res.stm, res.time, 0.0))
        payload["stm"] = stm
    lines = [
        f"mu = {mu!r}, t = {un.to('time', res.time)!r}{un.label('time')}: {res.steps} steps "
        f"({res.rejected} rejected, {res.evaluations} evaluations)",
        f"final state, {frame.describe(system)}"
        + ("" if un.name == "nd" else f", {un.name}") + " = "
        + " ".join(f"{v:.17g}" for v in final),
        f"Jacobi constant {c0:.17g}, drift {c1 - c0:.3e}",
    ]
    if approach is not None:
        lines.append(approach_lines(approach, un, system))
    if stm is not None:
        lines.append("STM =\n" + np.array2string(stm, precision=12))
    return payload, lines
