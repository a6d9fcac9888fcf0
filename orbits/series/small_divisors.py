"""The small divisors of the torus series: every ``|k . w - w_mode|`` met while solving the
relations and the Lindstedt-Poincare series in several frequencies, kept with the lowest
degree it appears at and the order of its resonance; near-resonances warned by name, a
resonance refused (:class:`DivisorLog`), one :class:`SmallDivisor` result each.
"""

from dataclasses import dataclass

import numpy as np

from ..plumbing.errors import NumericalFailure
from ..plumbing.results import Result
from .relations import RESONANCE_FAILURE, RESONANCE_WARNING

#: Relative divisor below which a resonance of order <= 4 (|k|_1 of the resonance vector,
#: masters and the mode it meets) is warned about: the order-4 resonances are those that
#: enter the fourth-order (Birkhoff) normal form, so near one the torsion's next terms are
#: amplified from the lowest degrees on.
LOW_ORDER_RESONANCE_WARNING = 0.1
#: Highest order of a resonance judged by :data:`LOW_ORDER_RESONANCE_WARNING`.
LOW_ORDER = 4



@dataclass(frozen=True)
class SmallDivisor(Result):
    """One small divisor of the torus engine.

    Attributes
    ----------
    stage : {'relations', 'lindstedt'}
        Where it divides: the slaves' homological equation, or the Lindstedt series.
    harmonic : tuple of int
        ``k``, over the master modes in their order.
    mode : str
        The mode met: a slave mode (relations) or the master whose component is solved.
    value : float
        ``|k . w - w_mode|`` (linear frequencies, synodic units).  In the second-order
        form of the equations the divisor is ``w_mode^2 - (k . w)^2``, this times
        ``|k . w + w_mode|``.
    relative : float
        ``value`` over the largest linear frequency.
    degree : int
        Lowest degree at which it was met.
    resonance_order : int
        |k - e_mode|_1 over the modes: the order of the resonance it measures.
    """

    stage: str
    harmonic: tuple[int, ...]
    mode: str
    value: float
    relative: float
    degree: int
    resonance_order: int

    def describe(self, names):
        """``"3 w_long - w_short"``: the combination that is small."""
        terms = list(zip(self.harmonic, names))
        if self.mode in names:
            j = names.index(self.mode)
            terms[j] = (terms[j][0] - 1, names[j])
        else:
            terms.append((-1, self.mode))
        text = ""
        for c, name in terms:
            if c == 0:
                continue
            mag = "" if abs(c) == 1 else f"{abs(c)} "
            text += (" - " if c < 0 else " + ") + f"{mag}w_{name}"
        text = text[3:] if text.startswith(" + ") else "-" + text[3:]
        return text


class DivisorLog:
    """Collects the divisors ``|k.w - w_mode|`` met, keeping each with its lowest degree."""

    def __init__(self, names, frequencies, scale):
        self.names, self.w, self.scale = tuple(names), np.asarray(frequencies), float(scale)
        self.found = {}

    def add(self, stage, harmonics, mode, target, degree):
        """Record the divisors of the harmonics ``(count, m)`` against frequency ``target``;
        raise NumericalFailure at a resonance (relative divisor below 1e-9)."""
        for k in np.unique(np.asarray(harmonics, dtype=np.int64).reshape(-1, len(self.w)),
                           axis=0):
            key = (stage, tuple(int(x) for x in k), mode)
            if key in self.found:
                continue
            value = abs(float(k @ self.w) - float(target))
            res = np.array(k, dtype=np.int64)
            if mode in self.names:
                res[self.names.index(mode)] -= 1
                order = int(np.abs(res).sum())
            else:
                order = int(np.abs(res).sum()) + 1
            entry = SmallDivisor(stage, key[1], mode, value, value / self.scale, degree, order)
            self.found[key] = entry
            if entry.relative < RESONANCE_FAILURE:
                raise NumericalFailure(
                    f"small divisor at degree {degree} ({stage}): |{entry.describe(self.names)}"
                    f"| = {value:.3e} (frequencies "
                    f"{', '.join(f'w_{n} = {x:.12g}' for n, x in zip(self.names, self.w))}, "
                    f"w_{mode} = {target:.12g}): a resonance; the torus series of "
                    f"{', '.join(self.names)} does not exist", degree=degree,
                    small_divisor=value, harmonic=key[1], mode=mode)

    def entries(self):
        """The divisors, smallest first."""
        # equal divisors met at several degrees (k and its partner of the same value) are
        # reported at the lowest degree: rounded to 1e-10 of the scale before the degree
        return tuple(sorted(self.found.values(),
                            key=lambda d: (round(d.relative, 10), d.degree, d.harmonic)))

    def warnings(self):
        """One warning per kind of near-resonance: the smallest divisor below 1e-2, and the
        smallest of order <= 4 below 0.1 (relative)."""
        out = []
        entries = self.entries()
        near = [d for d in entries if d.relative < RESONANCE_WARNING]
        low = [d for d in entries if d.resonance_order <= LOW_ORDER
               and d.relative < LOW_ORDER_RESONANCE_WARNING]
        for d, what in ((near[:1], "near resonance"), (low[:1], "near a low-order resonance")):
            for e in d:
                out.append(
                    f"{what}: |{e.describe(self.names)}| = {e.value:.3e} (relative "
                    f"{e.relative:.2e}, order {e.resonance_order}; met at degree {e.degree} "
                    f"in the {e.stage} stage, harmonic k = {e.harmonic} against w_{e.mode}); the "
                    f"terms it divides are amplified by {1.0 / e.relative:.3g} and the series "
                    "reaches less far")
        return out
