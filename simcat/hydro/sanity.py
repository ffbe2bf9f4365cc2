"""Sanity of the physical model, checked before any BEM work: mesh files, hulls, statics and
the points where connectors and contacts attach.

Every check refuses with a one-line :class:`~simcat.errors.CaseError` naming the case file,
the dotted key and the value, and saying what would make it valid. The application calls them
(:mod:`simcat.app.preflight`): :func:`check_mesh_file` when the case loads, the others before a
configuration's BEM (:meth:`simcat.app.pipeline.Pipeline.database`), so nothing is solved or
written for a case that fails them. What is checked, and within what:

- **Mesh files** (:func:`check_mesh_file`, in :mod:`simcat.hydro.sanity_mesh`): readable,
  loadable by Capytaine, with panels below the waterline of the hull frame and none lying on
  it (a deck or lid at z = 0 would cancel the waterplane), normals consistent between
  neighbours and pointing out of the hull, and closed below the waterline: the three
  divergence-theorem volumes int x n_x dS, int y n_y dS, int z n_z dS of the wetted surface
  (open at z = 0, where the waterplane adds nothing to any of them) agree within
  :data:`CLOSURE_TOLERANCE`.
- **Hulls** (:func:`check_hull`): in the global frame the wetted mesh reaches the still
  waterline z = 0 and no higher (within :data:`GEOMETRY_RTOL` of the hull's size), its keel lies
  above the sea floor, its waterplane area is > 0, and its displaced volume agrees with the
  hull's closed form (:meth:`simcat.case.Hull.closed_form_volume`) within
  :data:`VOLUME_TOLERANCE`, after the known deficit of a cylinder's inscribed polygon (logged as
  a warning when that deficit alone exceeds the tolerance).
- **Overlaps** (:func:`check_overlaps`): no panel centre of one hull of a configuration lies
  inside another hull's volume or on its wetted surface (coincident panels make the BEM
  singular); two bodies at the same place fail on every panel.
- **Statics** (:func:`check_statics`): each body's effective metacentric heights, roll and
  pitch, with the stiffness of the connectors and moorings on its own DOFs, exceed
  :data:`GM_FRACTION` of its waterplane's largest dimension; the bodies tied together pass the
  same test as one system; the weight and buoyancy stated leave each body within
  :data:`STATIC_ANGLE` of its stated attitude. ``allow_unstable = true`` on a ``[[bodies]]``
  entry (on every member, for a group) waives both for that body.
- **Attachments** (:func:`check_attachment`): a connector node or contact point stands within
  :data:`ATTACHMENT_FRACTION` of its body's largest dimension from the box bounding the body's
  wetted hulls.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..case import BodySpec, Case
from ..conventions import dof_names
from ..errors import CaseError
from .bodies import RigidBody, body_matrices
from .database import BodyInfo
from .hydrostatics import mesh_integrals
from .meshing import PanelMesh, hull_mesh
from .sanity_mesh import CLOSURE_TOLERANCE as CLOSURE_TOLERANCE
from .sanity_mesh import GEOMETRY_RTOL, _point
from .sanity_mesh import check_mesh_file as check_mesh_file
from .sanity_mesh import mesh_problem as mesh_problem

log = logging.getLogger(__name__)

VOLUME_TOLERANCE = 0.01
"""Largest relative difference between a hull's meshed and closed-form displaced volume [-]:
the tolerance within which a stated mass is taken as the displaced mass
(:data:`simcat.hydro.bodies.MASS_TOLERANCE`), so the mesh's displacement may not drift further
from the hull's than the mass may from the displacement."""

WATERPLANE_RTOL = 1e-6
"""A waterplane area below this fraction of the square of the hull's horizontal extent counts
as none [-] (a hull touching the waterline at a point or an edge)."""

GM_FRACTION = 5e-4
"""Least effective metacentric height, as a fraction of the body's waterplane's largest
dimension [-]: a GM at or below it counts as zero. 0.05 % is 4.6 cm for the shipped 91.44 m
barge (whose GM is 14.6 m), 0.15 m -- the IMO Intact Stability Code's least initial GM -- for
a 300 m hull, and far above the round-off of the panel integrals (exact for flat panels)."""

