"""Command line of the ``orbits`` package.

Every command works in the synodic barycentric frame of the CR3BP in nondimensional units
(primary distance 1, mean motion 1, so one synodic period is 2 pi time units).  JSON goes to
stdout only with ``--json``; warnings and progress go to stderr.  Mistakes in the input exit
with status 2 and one line on stderr naming the parameter and its allowed range.
"""

import argparse
import json
import math
import sys

import numpy as np

from . import cr3bp
from .errors import NumericalFailure

DEFAULT_SYSTEM = "earth-moon"


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit status 2."""

    def error(self, message):
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(2)


def gather_numbers(argv, option, count):
    """Rewrite ``option a b c ...`` as ``option=a,b,c`` so that argparse accepts numbers such as
    ``-5.4e-18`` (which it would otherwise take for an option)."""
    out, i = [], 0
    while i < len(argv):
        tok = argv[i]
        if tok == option:
            vals = argv[i + 1:i + 1 + count]
            out.append(f"{option}={','.join(vals)}")
            i += 1 + len(vals)
        else:
            out.append(tok)
            i += 1
    return out


def number_list(name, count=None, kind=float):
    """argparse type for comma-separated numbers (``count`` of them when given)."""

    def parse(text):
        parts = [p for p in text.replace(",", " ").split() if p]
        try:
            vals = [kind(p) for p in parts]
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{name} must be {'numbers' if kind is float else 'integers'}, got {text!r}") from None
        if count is not None and len(vals) != count:
            raise argparse.ArgumentTypeError(f"{name} needs {count} numbers, got {len(vals)}")
        if not vals:
            raise argparse.ArgumentTypeError(f"{name} needs at least one value")
        if kind is float and not all(math.isfinite(v) for v in vals):
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {text!r}")
        return vals

    return parse


def finite_float(name, low=None, high=None, low_open=False):
    """argparse type for one finite float with optional bounds."""

    def parse(text):
        try:
            val = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not math.isfinite(val):
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {text!r}")
        if low is not None and (val < low or (low_open and val == low)):
            bound = f"> {low}" if low_open else f">= {low}"
            raise argparse.ArgumentTypeError(f"{name} must be {bound}, got {text!r}")
        if high is not None and val > high:
            raise argparse.ArgumentTypeError(f"{name} must be <= {high}, got {text!r}")
        return val

    return parse


def positive_int(name, low=1):
    def parse(text):
        try:
            val = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be an integer >= {low}, got {text!r}") from None
        if val < low:
            raise argparse.ArgumentTypeError(f"{name} must be an integer >= {low}, got {text!r}")
        return val

    return parse


def add_mass_ratio(parser):
    """``--mass-ratio MU`` or ``--system NAME`` (default earth-moon)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--mass-ratio", type=finite_float("--mass-ratio"), metavar="MU",
                       help="mass ratio mu = m2/(m1+m2), 0 < mu <= 0.5 "
                            f"(below Routh's {cr3bp.ROUTH_MASS_RATIO:.7f} for L4 studies)")
    group.add_argument("--system", choices=sorted(cr3bp.SYSTEMS), metavar="NAME",
                       help=f"named system: {', '.join(sorted(cr3bp.SYSTEMS))} "
                            f"(default {DEFAULT_SYSTEM}, mu = {cr3bp.SYSTEMS[DEFAULT_SYSTEM]})")


def mass_ratio_of(args, l4=False):
    if args.mass_ratio is not None:
        return cr3bp.check_mass_ratio(args.mass_ratio, l4=l4)
    return cr3bp.check_mass_ratio(cr3bp.system_mass_ratio(args.system or DEFAULT_SYSTEM), l4=l4)


def add_json(parser):
    parser.add_argument("--json", action="store_true", help="print the result as JSON on stdout")


def emit(args, payload, summary):
    """Print ``payload`` as JSON with ``--json``, else the readable ``summary`` lines."""
    for warning in payload.get("warnings", []):
        sys.stderr.write(f"warning: {warning}\n")
    if getattr(args, "json", False):
        print(json.dumps(payload, default=_jsonable))
    else:
        print("\n".join(summary))


def _jsonable(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, complex):
        return [obj.real, obj.imag]
    raise TypeError(f"not JSON serialisable: {type(obj)}")


def run(parser, argv, number_options=()):
    """Parse ``argv``, run the chosen command and turn user and numerical errors into one line
    on stderr with exit status 2 (input) or 1 (numerical failure)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    for option, count in number_options:
        argv = gather_numbers(argv, option, count)
    args = parser.parse_args(argv)
    if not hasattr(args, "func"):
        parser.print_help(sys.stderr)
        return 2
    try:
        return args.func(args) or 0
    except NumericalFailure as exc:
        sys.stderr.write(f"{parser.prog}: numerical failure: {exc}\n")
        return 1
    except ValueError as exc:
        sys.stderr.write(f"{parser.prog}: error: {exc}\n")
        return 2


def build_parser():
    parser = OneLineParser(
        prog="orbits",
        description="Periodic orbits near L4 of the planar CR3BP.  Synodic barycentric frame, "
                    "nondimensional units (primary distance 1, mean motion 1); states are "
                    "(x, y, vx, vy) with the primaries at (-mu, 0) and (1-mu, 0).",
    )
    sub = parser.add_subparsers(metavar="COMMAND", parser_class=OneLineParser)
    # one line per command: each _add_* function below defines its options and handler
    return parser


def main(argv=None):
    return run(build_parser(), argv, number_options=(("--state", 4),))


if __name__ == "__main__":
    sys.exit(main())
