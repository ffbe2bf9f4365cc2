"""BEM core: multi-body first-order hydrodynamics on Capytaine, and the :class:`HydroDB`.

Depends on: :mod:`simcat.conventions`, :mod:`simcat.case`, :mod:`simcat.h5io`; Capytaine.
"""

from .database import BodyInfo, HydroDB, read_hydrodb, write_hydrodb

__all__ = ["BodyInfo", "HydroDB", "read_hydrodb", "write_hydrodb"]