STATIC_ANGLE = float(np.deg2rad(1.0))
"""Largest static heel or trim [rad] (1 deg) that the stated weight and buoyancy may leave
with the linear restoring: beyond it the stated position is no equilibrium and the BEM's mesh
and the linear hydrostatics describe another attitude (1 deg moves the deck edge of the
shipped 27.43 m barge by 0.24 m, 6 % of its 4 m draft)."""

ATTACHMENT_FRACTION = 0.25
"""Largest distance of an attachment point from the box bounding its body's wetted hulls, as a
fraction of the body's largest dimension [-]. A quarter takes deck structures, fairleads and
pads overhanging a hull (the mating case's LMU pads stand 16.6 m from barge1's wetted box,
0.18 of its 91.44 m length) and refuses a point on the wrong body (the other barge's deck edge
is 41 m away, 0.45 of it) or in the wrong unit."""


# -- hulls ------------------------------------------------------------------------------------
def _hull_key(case: Case, spec: BodySpec) -> str:
    return f"bodies[{[b.name for b in case.bodies].index(spec.name)}]"


def check_hull(case: Case, spec: BodySpec, mesh: PanelMesh | None = None) -> PanelMesh:
    """Refuse a hull that does not float through the waterline above the sea floor, or whose
    mesh's volume is not the hull's.

    Parameters
    ----------
    case : Case
    spec : BodySpec
        One of ``case.bodies``.
    mesh : PanelMesh, optional
        Its wetted mesh in the global frame (:func:`simcat.hydro.meshing.hull_mesh` by default).

    Returns
    -------
    PanelMesh
        The mesh checked.
    """
    file, key = str(case.path), _hull_key(case, spec)
    mesh = hull_mesh(spec, panel_size=case.mesh.panel_size, grading=case.mesh.grading) if mesh is None else mesh
    corners = mesh.corners.reshape(-1, 3)
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    size = float(np.max(hi - lo))
    tol = GEOMETRY_RTOL * max(size, 1e-9)
    frame = ("a box's or cylinder's hull frame has its origin on the still waterline, so position z "
             "must be 0 (a hull floating deeper takes a larger draft)" if spec.hull.kind != "mesh"
             else "a mesh file is cut at z = 0 of its own frame, the still waterline, so position z "
             "must be 0 (move the mesh in its file instead)")
    if hi[2] > tol:
        where = (f"lifts the whole hull out of the water (keel at z = {lo[2]:+.4g} m)" if lo[2] >= -tol
                 else f"lifts the hull's top to z = {hi[2]:+.4g} m, above the waterline (panels above "
                      "the free surface)")
        raise CaseError(file, f"{key}.position", f"{where}: {frame}", spec.position.tolist())
    if hi[2] < -tol:
        raise CaseError(file, f"{key}.position", f"sinks the hull's top to z = {hi[2]:+.4g} m: a fully "
                        "submerged hull has no waterplane, hence no hydrostatic restoring in heave, "
                        f"roll and pitch; simcat's hulls cross the waterline: {frame}",
                        spec.position.tolist())
    depth = case.environment.water_depth
    if np.isfinite(depth) and lo[2] <= -depth + tol:
        sub, value = ((f"{key}.hull.draft", spec.hull.draft) if spec.hull.kind != "mesh"
                      else (f"{key}.hull.file", str(spec.hull.file)))
        raise CaseError(file, sub, f"puts the keel at z = {lo[2]:.4g} m, at or below the sea floor "
                        f"(water depth {depth:g} m): the hull must float clear of it", value)
    w = mesh_integrals(mesh)
    extent = float(np.max(hi[:2] - lo[:2]))
    if not w.area > WATERPLANE_RTOL * extent**2:
        sub, value = ((f"{key}.hull", spec.hull.kind) if spec.hull.kind != "mesh"
                      else (f"{key}.hull.file", str(spec.hull.file)))
        raise CaseError(file, sub, f"has no waterplane (area {w.area:.3g} m^2 at z = 0): the hull only "
                        "touches the waterline, so nothing restores its heave, roll and pitch; it must "
                        "cross the waterline", value)
    if not w.volume > 0:
        raise CaseError(file, f"{key}.hull", f"displaces no water (volume {w.volume:.6g} m^3 from its "
                        "mesh): its normals point into the hull or it is not closed below the waterline",
                        spec.hull.kind)
    _check_volume(case, spec, mesh, w.volume, tol)
    return mesh


