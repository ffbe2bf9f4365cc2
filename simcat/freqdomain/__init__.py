"""Frequency-domain path: coupled RAOs of connected bodies, connector forces, node motions,
extra linear damping, variants of a case, and the gap-resonance analysis.

Depends on: :mod:`simcat.conventions`, :mod:`simcat.hydro` (the :class:`HydroDB`),
:mod:`simcat.connectors` (the condensed connector matrices; optional, duck-typed),
:mod:`simcat.case`, :mod:`simcat.h5io`.
"""

from .solve import RAOResult, extra_damping, move_motion, solve_rao

__all__ = ["RAOResult", "extra_damping", "move_motion", "solve_rao"]
