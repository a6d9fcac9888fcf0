"""Exception and warning types shared by the whole package.

User mistakes raise :class:`ValueError` (or :class:`InputError`, a subclass) whose message
names the parameter and its allowed range.  Numerical failures raise
:class:`NumericalFailure` carrying what was reached, so a caller can report it.
"""


class InputError(ValueError):
    """A parameter is outside its allowed range; the message names both."""


class NumericalFailure(RuntimeError):
    """A computation did not succeed (no convergence, step underflow, resonance, ...).

    Attributes
    ----------
    reached : dict
        Whatever was reached before the failure (last state, iterations, ...).
    """

    def __init__(self, message, **reached):
        super().__init__(message)
        self.reached = reached


class OrbitsWarning(UserWarning):
    """Base of the package's warnings; every warning kept on a result is also issued."""


class SeriesWarning(OrbitsWarning):
    """A series orbit or model is suspect: small divisor, amplitude near the series' reach,
    large a-posteriori defect, sine-secular residual."""


class ContinuationWarning(OrbitsWarning):
    """A continuation stopped early or a member is suspect."""