def polygon_factor(spec: BodySpec, mesh: PanelMesh) -> float:
    """The ratio of the volume a hull's panels can hold to its closed form [-]: 1 for a box,
    n sin(2 pi / n) / (2 pi) for a cylinder meshed as an inscribed polygon of n sides."""
    if spec.hull.kind != "cylinder":
        return 1.0
    local = mesh.vertices[np.unique(mesh.faces)] - spec.position
    rim = local[(np.abs(local[:, 2]) <= GEOMETRY_RTOL * spec.hull.draft)
                & (np.hypot(local[:, 0], local[:, 1]) > 0.5 * spec.hull.radius)]
    n = len(np.unique(np.round(np.arctan2(rim[:, 1], rim[:, 0]), 9)))
    return float(n * np.sin(2 * np.pi / n) / (2 * np.pi)) if n >= 3 else 1.0


def _check_volume(case: Case, spec: BodySpec, mesh: PanelMesh, volume: float, tol: float) -> None:
    closed = spec.hull.closed_form_volume()
    if closed is None:
        return
    factor = polygon_factor(spec, mesh)
    error = abs(volume - factor * closed) / closed
    key = _hull_key(case, spec)
    if error > VOLUME_TOLERANCE:
        raise CaseError(str(case.path), f"{key}.hull", f"its mesh displaces {volume:.6g} m^3 where the "
                        f"{spec.hull.kind}'s closed form gives {closed:.6g} m^3"
                        + (f" ({factor:.4f} of it for the inscribed polygon)" if factor != 1.0 else "")
                        + f": {error:.1%} apart, more than {VOLUME_TOLERANCE:.0%}; simcat's panels of "
                        "this hull are wrong (please report it)", spec.hull.kind)
    if 1.0 - factor > VOLUME_TOLERANCE:
        limit = 2 * np.pi * spec.hull.radius / 24
        log.warning("%s: %s.hull: the cylinder's inscribed-polygon mesh holds %.1f%% less volume and "
                    "waterplane than the circle (mass = \"displacement\" follows the mesh); a "
                    "panel_size below %.3g m keeps it within %.0f%%", case.path, key,
                    100 * (1 - factor), limit, 100 * VOLUME_TOLERANCE)


def check_overlaps(case: Case, specs: Sequence[BodySpec], meshes: Sequence[PanelMesh]) -> None:
    """Refuse hulls (of one configuration) that overlap or touch.

    A panel centre of one hull inside another's volume, or on its wetted surface (within
    :data:`GEOMETRY_RTOL` of its size), is refused; boxes and cylinders are tested in closed
    form, a mesh hull by the winding number of its surface closed by its mirror image in z = 0.
    """
    boxes = [np.array([m.corners.reshape(-1, 3).min(axis=0), m.corners.reshape(-1, 3).max(axis=0)])
             for m in meshes]
    for i, (spec_a, mesh_a) in enumerate(zip(specs, meshes, strict=True)):
        centres = mesh_a.centers
        for j, (spec_b, mesh_b) in enumerate(zip(specs, meshes, strict=True)):
            if i == j:
                continue
            lo, hi = boxes[j]
            tol = GEOMETRY_RTOL * float(np.max(hi - lo))
            near = np.all((centres >= lo - tol) & (centres <= hi + tol), axis=1)
            if not near.any():
                continue
            where = np.zeros(len(centres), dtype=int)
            where[near] = _classify(spec_b, mesh_b, centres[near], tol)
            if not where.any():
                continue
            inside = int(np.sum(where == 2))
            first = centres[np.flatnonzero(where)[0]]
            if np.all(where == 1) and len(mesh_b.faces) == len(centres):
                what = (f"stands where hull {spec_b.name!r} stands: all {len(centres)} panels of "
                        f"{spec_a.name!r} lie on its wetted surface (coincident panels make the BEM singular)")
            elif inside:
                what = (f"overlaps hull {spec_b.name!r}: {inside} panel centres of {spec_a.name!r} lie "
                        f"inside it (first at {_point(first)})")
            else:
                what = (f"touches hull {spec_b.name!r}: {int(np.sum(where == 1))} panels of "
                        f"{spec_a.name!r} lie on its wetted surface (first at {_point(first)}); "
                        "coincident panels make the BEM singular")
            later = max(i, j)
            spec_l = specs[later]
            raise CaseError(str(case.path), f"{_hull_key(case, spec_l)}.position",
                            f"hull {spec_a.name!r} {what}: place the hulls apart (two bodies cannot "
                            "stand at one place), or leave the shared faces unmeshed with omit_faces",
                            spec_l.position.tolist())


