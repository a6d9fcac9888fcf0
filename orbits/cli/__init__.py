"""Command line of the ``orbits`` package: one module per command.

Every command works in the synodic barycentric frame of the CR3BP in nondimensional units
(primary distance 1, mean motion 1, so one synodic period is 2 pi time units).  JSON goes to
stdout only with ``--json``; warnings and progress go to stderr.  Mistakes in the input exit
with status 2 and one line on stderr naming the flag and its allowed range; a numerical failure
exits with status 1 (see :mod:`orbits.plumbing.cli`).
"""

import sys

from ..plumbing import cli as toolkit

DESCRIPTION = ("Periodic orbits near L4 of the circular restricted three-body problem.  Synodic "
               "barycentric frame, nondimensional units (primary distance 1, mean motion 1); "
               "states are (x, y, vx, vy) or (x, y, z, vx, vy, vz) with the primaries at "
               "(-mu, 0, 0) and (1-mu, 0, 0).")

STATE = (("--state", 6),)  # up to six numbers: a planar or a spatial state
COMMANDS = {
    "l4": toolkit.Command("orbits.cli.l4", "L4 periodic orbit from the polynomial-relation "
                                           "series (the main job)"),
    "torus": toolkit.Command("orbits.cli.torus", "quasi-periodic torus about L4 from the "
                             "multi-mode series, verified by integration and NAFF",
                             STATE + (("--amplitudes", 3), ("--angles", 3))),
    "propagate": toolkit.Command("orbits.cli.propagate", "propagate a synodic state", STATE),
    "correct": toolkit.Command("orbits.cli.correct", "correct a guess into a periodic orbit "
                                                     "(differential correction)", STATE),
    "family": toolkit.Command("orbits.cli.family", "follow an L4 family (long, short, vertical, "
                                                   "axial) by continuation"),
    "convergence": toolkit.Command("orbits.cli.convergence", "order-convergence study of the "
                                   "L4 series (closure and errors by order, amplitude)"),
    "data": toolkit.Command("orbits.cli.data", "regenerate the Earth-Moon reference data "
                                               "products"),
    "systems": toolkit.Command("orbits.cli.systems", "list the catalogue of named systems "
                                                     "(mass ratio, length, time, radii, sources)"),
}


def main(argv=None):
    return toolkit.main("orbits", DESCRIPTION, COMMANDS, argv)


if __name__ == "__main__":
    sys.exit(main())
