"""``orbits data``: regenerate the Earth-Moon reference data products (orbits.products.data).

The convergence tables of the long, short and vertical families with the correction against
the true orbit, the long- and short-period family tables seeded with the series orbit, the
3rd-order relation and reduced-equation coefficients (planar and vertical) from the numeric
engine beside the sympy route, the vertical family, the axial family from its first branch
point, the bifurcations along the four families, and the convergence table of the invariant
tori (long,short and long,short,vertical: invariance error by order and amplitude).  Every file has '#' provenance lines
(package version, command, parameters) and the files are written atomically as a group
(temporary files first, renamed together at the end).
"""

import time

from ..plumbing.cli import Report, add_json, check_out_dir, check_out_files
from .convergence import add_workers, sweep


def add_arguments(p):
    p.add_argument("--out", default="data", metavar="DIR",
                   help="directory to write into (default ./data; created if missing)")
    p.add_argument("--quick", action="store_true",
                   help="a reduced parameter set (few orders, amplitudes and members)")
    add_workers(p)
    add_json(p)


def run(args):
    from ..products import data

    out = check_out_dir(args.out, "--out", create=True)
    check_out_files(out, data.FILES)  # a directory in the way: refused before the work
    command = f"orbits data --out {args.out}" + (" --quick" if args.quick else "")
    start = time.perf_counter()
    paths = sweep("data", args.workers, args.quiet, data.generate_data, out_dir=out,
                  quick=args.quick, command=command)
    elapsed = time.perf_counter() - start
    payload = {"out": args.out, "files": list(paths), "seconds": elapsed, "quick": args.quick}
    return Report(payload, [f"wrote {path}" for path in paths] + [f"in {elapsed:.1f} s"])
