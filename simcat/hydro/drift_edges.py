"""An edge-aware quadrature of the drift's velocity terms at a hull's sharp edges.

At a sharp convex edge of the hull (a bilge, a box's vertical corner) the fluid fills a wedge of
angle pi + theta, theta the angle between the two faces' normals, and the potential behaves as
r^nu (nu = pi / (pi + theta), 2/3 at a right-angle bilge): the velocity is singular as r^(nu - 1)
(r^(-1/3)) and its square as r^(2 nu - 2). The pressure integration's velocity terms (Pinkster's
II, rho/4 int |grad phi|^2 N dS, and III, linear in grad phi) sampled at the panel centres miss
most of that singular part on the row of panels next to the edge (the midpoint rule gives
2^(2/3) / 3 = 0.53 of int_0^h r^(-2/3) dr).

The rule here (product integration) replaces, on each panel F of that row, the midpoint value by
the exact integral of a two-term fit along the distance r from the edge,

    v(r) = a + b r^s,    s = nu - 1,

through the velocities at F's centre (r = d1) and at the centre of the next panel G inward
(r = d2) per component and problem; so the velocity terms stay Hermitian (bilinear) forms in the
panel velocities: on F

    int_F |v|^2 dA = L [v1, v2]^H M^T K M [v1, v2],     int_F v dA = L [h, h^(s+1)/(s+1)] M [v1, v2],

with h F's width across the edge, L = area / h its length along it, M the fit's 2 x 2 matrix
(a, b from v1, v2) and K the Gram matrix of (1, r^s) on [0, h]. A velocity constant over the two
panels gives the midpoint value exactly. The normal, the motion and the arm (smooth) are F's.

An edge is sharp when its two faces' normals differ by more than :data:`EDGE_ANGLE_DEG` and it
is convex (the neighbour lies behind F's plane) and not on the waterline z = 0. A panel takes
the rule when it is a quadrilateral with exactly one sharp edge, its opposite edge not sharp and
shared with one other panel; the others (a corner panel of a box, triangles) keep the midpoint.

Measured (``validation/drift_edge_quadrature.py``, docs/drift.md) the rule over-corrects on
every hull tried: the BEM's constant-strength panels do not carry the edge singularity, and the
velocity at the centre of the panel next to the edge overshoots the field's, which the fit
amplifies. It is therefore off by default (``drift_operator(edge_quadrature=False)``), and
neither the QTF (:mod:`simcat.hydro.qtf`) nor the hinge-mode pieces (:mod:`simcat.hydro.drift_modes`)
use it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

EDGE_ANGLE_DEG = 60.0
"""Normals differing by more than this [deg] make a sharp edge (a faceted smooth hull's panels,
at most 45 deg apart on simcat's coarsest cylinder, do not)."""


@dataclass(frozen=True)
class EdgeRule:
    """The quadrature of the velocity terms on the panels next to sharp edges.

    Attributes
    ----------
    first : ndarray (e,) int
        The panel F next to the edge.
    samples : ndarray (e, 2) int
        The two panels whose centre velocities the fit passes through (F and G, the panel
        inward of F).
    quadratic : ndarray (e, 2, 2)
        W with int_F |v|^2 dA = [v_F, v_G]^H W [v_F, v_G] [m^2].
    linear : ndarray (e, 2)
        w with int_F v dA = w . [v_F, v_G] [m^2].
    exponent : ndarray (e,)
        s = nu - 1 of each edge [-].
    """

    first: np.ndarray
    samples: np.ndarray
    quadratic: np.ndarray
    linear: np.ndarray
    exponent: np.ndarray

    def __len__(self) -> int:
        return len(self.first)


def no_rule() -> EdgeRule:
    """The empty rule (the midpoint everywhere)."""
    return EdgeRule(np.zeros(0, int), np.zeros((0, 2), int), np.zeros((0, 2, 2)), np.zeros((0, 2)), np.zeros(0))


def _canonical_vertices(vertices: np.ndarray) -> np.ndarray:
    """Index of each vertex's position among the distinct positions (duplicates merged)."""
    scale = max(float(np.abs(vertices).max(initial=0.0)), 1.0)
    key = np.round(vertices / (1e-7 * scale)).astype(np.int64)
    _, index = np.unique(key, axis=0, return_inverse=True)
    return np.asarray(index).reshape(-1)


def _edge_map(faces: np.ndarray) -> dict[tuple[int, int], list[tuple[int, int]]]:
    """{(va, vb) sorted: [(face, local edge index)]} over the faces' distinct edges."""
    edges: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for f, face in enumerate(faces):
        for k in range(len(face)):
            a, b = int(face[k]), int(face[(k + 1) % len(face)])
            if a != b:
                edges.setdefault((min(a, b), max(a, b)), []).append((f, k))
    return edges


def _fit_weights(d1: float, d2: float, h: float, length: float, s: float) -> tuple[np.ndarray, np.ndarray]:
    """(W (2, 2), w (2,)) of the fit v = a + b r^s through (d1, v1), (d2, v2) on [0, h]."""
    p1, p2 = d1 ** s, d2 ** s
    det = p1 - p2
    M = np.array([[-p2 / det, p1 / det], [1.0 / det, -1.0 / det]])        # (a, b) = M (v1, v2)
    gram = np.array([[h, h ** (s + 1) / (s + 1)], [h ** (s + 1) / (s + 1), h ** (2 * s + 1) / (2 * s + 1)]])
    return length * M.T @ gram @ M, length * np.array([h, h ** (s + 1) / (s + 1)]) @ M


def edge_rule(vertices: np.ndarray, faces: np.ndarray, centres: np.ndarray, normals: np.ndarray,
              areas: np.ndarray, *, angle_deg: float = EDGE_ANGLE_DEG, waterline_tol: float = 1e-6) -> EdgeRule:
    """The :class:`EdgeRule` of a hull mesh.

    Parameters
    ----------
    vertices : ndarray (nv, 3)
        [m].
    faces : ndarray (nf, 4) int
        Quadrilaterals (a triangle repeats a vertex), in the order of ``centres``.
    centres, normals, areas : ndarray (nf, 3), (nf, 3), (nf,)
        The panels' centres [m], unit normals out of the hull and areas [m^2].
    angle_deg : float
        Sharp-edge threshold between the normals [deg].
    waterline_tol : float
        An edge with both ends within this of z = 0 [m] is the waterline, not an edge.

    Returns
    -------
    EdgeRule
    """
    vertices = np.asarray(vertices, dtype=float)
    canon = _canonical_vertices(vertices)
    cfaces = canon[np.asarray(faces, dtype=int)]
    emap = _edge_map(cfaces)
    pos = np.zeros((int(canon.max(initial=-1)) + 1, 3))
    pos[canon] = vertices
    cos_limit = np.cos(np.deg2rad(angle_deg))
    sharp: dict[tuple[int, int], float] = {}
    for (a, b), owners in emap.items():
        if len(owners) != 2 or (abs(pos[a, 2]) < waterline_tol and abs(pos[b, 2]) < waterline_tol):
            continue
        f, g = owners[0][0], owners[1][0]
        c = float(np.clip(normals[f] @ normals[g], -1.0, 1.0))
        convex = float(normals[f] @ (centres[g] - centres[f])) < 0.0
        if c < cos_limit and convex:
            sharp[(a, b)] = float(np.arccos(c))
    per_face: dict[int, list[tuple[int, int, int]]] = {}
    for (a, b) in sharp:
        for f, k in emap[(a, b)]:
            per_face.setdefault(f, []).append((k, a, b))
    rows = []
    for f, found in per_face.items():
        face = cfaces[f]
        if len(found) != 1 or len(set(face.tolist())) != 4:
            continue
        k, a, b = found[0]
        c0, c1 = int(face[(k + 2) % 4]), int(face[(k + 3) % 4])
        opposite = (min(c0, c1), max(c0, c1))
        if opposite in sharp or len(emap.get(opposite, [])) != 2:
            continue
        g = next(o for o, _ in emap[opposite] if o != f)
        pair = (f, g)
        t = (pos[b] - pos[a]) / np.linalg.norm(pos[b] - pos[a])

        def dist(x: np.ndarray, a: int = a, t: np.ndarray = t) -> float:
            v = x - pos[a]
            return float(np.linalg.norm(v - (v @ t) * t))

        h = 0.5 * (dist(pos[c0]) + dist(pos[c1]))
        d1, d2 = dist(centres[f]), dist(centres[g])
        if not 0.0 < d1 < h < d2:
            continue
        s = np.pi / (np.pi + sharp[(a, b)]) - 1.0
        W, w = _fit_weights(d1, d2, h, float(areas[f]) / h, s)
        rows.append((f, pair, W, w, s))
    if not rows:
        return no_rule()
    return EdgeRule(first=np.array([r[0] for r in rows]), samples=np.array([r[1] for r in rows]),
                    quadratic=np.array([r[2] for r in rows]), linear=np.array([r[3] for r in rows]),
                    exponent=np.array([r[4] for r in rows]))


def mesh_edge_rule(mesh: Any) -> EdgeRule:
    """:func:`edge_rule` of a plain Capytaine mesh (its faces in their order)."""
    return edge_rule(np.asarray(mesh.vertices), np.asarray(mesh.faces), np.asarray(mesh.faces_centers),
                     np.asarray(mesh.faces_normals), np.asarray(mesh.faces_areas))


def squared_velocity(rule: EdgeRule, areas: np.ndarray, weight: np.ndarray, Va: np.ndarray,
                     Vb: np.ndarray) -> np.ndarray:
    """sum_F weight_F,i int_F conj(v_a) . v_b dA over all panels, the edge rows by the rule.

    Parameters
    ----------
    rule : EdgeRule
    areas : ndarray (p,)
        [m^2].
    weight : ndarray (p, m)
        Per panel and row i (the generalised normal N).
    Va, Vb : ndarray (p, 3, n+1) complex
        Velocities per column (Va conjugated).

    Returns
    -------
    ndarray (m, n+1, n+1) complex
    """
    plain = areas.copy()
    plain[rule.first] = 0.0
    out = np.einsum("p,pi,pka,pkc->iac", plain, weight, Va.conj(), Vb)
    if len(rule):
        A, B = Va[rule.samples], Vb[rule.samples]  # (e, 2, 3, n+1)
        out += np.einsum("ei,est,eska,etkc->iac", weight[rule.first], rule.quadratic, A.conj(), B)
    return out


def panel_average(rule: EdgeRule, areas: np.ndarray, V: np.ndarray) -> np.ndarray:
    """V with each edge-row panel's value replaced by the rule's mean over the panel
    (int_F v dA / area_F), for the terms linear in the velocity."""
    if not len(rule):
        return V
    out = V.copy()
    out[rule.first] = (np.einsum("es,eska->eka", rule.linear, V[rule.samples])
                       / areas[rule.first][:, None, None])
    return out