def _classify(spec: BodySpec, mesh: PanelMesh, points: np.ndarray, tol: float) -> np.ndarray:
    """0 outside the hull, 1 on its wetted surface, 2 inside its volume (z <= 0), per point."""
    p = points - spec.position
    hull = spec.hull
    out = np.zeros(len(p), dtype=int)
    x, y, z = p.T
    if hull.kind == "box":
        a, b, t = hull.length / 2, hull.beam / 2, hull.draft
        inside = (np.abs(x) < a - tol) & (np.abs(y) < b - tol) & (z > -t + tol) & (z < -tol)
        within = (np.abs(x) <= a + tol) & (np.abs(y) <= b + tol) & (z >= -t - tol) & (z <= tol)
        faces = {"bottom": np.abs(z + t) <= tol, "fore": np.abs(x - a) <= tol,
                 "aft": np.abs(x + a) <= tol, "port": np.abs(y - b) <= tol,
                 "starboard": np.abs(y + b) <= tol}
        meshed = [m for f, m in faces.items() if f not in hull.omit_faces]
        on = within & np.any(meshed, axis=0)
    elif hull.kind == "cylinder":
        r, R, t = np.hypot(x, y), hull.radius, hull.draft
        inside = (r < R - tol) & (z > -t + tol) & (z < -tol)
        on = ((np.abs(r - R) <= tol) & (z >= -t - tol) & (z <= tol)) | ((np.abs(z + t) <= tol) & (r <= R + tol))
    else:
        w = winding_number(points, mesh)
        inside, on = w > 0.75, (w > 0.25) & (w <= 0.75)
    out[on] = 1
    out[inside] = 2
    return out


