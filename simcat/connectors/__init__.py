"""Flexible connectors between floating bodies: beam FE models, static condensation onto the
bodies, springs, hinges, rigid links and imported superelements (seed Ch. 1.2, Eq. 2--12).

Depends on: :mod:`simcat.conventions`, :mod:`simcat.casefile`, :mod:`simcat.errors`,
:mod:`simcat.h5io`; numpy, scipy, h5py. It reads a :class:`simcat.hydro.HydroDB` (or any
object with ``dof_names`` and ``bodies``) but does not import :mod:`simcat.hydro`; the
application (:mod:`simcat.app.pipeline`) hands it the database.

    conn = build_connectors(case.stages.get("connectors", ()), db)
    conn.mass, conn.stiffness, conn.damping      # (n, n) M_c, K_c, B_c
    conn.forces(motion, acceleration)            # (..., m) F_m at the master nodes
    conn.node_motion(motion)                     # (..., 6k) master and slave node motions
    write_connectors(results_file, conn)         # group connectors/

The case table, the hinge's enforcement and the superelement file format are described in
``docs/connectors.md``.
"""

from .assembly import ConnectorItem, Connectors, build_connectors, penalty_scales
from .case import ConnectorSpec, parse_connectors
from .fem import (
                  Assembly,
                  Element,
                  FrameModel,
                  Joint,
                  MechanismError,
                  Section,
                  condense,
                  frame_element,
                  guyan_transform,
)
from .results import read_connector_items, read_connectors, write_connectors
from .superelement import Superelement, read_superelement, write_superelement

__all__ = ["Assembly", "ConnectorItem", "ConnectorSpec", "Connectors", "Element", "FrameModel", "Joint",
           "MechanismError", "Section", "Superelement", "build_connectors", "condense",
           "frame_element", "guyan_transform", "parse_connectors", "penalty_scales",
           "read_connector_items", "read_connectors", "read_superelement", "write_connectors", "write_superelement"]
