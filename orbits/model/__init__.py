"""The problems as data: the circular restricted three-body problem (planar and spatial), its L4
point and linearisation, the catalogue of systems, physical units and inertial frames.

Every state is synodic barycentric and nondimensional (:mod:`.cr3bp`); units and frames are
conversions at the edges (:mod:`.units`, :mod:`.frames`), never inside the numerics.
"""
