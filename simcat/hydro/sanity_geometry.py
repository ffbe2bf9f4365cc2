"""Sanity of the geometry beyond the hulls themselves: hinge lines, unmeshed faces, the keel's
clearance, the gap lid and the wave probes, checked before any BEM work.

Every refusal is a one-line :class:`~simcat.errors.CaseError` naming the case file, the
dotted key and the value; the application calls these checks
(:mod:`simcat.app.preflight`) with the hulls' checks:

- **Hinge lines** (:func:`check_hinge_lines`): the line of a ``[[groups.modes]]`` hinge passes
  within :data:`~simcat.hydro.sanity.ATTACHMENT_FRACTION` of each side's largest dimension of
  the box bounding that side's wetted hulls -- the connector nodes' rule, measured from the
  line.
- **Unmeshed faces** (:func:`check_omitted_faces`): a box's ``omit_faces`` entry is accepted
  only where another hull of the configuration closes it: a box whose opposite face lies in
  the same plane within :data:`OMIT_PLANE_FRACTION` of the panel size, faces it, covers all but
  :data:`OMIT_COVER_TOLERANCE` of its area and is left unmeshed too.
- **Keel clearance** (:func:`warn_keel_clearance`): warned of when below the panel size.
- **Gap lid** (:func:`check_gap_lid`): a lid only on a gap between hulls -- see
  :func:`gap_width_limit`; an explicit ``extent`` rectangle must stand within the attachment
  distance of two hulls.
- **Wave probes** (:func:`check_probes`): none inside a hull's waterline; a ``relative_to``
  point within the attachment distance of its body.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..case import BodySpec, Case
from ..conventions import wavenumber
from ..errors import CaseError
from .gaplid import find_gaps, waterline_boxes
from .meshing import PanelMesh, hull_mesh
from .sanity import (
    ATTACHMENT_FRACTION,
    GEOMETRY_RTOL,
    _hull_key,
    body_box,
    check_attachment,
    configuration_hulls,
    winding_number,
)
from .sanity_physics import warn_once

OMIT_PLANE_FRACTION = 0.01
"""Largest distance between an unmeshed face and the face closing it, as a fraction of the
panel size [-]: the slit left open between the two hulls is then below a hundredth of a panel,
which the BEM cannot see (2 cm at the shipped 2 m panels)."""

OMIT_COVER_TOLERANCE = 0.01
"""Largest fraction of an unmeshed face's area that the closing faces may leave uncovered [-]
(open to the sea): 1 %, a panel in a hundred, as the closure tolerance of mesh files."""

_OPPOSITE = {"fore": "aft", "aft": "fore", "port": "starboard", "starboard": "port"}
_FACE_AXIS = {"fore": (0, +1), "aft": (0, -1), "port": (1, +1), "starboard": (1, -1)}


# -- hinge lines ------------------------------------------------------------------------------
def line_box_distance(point: np.ndarray, axis: np.ndarray, box: np.ndarray) -> float:
    """Shortest distance [m] from the line through ``point`` along unit ``axis`` to the box
    ``[[x, y, z] min, [x, y, z] max]``. The distance along the line is convex in the line's
    parameter, whose minimum lies between the box corners' projections (golden section)."""
    p, a = np.asarray(point, dtype=float), np.asarray(axis, dtype=float)
    corners = np.array([[box[i][0], box[j][1], box[k][2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    lo, hi = float(np.min((corners - p) @ a)), float(np.max((corners - p) @ a))

    def dist(t: float) -> float:
        q = p + t * a
        return float(np.linalg.norm(np.maximum(0.0, np.maximum(box[0] - q, q - box[1]))))

    ratio = (np.sqrt(5.0) - 1) / 2
    for _ in range(200):
        if hi - lo <= 1e-12 * max(1.0, abs(lo), abs(hi)):
            break
        t1, t2 = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
        if dist(t1) <= dist(t2):
            hi = t2
        else:
            lo = t1
    return dist(0.5 * (lo + hi))


def check_hinge_lines(case: Case, configuration: str | None = None,
                      meshes: dict[str, PanelMesh] | None = None) -> None:
    """Refuse a ``[[groups.modes]]`` hinge whose line passes far from either side's hulls.

    Raises
    ------
    CaseError
        On ``groups[i].modes[j].point``: the line's distance from the box bounding one side's
        wetted hulls exceeds :data:`~simcat.hydro.sanity.ATTACHMENT_FRACTION` of that side's
        largest dimension.
    """
    members = set(case.configuration(configuration).members)
    for i, group in enumerate(case.groups):
        if group.name not in members:
            continue
        for j, mode in enumerate(group.modes):
            for side in (mode.body, mode.body_b):
                boxes = [body_box(case, h, meshes) for h in side]
                box = np.array([np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)])
                distance = line_box_distance(mode.point, mode.axis, box)
                size = float(np.max(box[1] - box[0]))
                allowed = ATTACHMENT_FRACTION * size
                if distance > allowed:
                    raise CaseError(str(case.path), f"groups[{i}].modes[{j}].point",
                                    f"the line of hinge {mode.name!r} (through this point along "
                                    f"{np.round(mode.axis, 6).tolist()}) passes {distance:.4g} m from "
                                    f"the wetted hulls of {list(side)}; allowed {allowed:.4g} m "
                                    f"({ATTACHMENT_FRACTION:.0%} of their largest dimension {size:.4g} m, "
                                    "as for connector nodes): put the hinge where the hulls meet, or "
                                    "correct the point or the axis", mode.point.tolist())


# -- unmeshed faces ---------------------------------------------------------------------------
def _box_face(spec: BodySpec, face: str) -> tuple[int, float, np.ndarray]:
    """(normal axis, plane coordinate [m], the face's [lo, hi] in the two other axes
    (in-plane horizontal, then z)) of a box hull's side face, global frame."""
    axis, sign = _FACE_AXIS[face]
    half = np.array([spec.hull.length, spec.hull.beam]) / 2
    p = spec.position
    plane = float(p[axis] + sign * half[axis])
    other = 1 - axis
    rect = np.array([[p[other] - half[other], -spec.hull.draft], [p[other] + half[other], 0.0]])
    return axis, plane, rect


def check_omitted_faces(case: Case, configuration: str | None = None) -> None:
    """Refuse an ``omit_faces`` entry that leaves a hull open to the sea.

    Raises
    ------
    CaseError
        On ``bodies[i].hull.omit_faces``: no other box of the configuration closes the face
        (its opposite face in the same plane within :data:`OMIT_PLANE_FRACTION` of
        ``[mesh] panel_size``, covering all but :data:`OMIT_COVER_TOLERANCE` of the face, and
        itself unmeshed).
    """
    config = case.configuration(configuration).name
    specs = [case.body(h) for h in configuration_hulls(case, config)]
    tol = OMIT_PLANE_FRACTION * case.mesh.panel_size
    for spec in specs:
        if spec.hull.kind != "box":
            continue
        for face in spec.hull.omit_faces:
            axis, plane, rect = _box_face(spec, face)
            area = float(np.prod(rect[1] - rect[0]))
            covered, meshed = 0.0, None
            for other in specs:
                if other is spec or other.hull.kind != "box":
                    continue
                o_axis, o_plane, o_rect = _box_face(other, _OPPOSITE[face])
                if o_axis != axis or abs(o_plane - plane) > tol:
                    continue
                overlap = np.clip(np.minimum(rect[1], o_rect[1]) - np.maximum(rect[0], o_rect[0]), 0.0, None)
                share = float(np.prod(overlap))
                if share <= 0.0:
                    continue
                if _OPPOSITE[face] not in other.hull.omit_faces:
                    meshed = other.name
                covered += share
            if meshed is None and covered >= (1 - OMIT_COVER_TOLERANCE) * area:
                continue
            key = f"{_hull_key(case, spec)}.hull.omit_faces"
            where = f"{'xy'[axis]} = {plane:.4g} m"
            if meshed is not None:
                why = (f"hull {meshed!r} closes it with its {_OPPOSITE[face]} face meshed: omit that "
                       "face too (both halves leave the shared face unmeshed)")
            else:
                why = (f"{1 - covered / area:.0%} of it is open to the sea (another hull's "
                       f"{_OPPOSITE[face]} face must lie in its plane within {tol:.3g} m, "
                       f"{OMIT_PLANE_FRACTION:.0%} of the panel size, and cover all but "
                       f"{OMIT_COVER_TOLERANCE:.0%} of it): mesh the face (remove it from omit_faces) "
                       "or place the hulls face to face")
            raise CaseError(str(case.path), key, f"hull {spec.name!r} leaves its {face} face ({where}) "
                            f"unmeshed in configuration {config!r}, but {why}", list(spec.hull.omit_faces))


# -- keel clearance ---------------------------------------------------------------------------
def warn_keel_clearance(case: Case, specs: Sequence[BodySpec], meshes: Sequence[PanelMesh]) -> None:
    """Warn once of a hull whose keel clears the sea floor by less than the panel size: the
    flow in the layer under the keel is then not resolved by the panels around it."""
    depth, panel = case.environment.water_depth, case.mesh.panel_size
    if not np.isfinite(depth):
        return
    for spec, mesh in zip(specs, meshes, strict=True):
        clearance = depth + float(mesh.corners[..., 2].min())
        if clearance < panel:
            key = _hull_key(case, spec)
            sub, value = ((f"{key}.hull.draft", spec.hull.draft) if spec.hull.kind != "mesh"
                          else (f"{key}.hull.file", str(spec.hull.file)))
            warn_once(f"{case.path}: {sub}: leaves hull {spec.name!r} a keel clearance of "
                      f"{clearance:.3g} m, below the panel size {panel:g} m (mesh.panel_size): the "
                      "flow under the keel is not resolved; use panels smaller than the clearance "
                      f"or check the draft and environment.water_depth (got {value!r})")


# -- gap lid ----------------------------------------------------------------------------------
def longest_wavelength(case: Case) -> float:
    """The wavelength [m] at the lowest frequency of the case's band (finite depth)."""
    env = case.environment
    omega = float(np.min(case.hydrodynamics.omega))
    return float(2 * np.pi / wavenumber(omega, env.water_depth, g=env.g))


def gap_width_limit(case: Case, length: float) -> float:
    """Widest clear gap [m] a gap lid may cover, for facing sides of common length ``length``.

    The lid damps the gap's resonances -- the piston mode and the sloshing modes along the
    gap -- which exist because the hulls' walls trap the water between them. That needs (1) a
    channel at least as long as wide (width <= ``length``): wider than the walls are long, the
    water between the hulls radiates out of the ends as on open sea; and (2) a piston mode, a
    free surface moving in phase across the width, i.e. a width below half a wavelength at some
    frequency of the band: the longest, ``lambda_max / 2``. Beyond either the lid is an
    absorbing beach on open sea and damps the incident waves themselves.
    """
    return float(min(length, 0.5 * longest_wavelength(case)))


def _rect_distance(r: Sequence[float], b: Sequence[float]) -> float:
    """Horizontal distance [m] between rectangles (x0, x1, y0, y1)."""
    dx = max(0.0, b[0] - r[1], r[0] - b[1])
    dy = max(0.0, b[2] - r[3], r[2] - b[3])
    return float(np.hypot(dx, dy))


def _gap_geometry(rect: Sequence[float], boxes: Sequence[tuple[float, float, float, float]]
                  ) -> tuple[float, float, list[int]]:
    """(clear width, common length [m], the two hulls) of a gap :func:`find_gaps` found: the
    width runs across, between the two hulls' facing sides."""
    scale = 1e-9 * max(1.0, float(np.max(np.abs(rect))))
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            a, b = boxes[i], boxes[j]
            if not any(np.allclose(r, rect, rtol=0, atol=scale) for r in find_gaps([a, b])):
                continue
            for across in (1, 0):   # the facing sides bound the rectangle across the gap
                lo, hi = rect[2 * across], rect[2 * across + 1]
                if (min(abs(lo - a[2 * across + 1]), abs(lo - b[2 * across + 1])) <= scale
                        and min(abs(hi - a[2 * across]), abs(hi - b[2 * across])) <= scale):
                    along = 1 - across
                    return float(hi - lo), float(rect[2 * along + 1] - rect[2 * along]), [i, j]
    dx, dy = rect[1] - rect[0], rect[3] - rect[2]
    return float(min(dx, dy)), float(max(dx, dy)), []


def check_gap_lid(case: Case, configuration: str | None = None) -> None:
    """Refuse a gap lid on anything that is not a gap between hulls (:func:`gap_width_limit`).

    Raises
    ------
    CaseError
        On ``mesh.gap_lid`` (a gap found between two hulls too wide for its length or the
        band's longest wave) or ``mesh.gap_lid.extent[i]`` (a rectangle not within the
        attachment distance of two hulls of the configuration, or wider than the limit).
    """
    spec, config = case.mesh.gap_lid, case.configuration(configuration)
    if spec is None or not config.has_gap_lid:
        return
    hulls = [case.body(h) for h in configuration_hulls(case, config.name)]
    boxes = waterline_boxes([hull_mesh(h, panel_size=case.mesh.panel_size, grading=case.mesh.grading) for h in hulls])
    file, lam = str(case.path), longest_wavelength(case)
    if not spec.extent:
        for rect in find_gaps(boxes):
            width, length, pair = _gap_geometry(rect, boxes)
            limit = gap_width_limit(case, length)
            if width > limit:
                names = " and ".join(repr(hulls[k].name) for k in pair) or "its hulls"
                raise CaseError(file, "mesh.gap_lid",
                                f"configuration {config.name!r}: the gap between {names} is {width:.4g} m "
                                f"clear over {length:.4g} m, wider than {limit:.4g} m (a gap lid needs a "
                                f"width <= the common length {length:.4g} m and <= half the band's "
                                f"longest wavelength {lam:.4g} m): on that open water it would absorb "
                                "the waves; remove gap_lid or bring the hulls together",
                                dict(case.raw.get("mesh", {}).get("gap_lid", {})))
        return
    for i, r in enumerate(spec.extent):
        near = []
        for h, b in zip(hulls, boxes, strict=True):
            size = max(b[1] - b[0], b[3] - b[2])
            if _rect_distance(r, b) <= ATTACHMENT_FRACTION * size:
                near.append((h, size))
        width = min(r[1] - r[0], r[3] - r[2])
        if len(near) < 2:
            far = min(_rect_distance(r, b) for b in boxes)
            reason = (f"stands {far:.4g} m from the nearest hull" if len(near) == 0 else
                      f"stands near hull {near[0][0].name!r} only")
            raise CaseError(file, f"mesh.gap_lid.extent[{i}]",
                            f"configuration {config.name!r}: the rectangle {reason}; a gap lid lies "
                            f"between two hulls, each within {ATTACHMENT_FRACTION:.0%} of its largest "
                            "dimension (the connector nodes' rule): move the rectangle into the gap, "
                            "or leave extent out to find the gaps from the hulls (an extent applies "
                            "to every configuration)", list(r))
        limit = gap_width_limit(case, max(s for _, s in near))
        if width > limit:
            raise CaseError(file, f"mesh.gap_lid.extent[{i}]",
                            f"configuration {config.name!r}: the rectangle is {width:.4g} m wide, wider "
                            f"than {limit:.4g} m (the flanking hulls' length, or half the band's longest "
                            f"wavelength {lam:.4g} m): on that open water it would absorb the waves",
                            list(r))


# -- wave probes ------------------------------------------------------------------------------
def _inside_waterline(spec: BodySpec, mesh: PanelMesh, x: float, y: float) -> bool:
    """Whether (x, y) lies inside a hull's waterline, beyond round-off of its edge."""
    p = np.array([x, y]) - spec.position[:2]
    size = float(np.ptp(mesh.corners.reshape(-1, 3), axis=0).max())
    tol = GEOMETRY_RTOL * max(size, 1e-9)
    if spec.hull.kind == "box":
        return bool(abs(p[0]) < spec.hull.length / 2 - tol and abs(p[1]) < spec.hull.beam / 2 - tol)
    if spec.hull.kind == "cylinder":
        return bool(np.hypot(*p) < spec.hull.radius - tol)
    lo, hi = mesh.corners.reshape(-1, 3).min(axis=0), mesh.corners.reshape(-1, 3).max(axis=0)
    if not (lo[0] < x < hi[0] and lo[1] < y < hi[1]):
        return False
    return bool(winding_number(np.array([[x, y, 0.0]]), mesh)[0] > 0.75)


def check_probes(case: Case, meshes: dict[str, PanelMesh] | None = None) -> None:
    """Refuse a wave probe inside a hull's waterline and a ``relative_to`` point far from its
    body.

    Raises
    ------
    CaseError
        On ``wave_probes[i].position`` (inside a hull: no free surface there) or
        ``wave_probes[i].relative_to.point`` (farther from its body than the connector nodes'
        rule, :func:`simcat.hydro.sanity.check_attachment`).
    """
    if not case.wave_probes:
        return
    cache = {} if meshes is None else meshes
    for spec in case.bodies:
        if spec.name not in cache:
            cache[spec.name] = hull_mesh(spec, panel_size=case.mesh.panel_size, grading=case.mesh.grading)
    for i, probe in enumerate(case.wave_probes):
        for spec in case.bodies:
            if _inside_waterline(spec, cache[spec.name], probe.x, probe.y):
                raise CaseError(str(case.path), f"wave_probes[{i}].position",
                                f"probe {probe.name!r} stands inside the waterline of hull "
                                f"{spec.name!r}, where there is no free surface: place it on open "
                                "water (in the gap, beside the hull)", [probe.x, probe.y])
        if probe.relative_body is not None:
            check_attachment(case, probe.relative_body, np.asarray(probe.relative_point),
                             file=str(case.path), key=f"wave_probes[{i}].relative_to.point",
                             what=f"wave probe {probe.name!r}'s relative point", meshes=cache)
