"""Plumbing shared by :mod:`orbits` and :mod:`linear_modes`: errors, input checks, atomic files
with provenance, the command-line toolkit, JSON-safe results and figure saving.

This layer imports neither numba nor any science module, so ``import linear_modes`` and every
``--help`` stay cheap.  An import-linter contract (``pyproject.toml``, checked by ``.ci/run``)
keeps it that way.
"""
