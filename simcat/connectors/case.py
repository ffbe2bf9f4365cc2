"""The ``[[connectors]]`` case table: one entry a connector, ``type = beam | spring | hinge |
rigid | matrix`` (keys and units in ``docs/connectors.md``).

Every position is in the global frame [m]. A body name is a ``[[bodies]]`` or ``[[groups]]``
name of the case, or ``"earth"`` (a point fixed in space).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..case import Case
from ..casefile import Table
from ..errors import CaseError
from .fem import Element, FrameModel, Joint, Section
from .superelement import Superelement, read_superelement

EARTH = "earth"
"""The body name of a point fixed in space."""

KINDS = ("beam", "spring", "hinge", "rigid", "matrix")
"""The connector types."""

DEFAULT_PENALTY = 1.0e5
"""Default ratio of a hinge's or rigid link's penalty stiffness to the bodies' own scale."""


@dataclass(frozen=True)
class ConnectorSpec:
    """One ``[[connectors]]`` entry, validated.

    Attributes
    ----------
    name : str
    kind : str
        One of :data:`KINDS`.
    file, key : str
        Where the entry stands (for error messages raised later, e.g. by a singular model).
    bodies : tuple of str
        The body of each master node (``"earth"`` for a fixed point).
    model : FrameModel or None
        ``beam``: the FE model (master nodes are those with a body).
    master_nodes : tuple of int
        ``beam``: indices of the master nodes in ``model``.
    point : ndarray (3,) or None
        ``spring``, ``hinge``, ``rigid``: the connection point, global frame [m].
    stiffness, damping : ndarray (6, 6) or None
        ``spring``: [N/m, N, N m/rad] and [N s/m, N s, N m s/rad], global axes.
    axis : ndarray (3,) or None
        ``hinge``: unit vector of the hinge axis, global frame.
    penalty : float
        ``hinge``, ``rigid``: penalty ratio (see :mod:`simcat.connectors.assembly`).
    translational_stiffness, rotational_stiffness : float or None
        ``hinge``, ``rigid``: explicit penalty stiffnesses [N/m], [N m/rad] instead of the ratio.
    superelement : Superelement or None
        ``matrix``: the condensed matrices read from the file.
    """

    name: str
    kind: str
    file: str = dataclasses.field(metadata={"keyed": False})   # for messages only
    key: str
    bodies: tuple[str, ...]
    model: FrameModel | None = None
    master_nodes: tuple[int, ...] = ()
    point: np.ndarray | None = None
    stiffness: np.ndarray | None = None
    damping: np.ndarray | None = None
    axis: np.ndarray | None = None
    penalty: float = DEFAULT_PENALTY
    translational_stiffness: float | None = None
    rotational_stiffness: float | None = None
    superelement: Superelement | None = None


def parse_connectors(tables: Any, case: Case) -> tuple[ConnectorSpec, ...]:
    """Parse the ``[[connectors]]`` array of tables of a case (registered in ``STAGE_TABLES``).

    Parameters
    ----------
    tables : list of Table
        The entries, as :func:`simcat.app.loader.load_case` hands them over.
    case : Case
        The case with its foundation tables read (body and group names, folder).

    Returns
    -------
    tuple of ConnectorSpec
    """
    if isinstance(tables, Table):
        raise tables.error("", "must be an array of tables: write [[connectors]]")
    known = [b.name for b in case.bodies] + [g.name for g in getattr(case, "groups", ())] + [EARTH]
    folder = Path(case.path).parent
    specs = []
    names: list[str] = []
    for t in tables:
        spec = _parse_one(t, known, folder)
        if spec.name in names:
            raise t.error("name", "is used by another connector", spec.name)
        names.append(spec.name)
        specs.append(spec)
    return tuple(specs)


RESERVED_NAMES = ("dof_names", "mass", "stiffness", "damping", "force_names", "node_names")
"""Names a connector may not take (datasets of the results group ``connectors/``)."""


