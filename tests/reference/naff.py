"""A reference frequency analysis, independent of nafflib: the Hann-windowed Fourier peak of a
complex signal refined to the root of the derivative of its squared modulus (Laskar 1993)."""

import numpy as np
from scipy.optimize import brentq


def window(n, order=2):
    """Hann window (1 - cos 2 pi k / n)^order, mean 1."""
    w = (1.0 - np.cos(2.0 * np.pi * np.arange(n) / n)) ** order
    return w / w.mean()


def peak_frequency(times, signal, guess, order=2):
    """The angular frequency of the strongest line of ``signal`` within two Fourier bins of
    ``guess``: the root of d|phi|^2/d omega, phi(omega) = mean(chi z e^(-i omega t))."""
    t = np.asarray(times, dtype=float) - times[0]
    z = np.asarray(signal) * window(len(t), order)
    bin_ = 2.0 * np.pi / (t[-1] + t[1])

    def slope(omega):
        e = np.exp(-1j * omega * t)
        phi, dphi = np.mean(z * e), np.mean(-1j * t * z * e)
        return 2.0 * (np.conj(phi) * dphi).real

    grid = guess + bin_ * np.linspace(-2.0, 2.0, 41)
    power = [abs(np.mean(z * np.exp(-1j * w * t))) for w in grid]
    top = grid[int(np.argmax(power))]
    return brentq(slope, top - bin_ / 10.0, top + bin_ / 10.0, xtol=1e-16, rtol=1e-15)
