"""A small 3D frame finite-element model of a connector, and its static (Guyan) condensation.

Nodes carry six DOFs in the global frame, in the order x, y, z, rx, ry, rz (translations [m],
small rotations [rad]). Elements are 3D Euler--Bernoulli beams (12 DOFs) with consistent mass
matrices. A *joint* ties two coincident nodes: they share their translations, and their rotations
are coupled by one rotational spring per joint axis (stiffness 0: a hinge about that axis; a
stiffness far above the elements' 4EI/L: a rigid joint).

Condensation (seed Eq. 2--9, ``DESIGN.md``): with master DOFs m (the nodes attached to bodies)
and slave DOFs s,

    T_ms = -K_ss^-1 K_sm,   T_G = [I; T_ms],   M~ = T_G^T M T_G,   K~ = K_mm - K_ms K_ss^-1 K_sm.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..errors import SimcatError

NODE_COMPONENTS: tuple[str, ...] = ("x", "y", "z", "rx", "ry", "rz")
"""Names of a node's six DOFs (global axes)."""

FORCE_COMPONENTS: tuple[str, ...] = ("fx", "fy", "fz", "mx", "my", "mz")
"""Names of the six components of a force and moment at a node (global axes)."""


class MechanismError(SimcatError, ValueError):
    """The slave part of a connector is a mechanism: K_ss is singular.

    Attributes
    ----------
    node : str
        The node whose DOF moves most in the free (zero-stiffness) mode.
    component : str
        That DOF, one of :data:`NODE_COMPONENTS`.
    """

    def __init__(self, message: str, *, node: str, component: str) -> None:
        self.node = node
        self.component = component
        super().__init__(message)


@dataclass(frozen=True)
class Section:
    """Properties of a beam's cross-section.

    Attributes
    ----------
    axial_stiffness : float
        EA [N].
    bending_stiffness : ndarray (2,)
        [EI_y, EI_z] [N m^2]: bending about the element's local y axis (deflection along local z)
        and about its local z axis (deflection along local y).
    torsional_stiffness : float
        GJ [N m^2/rad].
    mass_per_length : float
        [kg/m].
    radius_of_gyration : float
        Mass radius of gyration of the section about the beam axis [m]; the torsional inertia per
        length is ``mass_per_length * radius_of_gyration**2`` and each bending axis takes half of
        it as rotary inertia (a section with equal principal moments: tube, square).
    """

    axial_stiffness: float
    bending_stiffness: np.ndarray
    torsional_stiffness: float
    mass_per_length: float = 0.0
    radius_of_gyration: float = 0.0


def local_axes(p1: np.ndarray, p2: np.ndarray, orientation: np.ndarray) -> np.ndarray:
    """Rotation matrix whose rows are the element's local x, y, z axes in the global frame.

    Local x runs from ``p1`` to ``p2``; local y is ``orientation`` made perpendicular to x;
    local z = x cross y.
    """
    ex = np.asarray(p2, float) - np.asarray(p1, float)
    length = np.linalg.norm(ex)
    if not length > 0:
        raise ValueError("a beam element needs two distinct nodes")
    ex = ex / length
    v = np.asarray(orientation, float)
    ey = v - ex * (v @ ex)
    norm = np.linalg.norm(ey)
    if norm < 1e-6 * max(float(np.linalg.norm(v)), 1e-300):
        raise ValueError(f"orientation {v.tolist()} is parallel to the element axis {ex.tolist()}")
    ey = ey / norm
    return np.array([ex, ey, np.cross(ex, ey)])