def _name(t: Table, key: str, reserved: tuple[str, ...] = ()) -> str:
    value = t.str(key)
    if not value or any(c in value for c in "./ "):
        raise t.error(key, "must be non-empty without '.', '/' or spaces", value)
    if value in reserved:
        raise t.error(key, f"is reserved; not one of {list(reserved)}", value)
    return value


def _body(t: Table, key: str, known: list[str], default: Any = None) -> str:
    value = t.str(key, default)
    if value is None:
        raise t.error(key, "is required")
    if value not in known:
        raise t.error(key, f"names no body or group of the case; known: {known}", value)
    return value


def _matrix6(t: Table, key: str, default: Any = None) -> np.ndarray | None:
    """A 6x6 symmetric positive semi-definite matrix, given whole or as its 6 diagonal values."""
    if not t.has(key):
        return default
    raw = t.raw(key)
    shape = (6, 6) if isinstance(raw, list) and raw and isinstance(raw[0], list) else (6,)
    value = t.array(key, shape=shape)
    if value.ndim == 1:
        if np.any(value < 0):
            raise t.error(key, "must hold values >= 0 only", raw)
        return np.diag(value)
    if not np.allclose(value, value.T, rtol=1e-9, atol=0):
        raise t.error(key, "must be symmetric", raw)
    w = np.linalg.eigvalsh(value)
    if w[0] < -1e-9 * max(abs(w[-1]), 1e-300):
        raise t.error(key, f"must be positive semi-definite (eigenvalue {w[0]:.3g})", raw)
    return value


def _float(t: Table, key: str, base: float | None, **kw: Any) -> float:
    """``t.float(key)``, required when ``base`` is None, else defaulting to ``base``."""
    return t.float(key, **kw) if base is None else t.float(key, base, **kw)


def _section(t: Table, default: Section | None) -> Section:
    """Section properties of a beam (``default`` None) or of an element (``default`` the beam's)."""
    d = default
    ea = _float(t, "axial_stiffness", None if d is None else d.axial_stiffness, positive=True)
    if t.has("bending_stiffness"):
        if isinstance(t.raw("bending_stiffness"), list):
            ei = t.array("bending_stiffness", shape=(2,), positive=True)
        else:
            ei = np.full(2, t.float("bending_stiffness", positive=True))
    elif d is not None:
        ei = d.bending_stiffness
    else:
        raise t.error("bending_stiffness", "is required ([EI_y, EI_z] or one EI [N m^2])")
    gj = _float(t, "torsional_stiffness", None if d is None else d.torsional_stiffness, positive=True)
    mass = t.float("mass_per_length", d.mass_per_length if d else 0.0, min=0.0)
    rg = t.float("radius_of_gyration", d.radius_of_gyration if d else 0.0, min=0.0)
    return Section(axial_stiffness=ea, bending_stiffness=ei, torsional_stiffness=gj,
                   mass_per_length=mass, radius_of_gyration=rg)


def _joint_stiffness(jt: Table) -> np.ndarray:
    """Three rotational stiffnesses [N m/rad], each a number >= 0 or ``"rigid"`` (inf)."""
    raw = jt.raw("rotational_stiffness")
    if not isinstance(raw, list) or len(raw) != 3:
        raise jt.error("rotational_stiffness", 'must list 3 values (N m/rad, or "rigid")', raw)
    out = np.empty(3)
    for i, v in enumerate(raw):
        if v == "rigid":
            out[i] = np.inf
        elif isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v) and v >= 0:
            out[i] = float(v)
        else:
            raise jt.error(f"rotational_stiffness[{i}]", 'must be a number >= 0 [N m/rad] or "rigid"', v)
    return out


