"""Whirl frequencies of the 4-DOF rotor against spin speed (rad/s) and the critical speeds where
a whirl line crosses omega = order * Omega.  --plot needs matplotlib.
"""

from orbits.plumbing.cli import Report, add_json, check_outputs, int_option, number_list
from orbits.plumbing.errors import InputError

from .common import add_rotor_options, as_flags, positive, rotor_params

#: Largest number of spin speeds.  Time: each speed solves the rotor's two whirl quartics by
#: Brent's method (about a millisecond), so 10^4 speeds take seconds (and 0.4 MB of JSON
#: numbers), far more than a diagram can show.
MAX_POINTS = 10_000
#: Largest number of excitation orders: each is a closed form, but a diagram with more lines
#: than this cannot be read.
MAX_ORDERS = 100


def add_arguments(p):
    add_rotor_options(p)
    p.add_argument("--max-speed", type=positive("--max-speed"), required=True,
                   help="highest spin speed in rad/s, > 0 (required)")
    p.add_argument("--points", type=int_option("--points", low=2, high=MAX_POINTS,
                                               why="time: about 1 ms per speed"),
                   default=201, help=f"number of spin speeds from 0, 2 <= N <= {MAX_POINTS} "
                                     "(default 201)")
    p.add_argument("--orders", type=number_list("--orders", max_count=MAX_ORDERS), default=[1.0],
                   help=f"comma-separated excitation orders > 0, at most {MAX_ORDERS} (default 1)")
    p.add_argument("--plot", metavar="PATH",
                   help="write the diagram to PATH (png, pdf, svg, ...; written atomically)")
    add_json(p)


def run(args):
    import numpy as np

    from orbits.plumbing.figures import save_figure

    from .. import campbell

    check_outputs(plot=args.plot)  # before the computation, not after it
    if any(e <= 0 for e in args.orders):
        raise InputError(f"--orders must be multiples > 0 of the running speed, got "
                         f"{','.join(f'{e:g}' for e in args.orders)}")
    params = rotor_params(args)
    speeds = np.linspace(0.0, args.max_speed, args.points)
    with as_flags(speed="--max-speed", order="--orders"):
        diagram = campbell.campbell(speeds, orders=tuple(args.orders), **params)
    crit = [c.to_dict() for c in diagram.critical_speeds]
    payload = {"speeds": diagram.speeds, "forward": diagram.forward,
               "backward": diagram.backward, "orders": list(diagram.orders),
               "critical_speeds": crit}
    lines = [f"Campbell diagram 0..{args.max_speed:g} rad/s, {args.points} speeds; critical "
             "speeds (rad/s):"]
    lines += [f"  order {c['order']:g}  {c['whirl']:8s} mode {c['mode']}: {c['speed']:.10g}"
              for c in crit] or ["  none in range"]
    if args.plot:
        save_figure(diagram.plot().figure, args.plot)
        payload["plot"] = args.plot
        lines.append(f"plot written to {args.plot}")
    return Report(payload, lines)
