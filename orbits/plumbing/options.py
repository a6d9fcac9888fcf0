"""Argument parsing of the command line: a parser whose errors are one line and exit 2, and
argparse types for numbers, lists of numbers and bounded integers whose messages name the flag
and its allowed range (the rules of :mod:`orbits.plumbing.checks`)."""

import argparse
import math
import sys

from .checks import check_number
from .errors import InputError


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit status 2."""

    def error(self, message):
        # "argument --x: --x must be ..." says the flag twice: keep the message's own
        flag, sep, rest = message.partition(": ")
        if sep and flag.startswith("argument ") and rest.startswith(flag[len("argument "):]):
            message = rest
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(2)



def gather_numbers(argv, option, count):
    """Rewrite ``option a b c ...`` as ``option=a,b,c`` so that argparse accepts numbers such as
    ``-5.4e-18`` (which it would otherwise take for an option).  At most ``count`` numbers are
    taken, up to the next ``--option``."""
    out, i = [], 0
    while i < len(argv):
        tok = argv[i]
        if tok == option:
            vals = []
            for val in argv[i + 1:i + 1 + count]:
                if val.startswith("--"):  # the next option: too few numbers, said below
                    break
                vals.append(val)
            out.append(f"{option}={','.join(vals)}")
            i += 1 + len(vals)
        else:
            out.append(tok)
            i += 1
    return out


def number_list(name, count=None, kind=float, max_count=1000):
    """argparse type for comma-separated numbers: ``count`` of them (an int or a tuple of the
    allowed counts) when given, else 1 to ``max_count``."""
    counts = (count,) if isinstance(count, int) else count

    def parse(text):
        parts = [p for p in text.replace(",", " ").split() if p]
        try:
            vals = [kind(p) for p in parts]
        except ValueError:
            what = "numbers" if kind is float else "integers"
            raise argparse.ArgumentTypeError(f"{name} must be {what}, got {text!r}") from None
        if counts is not None and len(vals) not in counts:
            need = " or ".join(map(str, counts))
            raise argparse.ArgumentTypeError(f"{name} needs {need} numbers, got {len(vals)}")
        if not vals:
            raise argparse.ArgumentTypeError(f"{name} needs at least one value")
        if len(vals) > max_count:
            raise argparse.ArgumentTypeError(f"{name} takes at most {max_count} values, "
                                             f"got {len(vals)}")
        if kind is float and not all(math.isfinite(v) for v in vals):
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {text!r}")
        return vals

    return parse


def finite_float(name, low=None, high=None, low_open=False, high_open=False):
    """argparse type for one finite float with optional bounds (the rules of
    :func:`orbits.plumbing.checks.check_number`, the message naming the option)."""

    def parse(text):
        try:
            val = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        try:
            return check_number(name, val, low, high, low_open, high_open)
        except InputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    return parse


def int_option(name, low=1, high=None, why=None):
    """argparse type for an integer in ``[low, high]``; ``why`` says what the upper bound
    protects (memory, time, accuracy) and is part of the message."""

    def parse(text):
        rule = f"an integer >= {low}" + ("" if high is None else f" and <= {high}")
        try:
            val = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be {rule}, got {text!r}") from None
        if val < low or (high is not None and val > high):
            reason = f" ({why})" if why and high is not None and val > high else ""
            raise argparse.ArgumentTypeError(f"{name} must be {rule}{reason}, got {text!r}")
        return val

    return parse


def add_json(parser):
    parser.add_argument("--json", action="store_true", help="print the result as JSON on stdout")