def _parse_beam(t: Table, name: str, known: list[str]) -> ConnectorSpec:
    section = _section(t, None)
    orientation = t.vector3("orientation", np.array([0.0, 0.0, 1.0]))
    node_names: list[str] = []
    positions, lumped, bodies, masters = [], [], [], []
    for nt in t.tables("nodes"):
        nname = _name(nt, "name")
        if nname in node_names:
            raise nt.error("name", "is used by another node of this connector", nname)
        node_names.append(nname)
        positions.append(nt.vector3("position"))
        lumped.append(np.concatenate([np.full(3, nt.float("mass", 0.0, min=0.0)),
                                      nt.array("inertia", np.zeros(3), shape=(3,), min=0.0)]))
        if nt.has("body"):
            bodies.append(_body(nt, "body", known))
            masters.append(len(node_names) - 1)
        nt.finish()
    if len(node_names) < 2:
        raise t.error("nodes", "a beam needs two or more [[connectors.nodes]]")
    if not masters:
        raise t.error("nodes", "no node names a body: give at least one node a 'body'")
    pos = np.array(positions)
    size = float(np.ptp(pos, axis=0).max())
    elements = []
    for et in t.tables("elements"):
        ends = et.raw("nodes")
        if not (isinstance(ends, list) and len(ends) == 2 and all(e in node_names for e in ends)):
            raise et.error("nodes", f"must name two nodes of this connector; nodes: {node_names}", ends)
        i, j = node_names.index(ends[0]), node_names.index(ends[1])
        if np.linalg.norm(pos[i] - pos[j]) <= 1e-9 * max(size, 1.0):
            raise et.error("nodes", "names two nodes at the same position", ends)
        orient = et.vector3("orientation", orientation)
        axis = (pos[j] - pos[i]) / np.linalg.norm(pos[j] - pos[i])
        perp = orient - axis * (orient @ axis)
        if np.linalg.norm(perp) < 1e-6 * np.linalg.norm(orient):
            raise et.error("orientation", "is parallel to the element; give a vector across it",
                           orient.tolist())
        elements.append(Element((i, j), _section(et, section), orient))
        et.finish()
    if not elements:
        raise t.error("elements", "a beam needs one or more [[connectors.elements]]")
    joints = []
    followers: list[int] = []
    for jt in t.tables("joints", []):
        ends = jt.raw("nodes")
        if not (isinstance(ends, list) and len(ends) == 2 and all(e in node_names for e in ends)
                and ends[0] != ends[1]):
            raise jt.error("nodes", f"must name two distinct nodes of this connector; nodes: "
                           f"{node_names}", ends)
        i, j = node_names.index(ends[0]), node_names.index(ends[1])
        if np.linalg.norm(pos[i] - pos[j]) > 1e-6 * max(size, 1.0):
            raise jt.error("nodes", "a joint's two nodes must stand at the same position", ends)
        if j in masters:
            raise jt.error("nodes", "the second node of a joint takes the first one's translations "
                           "and cannot be attached to a body; attach the first", ends)
        if j in followers or i in followers:
            raise jt.error("nodes", "a node may be the second node of one joint only, "
                           "and then not the first of another", ends)
        followers.append(j)
        stiffness = _joint_stiffness(jt)
        axes = jt.array("axes", np.eye(3), shape=(3, 3))
        if not np.allclose(axes @ axes.T, np.eye(3), atol=1e-9):
            raise jt.error("axes", "must be three orthonormal rows", axes.tolist())
        joints.append(Joint((i, j), stiffness, axes))
        jt.finish()
    model = FrameModel(tuple(node_names), pos, tuple(elements), tuple(joints), np.array(lumped))
    connected = {n for e in elements for n in e.nodes} | {n for jt in joints for n in jt.nodes}
    for i, nname in enumerate(node_names):
        if i not in connected:
            raise t.error("nodes", "is a node no element or joint uses", nname)
    return ConnectorSpec(name=name, kind="beam", file=t.file, key=t.key, bodies=tuple(bodies),
                         model=model, master_nodes=tuple(masters))