def winding_number(points: np.ndarray, mesh: PanelMesh) -> np.ndarray:
    """Winding number of a wetted surface closed by its mirror image in z = 0 about each point
    (1 inside the hull, 0 outside, 1/2 on a face), from the solid angles of its triangles
    (Van Oosterom and Strackee's formula)."""
    corners = mesh.corners
    tris = np.concatenate([corners[:, [0, 1, 2]], corners[:, [0, 2, 3]]])
    mirrored = tris[:, ::-1].copy()
    mirrored[..., 2] *= -1   # the image in z = 0, its vertex order reversed to face outward
    tris = np.concatenate([tris, mirrored])
    out = np.empty(len(points))
    chunk = max(1, 200_000 // max(len(tris), 1))   # (chunk, triangles, 3, 3) floats: ~15 MB
    for s in range(0, len(points), chunk):
        p = points[s:s + chunk, None, None, :]
        r = tris[None] - p                                  # (p, m, 3, 3)
        a, b, c = r[..., 0, :], r[..., 1, :], r[..., 2, :]
        la, lb, lc = (np.linalg.norm(v, axis=-1) for v in (a, b, c))
        num = np.einsum("pmi,pmi->pm", a, np.cross(b, c))
        den = (la * lb * lc + np.einsum("pmi,pmi->pm", a, b) * lc + np.einsum("pmi,pmi->pm", b, c) * la
               + np.einsum("pmi,pmi->pm", c, a) * lb)
        out[s:s + chunk] = np.sum(2 * np.arctan2(num, den), axis=1) / (4 * np.pi)
    return out


def check_geometry(case: Case, configuration: str | None = None) -> None:
    """:func:`check_hull` on every hull of a configuration, then :func:`check_overlaps`."""
    specs = [case.body(h) for h in configuration_hulls(case, configuration)]
    meshes = [check_hull(case, s) for s in specs]
    check_overlaps(case, specs, meshes)


def configuration_hulls(case: Case, configuration: str | None = None) -> list[str]:
    """The names of the hulls of a configuration, in DOF order."""
    out: list[str] = []
    for member in case.configuration(configuration).members:
        try:
            out += list(case.group(member).members)
        except KeyError:
            out.append(member)
    return out


# -- statics ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class StaticModel:
    """The bodies of a configuration without hydrodynamics: what the condensation of the
    connectors needs (:func:`simcat.connectors.build_connectors`) before any BEM.

    Attributes
    ----------
    dof_names : tuple of str
    bodies : tuple of BodyInfo
    mass_matrix, hydrostatic_stiffness : ndarray (n, n)
        About each body's reference point.
    omega : ndarray
        The case's BEM frequencies [rad/s] (the penalty scale of hinges and rigid links).
    """

    dof_names: tuple[str, ...]
    bodies: tuple[BodyInfo, ...]
    mass_matrix: np.ndarray
    hydrostatic_stiffness: np.ndarray
    omega: np.ndarray
    added_mass_inf: None = None


def static_model(case: Case, bodies: Sequence[RigidBody]) -> StaticModel:
    """The :class:`StaticModel` of ``bodies`` (:func:`simcat.hydro.bodies.configuration_bodies`)."""
    mass, stiffness = body_matrices(list(bodies), rho=case.environment.rho, g=case.environment.g, modes=False)
    return StaticModel(dof_names=tuple(n for b in bodies for n in dof_names(b.name)),
                       bodies=tuple(replace(b.info(), modes=()) for b in bodies), mass_matrix=mass,
                       hydrostatic_stiffness=stiffness,
                       omega=np.asarray(case.hydrodynamics.omega, dtype=float))


def metacentric_heights(body: RigidBody, added_stiffness: np.ndarray | None = None, *,
                        rho: float, g: float) -> np.ndarray:
    """Effective metacentric heights [GM_roll, GM_pitch] [m] of one body.

    The heave, roll and pitch block R of the body's hydrostatic stiffness (plus
    ``added_stiffness``, 6x6, the connectors' and moorings' on its DOFs) is condensed on heave
    (heave free: S = R_rr - R_rh R_hh^-1 R_hr, the restoring about the centre of flotation,
    whatever the reference point), and GM = diag(S) / (m g). Without connectors and with the
    mass the displaced mass, GM = KB + BM - KG with BM = I / V, I the waterplane's second
    moment about its own centroid.
    """
    S = _condensed(_restoring(body, added_stiffness, rho=rho, g=g))
    return np.diag(S) / (body.mass * g)


def _restoring(body: RigidBody, added: np.ndarray | None, *, rho: float, g: float) -> np.ndarray:
    C = body.hydrostatic_stiffness(rho=rho, g=g)
    if added is not None:
        C = C + np.asarray(added, dtype=float)
    R = C[2:5, 2:5]
    return 0.5 * (R + R.T)


def _condensed(R: np.ndarray) -> np.ndarray:
    """Roll-pitch block of a (heave, roll, pitch) stiffness with heave eliminated."""
    return R[1:, 1:] - np.outer(R[1:, 0], R[0, 1:]) / R[0, 0]


def _extent(body: RigidBody) -> float:
    """Largest horizontal dimension of a body's waterplane (its hulls' wetted box) [m]."""
    pts = np.concatenate([m.corners.reshape(-1, 3) for m in body.meshes])
    return float(np.max(np.ptp(pts[:, :2], axis=0)))


def _body_entry(case: Case, body: RigidBody) -> tuple[str, object, bool]:
    """(dotted key, value, exempt) of a configuration body for the messages."""
    if len(body.hulls) == 1 and body.hulls[0].name == body.name:
        spec = body.hulls[0]
        return f"{_hull_key(case, spec)}.center_of_gravity", spec.center_of_gravity.tolist(), spec.allow_unstable
    index = [g.name for g in case.groups].index(body.name)
    return (f"groups[{index}].members", list(case.groups[index].members),
            all(h.allow_unstable for h in body.hulls))


def check_statics(case: Case, bodies: Sequence[RigidBody], added_stiffness: np.ndarray | None = None,
                  *, where: str = "") -> None:
    """Refuse bodies without positive restoring in roll and pitch, or not at rest.

    Parameters
    ----------
    case : Case
    bodies : sequence of RigidBody
        A configuration's bodies, in DOF order.
    added_stiffness : ndarray (6N, 6N), optional
        The connectors' and moorings' stiffness on the bodies' DOFs [N/m, N, N m/rad].
    where : str
        Appended to the messages (e.g. which variant's connectors).

    Raises
    ------
    CaseError
        A body's effective metacentric height (:func:`metacentric_heights`) at or below
        :data:`GM_FRACTION` of its waterplane's largest dimension, alone (with the connectors
        on its own DOFs) or in the system the connectors tie; a static heel or trim beyond
        :data:`STATIC_ANGLE`. Bodies with ``allow_unstable`` are exempt.
    """
    env = case.environment
    rho, g = env.rho, env.g
    n = 6 * len(bodies)
    K = np.zeros((n, n)) if added_stiffness is None else np.asarray(added_stiffness, dtype=float)
    checked: list[int] = []
    how = (f"with the connectors' and moorings' stiffness{where}, (C + K)/(m g)" if np.any(K)
           else "KB + BM - KG")
    for i, body in enumerate(bodies):
        key, value, exempt = _body_entry(case, body)
        if exempt:
            continue
        checked.append(i)
        block = K[6 * i:6 * i + 6, 6 * i:6 * i + 6]
        gm = metacentric_heights(body, block, rho=rho, g=g)
        least = GM_FRACTION * _extent(body)
        S = _condensed(_restoring(body, block, rho=rho, g=g)) / (body.mass * g)
        weakest = float(np.linalg.eigvalsh(S).min())
        for axis, value_gm in (("roll", gm[0]), ("pitch", gm[1]), ("roll-pitch", weakest)):
            if value_gm <= least:
                raise CaseError(str(case.path), key,
                                f"body {body.name!r}: its {axis} metacentric height ({how}) GM = "
                                f"{value_gm:.4g} m is not above {least:.3g} m ({GM_FRACTION:.2%} of its "
                                f"{_extent(body):.4g} m waterplane): it would capsize; lower the centre of "
                                "gravity, or set allow_unstable = true if something simcat does not model "
                                "holds it", value)
        _check_rest(case, body, block, key, value, where)
    _check_system(case, [bodies[i] for i in checked], checked, K, where)


def _check_rest(case: Case, body: RigidBody, block: np.ndarray, key: str, value: object, where: str) -> None:
    """Refuse a body whose stated weight and buoyancy heel or trim it beyond STATIC_ANGLE."""
    rho, g = case.environment.rho, case.environment.g
    V = body.integrals.volume
    B, G, r = body.integrals.center_of_buoyancy, body.center_of_gravity, body.reference_point
    force = g * np.array([rho * V - body.mass,
                          rho * V * (B[1] - r[1]) - body.mass * (G[1] - r[1]),
                          -(rho * V * (B[0] - r[0]) - body.mass * (G[0] - r[0]))])
    R = _restoring(body, block, rho=rho, g=g)
    heel, trim = np.linalg.solve(R, force)[1:]
    angle = max(abs(heel), abs(trim))
    if angle > STATIC_ANGLE:
        what = "heel" if abs(heel) >= abs(trim) else "trim"
        offset = np.hypot(*(G[:2] - B[:2]))
        raise CaseError(str(case.path), key,
                        f"body {body.name!r}: its centre of gravity {_point(G)} stands {offset:.4g} m off "
                        f"the vertical through its centre of buoyancy {_point(B)}; the linear restoring"
                        f"{where} would hold it at a static {what} of {np.rad2deg(angle):.3g} deg, beyond "
                        f"{np.rad2deg(STATIC_ANGLE):.0f} deg: the stated position is no equilibrium; put "
                        "G over B, or set allow_unstable = true if something simcat does not model "
                        "holds it", value)


def _check_system(case: Case, bodies: list[RigidBody], indices: list[int], K: np.ndarray, where: str) -> None:
    """The bodies tied by the connectors as one system: the heave-condensed roll-pitch
    stiffness of all of them, scaled by m g D per body, has no eigenvalue at or below
    GM_FRACTION (a necessary condition of stability that each body alone may pass when
    connectors credit it with another body's restoring)."""
    if len(bodies) < 2 or not np.any(K):
        return
    rho, g = case.environment.rho, case.environment.g
    dofs = np.array([6 * i + k for i in indices for k in (2, 3, 4)])
    C = np.zeros((len(dofs), len(dofs)))
    for j, body in enumerate(bodies):
        C[3 * j:3 * j + 3, 3 * j:3 * j + 3] = _restoring(body, None, rho=rho, g=g)
    R = C + K[np.ix_(dofs, dofs)]
    R = 0.5 * (R + R.T)
    heave = np.arange(0, len(dofs), 3)
    rot = np.setdiff1d(np.arange(len(dofs)), heave)
    S = R[np.ix_(rot, rot)] - R[np.ix_(rot, heave)] @ np.linalg.solve(R[np.ix_(heave, heave)],
                                                                       R[np.ix_(heave, rot)])
    scale = np.repeat([np.sqrt(b.mass * g * _extent(b)) for b in bodies], 2)
    lam, vec = np.linalg.eigh(S / np.outer(scale, scale))
    if lam[0] <= GM_FRACTION:
        share = np.abs(vec[:, 0])
        k = int(np.flatnonzero(share >= share.max() * (1 - 1e-9))[0])   # the first of equals
        body = bodies[k // 2]
        key, value, _ = _body_entry(case, body)
        raise CaseError(str(case.path), key,
                        f"the bodies tied by the connectors{where} have a mode without restoring, mostly "
                        f"{body.name}.{('roll', 'pitch')[k % 2]}: effective GM {lam[0] * _extent(body):.4g} m, "
                        f"not above {GM_FRACTION * _extent(body):.3g} m ({GM_FRACTION:.2%} of its waterplane); "
                        "they would capsize together: lower the centres of gravity or stiffen the "
                        "connectors, or set allow_unstable = true on the bodies something simcat does not "
                        "model holds", value)


# -- attachment points ------------------------------------------------------------------------
def body_box(case: Case, name: str, meshes: dict[str, PanelMesh] | None = None) -> np.ndarray:
    """The box bounding the wetted hulls of a body or group, global frame: [[x, y, z] min,
    [x, y, z] max] [m]. ``meshes`` caches hull meshes by hull name."""
    try:
        hulls = case.group(name).members
    except KeyError:
        hulls = (name,)
    cache = {} if meshes is None else meshes
    corners = []
    for h in hulls:
        if h not in cache:
            cache[h] = hull_mesh(case.body(h), panel_size=case.mesh.panel_size, grading=case.mesh.grading)
        corners.append(cache[h].corners.reshape(-1, 3))
    pts = np.concatenate(corners)
    return np.array([pts.min(axis=0), pts.max(axis=0)])


def check_attachment(case: Case, body: str, point: np.ndarray, *, file: str, key: str, what: str,
                     meshes: dict[str, PanelMesh] | None = None) -> None:
    """Refuse an attachment point far from its body.

    Parameters
    ----------
    case : Case
    body : str
        A body or group name (``"earth"`` is not checked).
    point : ndarray (3,)
        Global frame [m].
    file, key : str
        Where the point stands (for the message).
    what : str
        What attaches there, e.g. ``"connector 'beam_aft' node 'end1'"``.
    meshes : dict, optional
        Hull meshes by hull name, reused between calls.

    Raises
    ------
    CaseError
        The point is farther than :data:`ATTACHMENT_FRACTION` of the body's largest dimension
        from the box bounding its wetted hulls.
    """
    if body == "earth":
        return
    box = body_box(case, body, meshes)
    p = np.asarray(point, dtype=float)
    distance = float(np.linalg.norm(np.maximum(0.0, np.maximum(box[0] - p, p - box[1]))))
    size = float(np.max(box[1] - box[0]))
    allowed = ATTACHMENT_FRACTION * size
    if distance > allowed:
        span = ", ".join(f"{c} in [{box[0][k]:.4g}, {box[1][k]:.4g}]" for k, c in enumerate("xyz"))
        raise CaseError(file, key, f"{what} attaches to body {body!r} but stands {distance:.4g} m from "
                        f"its wetted hulls ({span} m); allowed {allowed:.4g} m ({ATTACHMENT_FRACTION:.0%} "
                        f"of its largest dimension {size:.4g} m): attach it to the body it stands on, "
                        "or correct the position", np.asarray(point).tolist())
