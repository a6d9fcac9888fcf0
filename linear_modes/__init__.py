"""Linear modes by the substitution method beside the traditional eigenproblem and, where one
exists, the exact solution (Yang et al., J. Sound Vib. 2019, Sections 2-5).

Modules
-------
discrete
    2-DOF oscillator in closed form; n-DOF and gyroscopic systems by substitution and by the
    eigenproblems.
timoshenko
    Simply supported Timoshenko beam: substitution, 2N-term Ritz, exact (nondimensional Omega).
sandwich
    Simply supported soft-core sandwich beam: substitution, 2N-term Ritz (Hz).
rotors
    Point mass in a rotating frame, 4-DOF rigid rotor, Campbell diagram (rad/s).
"""

from . import discrete, rotors, sandwich, timoshenko

__all__ = ["discrete", "rotors", "sandwich", "timoshenko"]