def _parse_one(t: Table, known: list[str], folder: Path) -> ConnectorSpec:
    name = _name(t, "name", RESERVED_NAMES)
    kind = t.str("type", choices=KINDS)
    if kind == "beam":
        spec = _parse_beam(t, name, known)
    elif kind == "spring":
        bodies = (_body(t, "body", known), _body(t, "body_b", known, EARTH))
        if bodies[0] == bodies[1]:
            raise t.error("body_b", "must differ from body", bodies[1])
        stiffness = _matrix6(t, "stiffness")
        if stiffness is None:
            raise t.error("stiffness", "is required (6 diagonal values or a 6x6 matrix)")
        spec = ConnectorSpec(name=name, kind=kind, file=t.file, key=t.key, bodies=bodies,
                             point=t.vector3("point"), stiffness=stiffness,
                             damping=_matrix6(t, "damping", np.zeros((6, 6))))
    elif kind in ("hinge", "rigid"):
        bodies = (_body(t, "body", known), _body(t, "body_b", known, EARTH))
        if bodies[0] == bodies[1]:
            raise t.error("body_b", "must differ from body", bodies[1])
        axis = None
        if kind == "hinge":
            axis = t.vector3("axis")
            if not np.linalg.norm(axis) > 0:
                raise t.error("axis", "must be a non-zero vector", axis.tolist())
            axis = axis / np.linalg.norm(axis)
        spec = ConnectorSpec(name=name, kind=kind, file=t.file, key=t.key, bodies=bodies,
                             point=t.vector3("point"), axis=axis,
                             penalty=t.float("penalty", DEFAULT_PENALTY, positive=True),
                             translational_stiffness=t.float("translational_stiffness", None,
                                                             positive=True),
                             rotational_stiffness=t.float("rotational_stiffness", None, positive=True))
    else:
        path = folder / t.str("file")
        if not path.is_file():
            raise t.error("file", "no such superelement file", str(path))
        se = read_superelement(path)
        raw = t.raw("bodies")
        if not isinstance(raw, list) or len(raw) != len(se.node_names):
            raise t.error("bodies", f"must list one body per node of {path.name} "
                          f"({len(se.node_names)}: {list(se.node_names)})", raw)
        for b in raw:
            if b not in known:
                raise t.error("bodies", f"names no body or group of the case; known: {known}", b)
        if len(set(raw) - {EARTH}) == 0:
            raise t.error("bodies", "attaches every node to the earth", raw)
        spec = ConnectorSpec(name=name, kind=kind, file=t.file, key=t.key, bodies=tuple(raw),
                             superelement=se)
    t.finish()
    return spec


def attachment_points(spec: ConnectorSpec) -> list[tuple[str, np.ndarray, str, str]]:
    """Where a connector attaches to bodies: (body or group name, point [m, global frame],
    dotted key of the point in the case file, what attaches there), one entry per attached node
    and body (``"earth"`` included)."""
    if spec.kind == "beam":
        model = spec.model
        if model is None:
            raise CaseError(spec.file, spec.key, f"beam connector {spec.name!r} has no frame model")
        return [(body, model.node_positions[i], f"{spec.key}.nodes[{i}].position",
                 f"connector {spec.name!r} node {model.node_names[i]!r}")
                for body, i in zip(spec.bodies, spec.master_nodes, strict=True)]
    if spec.kind == "matrix":
        se = spec.superelement
        if se is None:
            raise CaseError(spec.file, spec.key, f"matrix connector {spec.name!r} has no superelement")
        return [(body, se.node_positions[i], f"{spec.key}.file",
                 f"connector {spec.name!r} node {se.node_names[i]!r}")
                for i, body in enumerate(spec.bodies)]
    point = spec.point
    if point is None:
        raise CaseError(spec.file, spec.key, f"{spec.kind} connector {spec.name!r} has no point")
    return [(body, point, f"{spec.key}.point", f"connector {spec.name!r}") for body in spec.bodies]