def _bending_blocks(length: float, flip: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit stiffness, translational and rotary mass blocks of one bending plane.

    DOFs (deflection_1, rotation_1, deflection_2, rotation_2); ``flip`` for the plane in which
    the rotation is minus the slope (deflection along local z, rotation about local y).
    """
    L = length
    s = -1.0 if flip else 1.0
    d = np.diag([1.0, s, 1.0, s])
    k = np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                  [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]]) / L**3
    m = np.array([[156, 22 * L, 54, -13 * L], [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                  [54, 13 * L, 156, -22 * L], [-13 * L, -3 * L**2, -22 * L, 4 * L**2]]) * L / 420
    r = np.array([[36, 3 * L, -36, 3 * L], [3 * L, 4 * L**2, -3 * L, -L**2],
                  [-36, -3 * L, 36, -3 * L], [3 * L, -L**2, -3 * L, 4 * L**2]]) / (30 * L)
    return d @ k @ d, d @ m @ d, d @ r @ d


def frame_element(p1: np.ndarray, p2: np.ndarray, section: Section,
                  orientation: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and consistent mass matrices of a 3D Euler--Bernoulli element, global axes.

    Parameters
    ----------
    p1, p2 : ndarray (3,)
        End nodes, global frame [m].
    section : Section
    orientation : ndarray (3,)
        A vector fixing the section's local y axis (see :func:`local_axes`).

    Returns
    -------
    stiffness, mass : ndarray (12, 12)
        DOFs (x, y, z, rx, ry, rz) of node 1 then node 2, global axes [N/m, N, N m/rad; kg, ...].
    """
    R = local_axes(p1, p2, orientation)
    L = float(np.linalg.norm(np.asarray(p2, float) - np.asarray(p1, float)))
    EA = section.axial_stiffness
    EIy, EIz = np.broadcast_to(np.asarray(section.bending_stiffness, float), (2,))
    GJ = section.torsional_stiffness
    m = section.mass_per_length
    rg2 = section.radius_of_gyration**2
    K = np.zeros((12, 12))
    M = np.zeros((12, 12))
    bar = np.array([[1.0, -1.0], [-1.0, 1.0]])
    bar_mass = np.array([[2.0, 1.0], [1.0, 2.0]]) * L / 6
    ix = np.ix_([0, 6], [0, 6])
    K[ix] += EA / L * bar
    M[ix] += m * bar_mass
    it = np.ix_([3, 9], [3, 9])
    K[it] += GJ / L * bar
    M[it] += m * rg2 * bar_mass
    # Bending with deflection along local y (rotation about z, EI_z), then along z (about y, EI_y).
    for idx, EI, flip in (([1, 5, 7, 11], EIz, False), ([2, 4, 8, 10], EIy, True)):
        k, mt, mr = _bending_blocks(L, flip)
        ib = np.ix_(idx, idx)
        K[ib] += EI * k
        M[ib] += m * mt + m * 0.5 * rg2 * mr
    T = scipy.linalg.block_diag(R, R, R, R)
    return T.T @ K @ T, T.T @ M @ T


@dataclass(frozen=True)
class Element:
    """A beam element between nodes ``nodes = (i, j)`` (indices) of a :class:`FrameModel`."""

    nodes: tuple[int, int]
    section: Section
    orientation: np.ndarray


@dataclass(frozen=True)
class Joint:
    """Two coincident nodes (indices) sharing translations, rotations tied by springs.

    The second node rotates as theta_2 = theta_1 + sum_i a_i phi_i over the joint axes a_i that
    are not rigid; each relative rotation phi_i is held by a spring C_i [N m/rad] (0: a hinge).

    Attributes
    ----------
    nodes : tuple of int
        (first, second); the second node takes the first one's translations.
    rotational_stiffness : ndarray (3,)
        Spring about each joint axis [N m/rad]; 0 is a hinge, ``inf`` a rigid axis.
    axes : ndarray (3, 3)
        Rows: the joint axes in the global frame (orthonormal).
    """

    nodes: tuple[int, int]
    rotational_stiffness: np.ndarray
    axes: np.ndarray


@dataclass(frozen=True)
class Assembly:
    """A frame model's matrices over its independent DOFs q.

    Attributes
    ----------
    stiffness, mass : ndarray (nq, nq)
    node_map : ndarray (6k, nq)
        The nodes' six DOFs each (node-major) from q.
    node_dofs : ndarray (k, 6) of int
        Index in q of each DOF of a node that owns its DOFs; -1 for the second node of a joint.
    labels : tuple of (str, str)
        (node, component) of every q, for messages; a joint's relative rotation is
        ``("<second node>", "joint axis i")``.
    """

    stiffness: np.ndarray
    mass: np.ndarray
    node_map: np.ndarray
    node_dofs: np.ndarray
    labels: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class FrameModel:
    """Nodes, elements, lumped masses and joints of one connector.

    Attributes
    ----------
    node_names : tuple of str (k,)
    node_positions : ndarray (k, 3)
        Global frame [m].
    elements : tuple of Element
    joints : tuple of Joint
    lumped_mass : ndarray (k, 6) or None
        Diagonal lumped mass at each node: [m, m, m, Ixx, Iyy, Izz] [kg, kg m^2], global axes.
    """

    node_names: tuple[str, ...]
    node_positions: np.ndarray
    elements: tuple[Element, ...]
    joints: tuple[Joint, ...] = ()
    lumped_mass: np.ndarray | None = None

    def assemble(self) -> Assembly:
        """Assemble stiffness and mass over the independent DOFs (see :class:`Assembly`)."""
        k = len(self.node_names)
        followers = {j.nodes[1]: j for j in self.joints}
        node_dofs = -np.ones((k, 6), dtype=int)
        labels: list[tuple[str, str]] = []
        for i in range(k):
            if i not in followers:
                node_dofs[i] = np.arange(len(labels), len(labels) + 6)
                labels += [(self.node_names[i], c) for c in NODE_COMPONENTS]
        spring_dofs: list[tuple[int, float]] = []
        rows: dict[int, np.ndarray] = {}
        for i, jt in followers.items():
            lead = jt.nodes[0]
            if lead in followers:
                raise ValueError(f"node {self.node_names[lead]!r} is the second node of a joint "
                                 "and cannot lead another")
            stiffness = np.asarray(jt.rotational_stiffness, float)
            free = [a for a in range(3) if np.isfinite(stiffness[a])]
            block = np.zeros((6, len(labels) + len(free)))
            block[np.arange(6), node_dofs[lead]] = 1.0
            for a in free:
                q = len(labels)
                block[3:, q] = np.asarray(jt.axes, float)[a]
                labels.append((self.node_names[i], f"joint axis {a + 1}"))
                spring_dofs.append((q, float(stiffness[a])))
            rows[i] = block
        nq = len(labels)
        L = np.zeros((6 * k, nq))
        for i in range(k):
            if i in rows:
                L[6 * i:6 * i + 6, :rows[i].shape[1]] = rows[i]
            else:
                L[6 * i + np.arange(6), node_dofs[i]] = 1.0
        Kn = np.zeros((6 * k, 6 * k))
        Mn = np.zeros((6 * k, 6 * k))
        pos = np.asarray(self.node_positions, float)
        for e in self.elements:
            i, j = e.nodes
            ke, me = frame_element(pos[i], pos[j], e.section, e.orientation)
            idx = np.concatenate([np.arange(6 * i, 6 * i + 6), np.arange(6 * j, 6 * j + 6)])
            Kn[np.ix_(idx, idx)] += ke
            Mn[np.ix_(idx, idx)] += me
        if self.lumped_mass is not None:
            Mn += np.diag(np.asarray(self.lumped_mass, float).ravel())
        K = L.T @ Kn @ L
        M = L.T @ Mn @ L
        for q, c in spring_dofs:
            K[q, q] += c
        return Assembly(stiffness=K, mass=M, node_map=L, node_dofs=node_dofs, labels=tuple(labels))


@dataclass(frozen=True)
class Condensed:
    """A connector condensed to its master nodes.

    Attributes
    ----------
    stiffness : ndarray (6k, 6k)
        K~ at the master nodes' DOFs (node-major, x..rz) [N/m, N, N m/rad].
    mass : ndarray (6k, 6k)
        M~ [kg, kg m, kg m^2].
    slave_transform : ndarray (6s, 6k)
        T_ms: the six DOFs of every slave node (in node order) from the master DOFs.
    """

    stiffness: np.ndarray
    mass: np.ndarray
    slave_transform: np.ndarray


def condense(model: FrameModel, masters: Sequence[int]) -> Condensed:
    """Static (Guyan) condensation of a frame model onto its master nodes.

    Parameters
    ----------
    model : FrameModel
    masters : sequence of int
        Indices of the master nodes (nodes that own their six DOFs); all others are slaves.

    Raises
    ------
    MechanismError
        If K_ss is singular, naming the node and DOF that move in the free mode.
    """
    asm = model.assemble()
    masters = list(masters)
    for i in masters:
        if asm.node_dofs[i, 0] < 0:
            raise ValueError(f"node {model.node_names[i]!r} is the second node of a joint and "
                             "cannot be a master")
    m_idx = asm.node_dofs[masters].ravel() if masters else np.zeros(0, int)
    TG = guyan_transform(asm.stiffness, m_idx, asm.labels)
    K = TG.T @ asm.stiffness @ TG
    M = TG.T @ asm.mass @ TG
    slaves = [i for i in range(len(model.node_names)) if i not in masters]
    rows = np.concatenate([np.arange(6 * i, 6 * i + 6) for i in slaves]) if slaves else np.zeros(0, int)
    return Condensed(0.5 * (K + K.T), 0.5 * (M + M.T), asm.node_map[rows] @ TG)


def guyan_transform(K: np.ndarray, m_idx: np.ndarray,
                    labels: Sequence[tuple[str, str]]) -> np.ndarray:
    """T_G = [I; T_ms] (in the DOF order of K), T_ms = -K_ss^-1 K_sm, for master DOFs ``m_idx``.

    Raises
    ------
    MechanismError
        If K_ss is singular.
    """
    n = K.shape[0]
    m_idx = np.asarray(m_idx, int)
    s_idx = np.setdiff1d(np.arange(n), m_idx)
    TG = np.zeros((n, m_idx.size))
    TG[m_idx, np.arange(m_idx.size)] = 1.0
    if s_idx.size == 0:
        return TG
    Kss = K[np.ix_(s_idx, s_idx)]
    Ksm = K[np.ix_(s_idx, m_idx)]
    diag = np.diag(Kss)

    def fail(local: int, what: str) -> None:
        node, comp = labels[int(s_idx[local])]
        raise MechanismError(f"the slave part is a mechanism: node {node!r} DOF {comp!r} is free "
                             f"({what}); attach that node to a body, give its joint a rotational "
                             "stiffness or add an element", node=node, component=comp)

    if np.any(diag <= 0):
        fail(int(np.argmax(diag <= 0)), "no stiffness at all")
    # Jacobi scaling puts translations [N/m] and rotations [N m/rad] on one footing: the scaled
    # eigenvalues of a well-posed model lie within a few decades of 1, a singular one at ~1e-16.
    scale = 1.0 / np.sqrt(diag)
    Kss_scaled = Kss * scale[:, None] * scale[None, :]
    w, v = np.linalg.eigh(Kss_scaled)
    if w[0] <= 1e-12 * w[-1]:
        fail(int(np.argmax(np.abs(v[:, 0]))), f"a zero-stiffness mode, scaled eigenvalue {w[0]:.1e}")
    factor = scipy.linalg.cho_factor(Kss_scaled)
    TG[s_idx] = -scale[:, None] * scipy.linalg.cho_solve(factor, Ksm * scale[:, None])
    return TG
