"""What a BEM run will cost, estimated from the case before any hull is meshed.

Capytaine's default solver (``BEMSolver()``, the indirect method with its LU solver) builds,
for each frequency, two dense influence matrices of the whole mesh (hull and lid panels), S and
K, each n x n complex128 (16 bytes an entry), and keeps the LU factors of K beside them; with
planes of symmetry it keeps the reference blocks, their block-circulant forms and the factors
of the block-diagonalised K. The peak the BEM adds (the numpy allocations of a solve, traced by
``tracemalloc`` at its peak; Capytaine 3.0 with simcat's engine,
:func:`simcat.hydro.green.bem_solver`; twin and single barges, 472-976 panels, 2026-12-22):

    memory ~ F + m_p x 16 n^2 + problems x b x 16 n,   m_p = 3.05 (no symmetry), 2.1 (one
                                                        plane), 2.4 (two planes), F = 11 MB

F the Green function's table (10 MB, loaded by each solver) and 1 MB of meshes and problems;
with two planes m_p is S and K's reference blocks (0.75), their two-block forms (0.5 each:
Capytaine turns the nested form into it for the LU and for S sigma) and the factors of K's two
blocks of n/2 (0.5); b = 1 (each problem kept with its boundary condition) or 3 with the mean
drift (its sources and potential kept for the drift's fields). A configuration solved from
another's matrices (:func:`with_shared`) adds 1.5 x 16 m^2 (copies of its leading blocks of S
and K, its factors). The same quantity is what the run measures
(:class:`simcat.app.guards.BEMMeter`: resident memory above the start, with Capytaine imported
and the heap trimmed first); the old coefficients (4.6, 2.6, 2.9, 12 MB) were measured as
resident memory including Capytaine's import when no probe had made it, 1.3-1.6x these. The
mean drift's own fields add :func:`drift_memory`.
Each frequency costs the Green-function evaluation of n x n / 2^p entries (p planes of
symmetry), the LU factorisation of K (n^3 without symmetry; with one or two planes Capytaine 3.0
factorises two blocks of n/2, n^3 / 4) and a fixed overhead; the default
coefficients below were measured once on simcat's 2-core development machine (one barge,
256-1732 panels, deep and finite depth) and are 2-4x off on a busy or another machine: before a
real-size BEM, :mod:`simcat.hydro.calibration` measures them where it runs.

The panel counts are exact: they follow :func:`simcat.hydro.meshing.box_mesh` and
:func:`~simcat.hydro.meshing.cylinder_mesh` (the same divisions), without building the meshes.
The planes of symmetry are predicted from the hulls' types, sizes and positions (a hull from a
mesh file is taken as not symmetric: the estimate is then an upper bound).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..case import BodySpec, Case
from .meshing import _divisions, hull_mesh

BYTES_PER_ENTRY = 16
"""complex128."""

MATRICES = 3
"""S, K and the LU factors of K (Capytaine's default solver)."""

MATRIX_EQUIVALENTS = {0: 3.05, 1: 2.1, 2: 2.4}
"""Peak memory of a frequency's matrices in units of 16 n^2 bytes, by number of planes of
symmetry (measured: S, K, the LU factors and the working copies; module docstring)."""

SHARED_EQUIVALENTS = 1.5
"""Memory of a configuration solved from another's matrices in units of 16 m^2 bytes (m its
panels): its leading blocks of S and K copied, and K's factors (module docstring)."""

FIXED_MEMORY = 11e6
"""[bytes] What a BEM run adds beside the matrices: the Green function's table (10 MB, each
solver loads its own), meshes and problems."""

KEPT_PER_PROBLEM = {False: 1, True: 3}
"""Arrays of n complex numbers kept with each solved problem, without and with the mean drift
(the boundary condition; and the sources and potential the drift's fields need)."""

GREEN_SECONDS_PER_ENTRY = {"deep": {0: 0.80e-6, 1: 0.40e-6, 2: 0.38e-6},
                           "finite": {0: 2.4e-6, 1: 1.25e-6, 2: 0.90e-6}}
"""Seconds per n x n entry of the influence matrices, by depth and planes of symmetry
(measured; the Green function in finite depth costs about four times the deep-water one)."""

LU_SECONDS_PER_CUBE = 7.6e-11
"""Seconds per n^3 of a complex LU factorisation (8/3 n^3 flops at ~35 Gflop/s, measured)."""

OVERHEAD_SECONDS_PER_PROBLEM = 0.07
"""Fixed cost of one radiation or diffraction problem (right-hand side, forces) [s], finite depth."""

DEEP_OVERHEAD_SECONDS_PER_PROBLEM = 0.008
"""The same in deep water [s]: Newman's barges (516 panels, 38 frequencies, 340 and 530
problems) solved in 4.3 and 4.5 s, 6.5-9.3 ms a problem beside their builds; at 0.07 s the
default estimate of the 340-problem case (27.7 s, below the probe's threshold) was 6.5x its solve."""


def _overhead(depth: str) -> float:
    """[s] :data:`OVERHEAD_SECONDS_PER_PROBLEM` or :data:`DEEP_OVERHEAD_SECONDS_PER_PROBLEM`."""
    return DEEP_OVERHEAD_SECONDS_PER_PROBLEM if depth == "deep" else OVERHEAD_SECONDS_PER_PROBLEM

DRIFT_GREEN_RATIO = 1.0
"""A field point's Green function and gradient against one panel (the drift's fields,
:mod:`simcat.hydro.drift_fields`) in units of one influence-matrix entry of the BEM's build
(used with the default rates; the probe times the drift's own evaluation)."""

DRIFT_WORK_RATIO = 0.014
"""The drift's quadratic forms (:func:`simcat.hydro.drift.drift_operator`: the pressure
integration on the hull, the control surfaces' fluxes) per unit of :attr:`BEMCost.drift_work`
in units of one field-point entry (measured: the moored float-over, 1,040 panels, 2
frequencies, 9.8 s of forms beside 18.9 s of Green function in one run)."""


@dataclass(frozen=True)
class BEMCost:
    """The estimated size and cost of one configuration's BEM.

    Attributes
    ----------
    panels : int
        Panels of the whole mesh, hulls and lid (what the influence matrices span).
    hull_panels : dict
        Hull name -> its panels.
    lid_panels : int
        Panels of the irregular-frequency lid (0 without one).
    planes : tuple of str
        Planes of symmetry expected (``"xOz"``, ``"yOz"``).
    frequencies : int
        Finite frequencies solved (plus one when ``infinite_frequency``).
    problems : int
        Radiation and diffraction problems.
    memory : float
        Peak memory the BEM adds [bytes] (module docstring).
    seconds : float
        Estimated wall time [s] (rough: see the module docstring).
    from_mesh_files : bool
        Some hulls come from mesh files (their symmetry is not predicted).
    calibration : str
        Where ``seconds`` comes from when this machine's rates were measured
        (:mod:`simcat.hydro.calibration`); empty: the default coefficients of this module.
    shared : tuple of (str, int, int, int)
        Configurations solved with it from its influence matrices (:mod:`simcat.hydro.shared`),
        each (name, panels, planes of symmetry, problems): counted in ``seconds`` and
        ``memory`` without a Green function of their own (:func:`with_shared`).
    drift_entries : float
        With ``[hydrodynamics] mean_drift``: the drift's Green-function entries a frequency,
        its field points closed under the reflections x the reference part's panels (n / 2^p);
        0 without the drift.
    drift_work : float
        The drift's quadratic forms a frequency: headings x (N + 1)^2 x (N hull panels +
        6 control-surface points), N the DOFs.
    drift_points : int
        Its field points (:func:`drift_field_points`).
    """

    panels: int
    hull_panels: dict[str, int]
    lid_panels: int
    planes: tuple[str, ...]
    frequencies: int
    problems: int
    memory: float
    seconds: float
    from_mesh_files: bool = False
    calibration: str = ""
    shared: tuple[tuple[str, int, int, int], ...] = ()
    drift_entries: float = 0.0
    drift_work: float = 0.0
    drift_points: int = 0

    def describe(self) -> str:
        """One line: panels, symmetry, problems, memory and time."""
        sym = "+".join(self.planes) if self.planes else "none"
        lid = f" ({self.lid_panels:,} of them lid)" if self.lid_panels else ""
        return (f"{self.panels:,} panels{lid}, symmetry {sym}, {self.problems:,} problems at "
                f"{self.frequencies} frequencies; estimated peak memory {format_bytes(self.memory)} "
                f"(dense {self.panels:,}^2 complex128 matrices: S, K and K's LU factors"
                + (", reduced by the symmetry" if self.planes else "") + ", with their working copies)"
                + (f"; with the mean drift's fields at {self.drift_points:,} points" if self.drift_points else "")
                + f", time ~{format_seconds(self.seconds)} ("
                + (self.calibration or "default rates, not calibrated on this machine") + ")"
                + "".join(f"; with configuration {n!r} from its matrices ({m:,} panels, {k:,} problems)"
                          for n, m, _, k in self.shared))


def format_bytes(n: float) -> str:
    """``n`` bytes as B, kB, MB, GB or TB (powers of 1000)."""
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n:.0f} B"


def format_seconds(s: float) -> str:
    """``s`` seconds as s, min, h or days."""
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    if s < 172800:
        return f"{s / 3600:.1f} h"
    return f"{s / 86400:.0f} days"


def box_panel_count(*, length: float, beam: float, draft: float, panel_size: float,
                    omit: Sequence[str] = ()) -> int:
    """Panels of :func:`~simcat.hydro.meshing.box_mesh` for these dimensions [m]."""
    nx = _divisions(length, panel_size, even=True)
    ny = _divisions(beam, panel_size, even=True)
    nz = _divisions(draft, panel_size, even=False)
    faces = {"bottom": nx * ny, "fore": ny * nz, "aft": ny * nz, "port": nx * nz, "starboard": nx * nz}
    return int(sum(v for k, v in faces.items() if k not in omit))


def _cylinder_divisions(radius: float, draft: float, panel_size: float) -> tuple[int, int, int]:
    n_theta = max(8, 4 * int(math.ceil(2 * math.pi * radius / panel_size / 4 - 1e-9)))
    nz = _divisions(draft, panel_size, even=False)
    nr = max(1, int(math.ceil(radius / panel_size - 1e-9)))
    return n_theta, nz, nr


def cylinder_panel_count(*, radius: float, draft: float, panel_size: float) -> int:
    """Panels of :func:`~simcat.hydro.meshing.cylinder_mesh` (side and bottom) [m]."""
    n_theta, nz, nr = _cylinder_divisions(radius, draft, panel_size)
    return n_theta * (nz + nr)


def hull_panel_count(body: BodySpec, *, panel_size: float) -> int:
    """Panels of a body's wetted hull: counted for a box or cylinder, loaded for a mesh file."""
    hull = body.hull
    if hull.kind == "box":
        return box_panel_count(length=hull.length, beam=hull.beam, draft=hull.draft,
                               panel_size=panel_size, omit=hull.omit_faces)
    if hull.kind == "cylinder":
        return cylinder_panel_count(radius=hull.radius, draft=hull.draft, panel_size=panel_size)
    return len(hull_mesh(body, panel_size=panel_size).faces)


def lid_panel_count(body: BodySpec, *, panel_size: float) -> int:
    """Panels of the irregular-frequency lid of a box or cylinder hull (0 for a mesh hull)."""
    hull = body.hull
    if hull.kind == "box":
        return (_divisions(hull.length, panel_size, even=True)
                * _divisions(hull.beam, panel_size, even=True))
    if hull.kind == "cylinder":
        n_theta, _, nr = _cylinder_divisions(hull.radius, 1.0, panel_size)
        return n_theta * nr
    return 0


_MIRROR_FACES = {"xOz": {"port": "starboard", "starboard": "port"},
                 "yOz": {"fore": "aft", "aft": "fore"}}


def _descriptor(body: BodySpec, plane: str | None = None) -> tuple:
    hull = body.hull
    x, y, z = (float(v) for v in body.position)
    omit = tuple(hull.omit_faces)
    if plane == "xOz":
        y = -y
    elif plane == "yOz":
        x = -x
    if plane is not None:
        omit = tuple(_MIRROR_FACES[plane].get(f, f) for f in omit)
    return (hull.kind, round(hull.length, 6), round(hull.beam, 6), round(hull.radius, 6),
            round(hull.draft, 6), tuple(sorted(omit)), round(x, 6) + 0.0, round(y, 6) + 0.0,
            round(z, 6) + 0.0)


def predicted_planes(hulls: Sequence[BodySpec]) -> tuple[str, ...]:
    """The planes of symmetry the BEM will find for these hulls (none with a mesh-file hull).

    A box or cylinder hull is meshed symmetric about its own vertical mid planes, so the
    arrangement is symmetric about a global plane when its mirror image is the same set of
    hulls (type, size, omitted faces, position).
    """
    if not hulls or any(h.hull.kind == "mesh" for h in hulls):
        return ()
    own = sorted(_descriptor(h) for h in hulls)
    return tuple(p for p in ("xOz", "yOz") if sorted(_descriptor(h, p) for h in hulls) == own)


def configuration_hulls(case: Case, configuration: str | None = None) -> list[BodySpec]:
    """The hulls of a configuration (groups expanded), in DOF order, without meshing them."""
    out: list[BodySpec] = []
    for member in case.configuration(configuration).members:
        try:
            names = case.group(member).members
        except KeyError:
            names = (member,)
        out += [case.body(n) for n in names]
    return out


def estimate_bem_cost(case: Case, configuration: str | None = None, *, n_jobs: int = 1) -> BEMCost:
    """Panels, memory and time of a configuration's BEM, before any box or cylinder is meshed.

    Parameters
    ----------
    case : Case
    configuration : str, optional
        The main configuration by default.
    n_jobs : int
        Processes solving at once (each holds its own matrices).

    Returns
    -------
    BEMCost
    """
    hulls = configuration_hulls(case, configuration)
    size = case.mesh.panel_size
    counts = {h.name: hull_panel_count(h, panel_size=size) for h in hulls}
    lid = sum(lid_panel_count(h, panel_size=size) for h in hulls) if case.mesh.lid else 0
    n = sum(counts.values()) + lid
    planes = predicted_planes(hulls) if case.mesh.symmetry else ()
    p = len(planes)
    spec = case.hydrodynamics
    n_freq = len(spec.omega)
    members = case.configuration(configuration).members
    n_dof = 6 * len(members) + sum(len(g.modes) for g in case.groups if g.name in members)  # + hinges
    problems = n_freq * (n_dof + len(spec.heading)) + (n_dof if spec.infinite_frequency else 0)
    builds = n_freq + (1 if spec.infinite_frequency else 0)
    depth = "finite" if np.isfinite(case.environment.water_depth) else "deep"
    per_build = (GREEN_SECONDS_PER_ENTRY[depth][p] * float(n) ** 2
                 + LU_SECONDS_PER_CUBE * float(n) ** 3 / (1 if p == 0 else 4))   # two blocks of n/2
    seconds = (builds * per_build + problems * _overhead(depth)) / max(1, n_jobs)
    kept = KEPT_PER_PROBLEM[bool(spec.mean_drift)]
    memory = (max(1, n_jobs) * (MATRIX_EQUIVALENTS[p] * BYTES_PER_ENTRY * float(n) ** 2 + FIXED_MEMORY)
              + problems * kept * BYTES_PER_ENTRY * float(n))
    drift = None
    if spec.mean_drift:   # the drift's fields and forms, each frequency (module docstring)
        drift = drift_field_points(case, configuration)
        drift_entries, drift_work = _drift_size(drift, n, p, n_dof, len(spec.heading))
        seconds += (n_freq * GREEN_SECONDS_PER_ENTRY[depth][p] * DRIFT_GREEN_RATIO
                    * (drift_entries + DRIFT_WORK_RATIO * drift_work) / max(1, n_jobs))
        memory += drift_memory(drift, n, p, n_dof, len(spec.heading), n_freq)
    config = case.configuration(configuration)
    if config.has_gap_lid:
        # the gap lid's solve (simcat.hydro.gaplid): hull + lid panels, the matrices dense
        # once built, one dense LU per eps of the sweep solved together
        from .gaplid import configuration_lid

        gap = configuration_lid(case, config.name)
        n_gap = 0 if gap is None else len(gap.mesh.faces)
        base = config.base or config.name
        n_eps = sum(1 for c in case.configurations if (c.base or c.name) == base and c.has_gap_lid)
        n += n_gap
        lid += n_gap
        seconds = builds * (GREEN_SECONDS_PER_ENTRY[depth][p] * float(n) ** 2
                            + n_eps * LU_SECONDS_PER_CUBE * float(n) ** 3)
        memory = (MATRICES + 1) * BYTES_PER_ENTRY * float(n) ** 2
    out = BEMCost(panels=int(n), hull_panels=counts, lid_panels=int(lid), planes=planes,
                  frequencies=builds, problems=int(problems), memory=memory, seconds=seconds,
                  from_mesh_files=any(h.hull.kind == "mesh" for h in hulls))
    if drift is None:
        return out
    return replace(out, drift_entries=drift_entries, drift_work=drift_work, drift_points=drift.points)


def _drift_size(drift: DriftPoints, n: int, planes: int, dofs: int, headings: int) -> tuple[float, float]:
    """The drift's Green-function entries and quadratic-form work of one frequency
    (:attr:`BEMCost.drift_entries`, :attr:`BEMCost.drift_work`)."""
    entries = float(drift.closed) * float(n) / 2**planes
    work = headings * (dofs + 1) ** 2 * (dofs * drift.hull + 6 * drift.surface)
    return entries, float(work)


def drift_memory(drift: DriftPoints, n: int, planes: int, dofs: int, headings: int, frequencies: int) -> float:
    """[bytes] What the mean drift's operator adds at its peak (complex128): the fields of every
    problem of a frequency at the closed points for each block of the mesh and at the points
    (potential and gradient, 4 numbers each, and two temporaries of the gradient), one chunk of
    the Green function and its gradient (:data:`simcat.hydro.drift_fields.CHUNK` points), and the
    quadratic forms by pressure and by control surface of every heading and frequency. On the
    moored float-over at 2 frequencies (1,040 panels, 4,104 points, 21 problems a frequency) this
    is 41 MB; the operator's own allocations peaked at 49 MB (``tracemalloc``).

    Parameters
    ----------
    drift : DriftPoints
    n : int
        Panels (hulls and lid).
    planes : int
    dofs : int
        N.
    headings, frequencies : int
    """
    from .drift_fields import CHUNK

    r = dofs + headings
    fields = 4 * r * (drift.closed * 2**planes + drift.points) + 6 * r * drift.points   # + a block's gradient
    # gathered and signed (two temporaries of 3 r a point)
    chunk = 4 * CHUNK * float(n) / 2**planes
    forms = 2 * headings * frequencies * dofs * (dofs + 1) ** 2
    return BYTES_PER_ENTRY * (fields + chunk + forms)


def _solve_seconds(n: float, planes: int, builds: int, problems: int, depth: str = "finite") -> float:
    """[s] At the default rates: a mesh's LU factorisations and problems, no Green function."""
    return (builds * LU_SECONDS_PER_CUBE * n ** 3 / (1 if planes == 0 else 4)
            + problems * _overhead(depth))


def with_shared(case: Case, cost: BEMCost, configurations: Sequence[str]) -> BEMCost:
    """``cost`` of a configuration solved together with ``configurations`` (some of its hulls)
    from its influence matrices (:func:`simcat.hydro.shared.solve_shared`).

    Each adds its LU factorisations (of its own, smaller matrices), its problems and its
    matrices' memory (copies of the source's leading blocks of S and K, and its factors,
    :data:`SHARED_EQUIVALENTS`), but no Green-function evaluation.

    Parameters
    ----------
    case : Case
    cost : BEMCost
        The configuration's own (:func:`estimate_bem_cost`).
    configurations : sequence of str

    Returns
    -------
    BEMCost
    """
    if not configurations:
        return cost
    parts, seconds, memory = [], cost.seconds, cost.memory
    for name in configurations:
        own = estimate_bem_cost(case, name)
        p = len(own.planes)
        parts.append((name, own.panels, p, own.problems))
        seconds += _solve_seconds(float(own.panels), p, own.frequencies, own.problems,
                                  "finite" if np.isfinite(case.environment.water_depth) else "deep")
        memory += (SHARED_EQUIVALENTS * BYTES_PER_ENTRY * float(own.panels) ** 2
                   + own.problems * BYTES_PER_ENTRY * float(own.panels))
    return replace(cost, shared=tuple(parts), seconds=seconds, memory=memory)


@dataclass(frozen=True)
class DriftPoints:
    """The field points the mean drift's operator evaluates at each frequency
    (:func:`simcat.hydro.drift.drift_operator`), counted on the built hull meshes.

    Attributes
    ----------
    hull : int
        Hull panel centres (the pressure integration).
    waterline : int
        Midpoints of the hull's waterline edges.
    surface : int
        Control-surface points: the surfaces' panel centres, their waterline points and the
        free-surface cells inside them.
    closed : int
        The evaluated ones closed under the mesh's reflections (what the Green function is
        evaluated at, against the reference part's panels:
        :func:`simcat.hydro.drift_fields.green_fields`).
    evaluated : int
        The points handed to the field evaluation: the waterline and control-surface points,
        and the hull's centres only when the BEM's build does not keep the hull's gradient
        (:mod:`simcat.hydro.hull_gradient`).
    """

    hull: int
    waterline: int
    surface: int
    closed: int
    evaluated: int

    @property
    def points(self) -> int:
        """Hull, waterline and control-surface points."""
        return self.hull + self.waterline + self.surface


def drift_field_points(case: Case, configuration: str | None = None) -> DriftPoints:
    """Count the mean drift's field points of a configuration with the drift operator's own
    rules (:mod:`simcat.hydro.drift`: its control surfaces, panel size, waterline and
    free-surface cells), on the hulls meshed for it (boxes and cylinders in milliseconds).

    Parameters
    ----------
    case : Case
    configuration : str, optional

    Returns
    -------
    DriftPoints
    """
    from . import drift, drift_control, drift_fields
    from .bem import _join
    from .drift_vertical import free_surface_points
    from .hull_gradient import KEEP_GRADIENT_BYTES

    hulls = configuration_hulls(case, configuration)
    size = case.mesh.panel_size
    meshes = [hull_mesh(h, panel_size=size, grading=case.mesh.grading) for h in hulls]
    owner = np.concatenate([np.full(len(m.faces), i) for i, m in enumerate(meshes)])
    mesh = _join(meshes).to_capytaine(name="drift_points")
    env, spec = case.environment, case.hydrodynamics
    areas = np.asarray(mesh.faces_areas)
    wl_face, wl_mid, wl_len = drift._waterline(mesh)
    sizes, found = drift_control.hull_control_surfaces(mesh, owner, len(hulls), areas,
                                                       np.asarray(spec.omega, dtype=float), env.water_depth,
                                                       env.g, True)
    wl_owner = owner[wl_face]
    around = []
    for c in (c for c in found if c is not None):
        segments = drift._waterline_segments(mesh, wl_face, wl_mid, wl_len, wl_owner, c.body)
        cells = free_surface_points(c.centres.min(axis=0), c.centres.max(axis=0), sizes.free_surface, segments,
                                    order=drift_control.FREE_SURFACE_ORDER)[0]
        around.append(np.concatenate([c.centres, c.wl_points, cells]))
    surface = sum(len(a) for a in around)
    planes = predicted_planes(hulls) if case.mesh.symmetry else ()
    # the hull's velocity comes from the BEM's own build when its gradient fits
    # (simcat.hydro.green, one process); else the hull's centres are evaluated too
    kept = 48 * (len(mesh.faces) / 2 ** len(planes)) ** 2 <= KEEP_GRADIENT_BYTES
    hull_points = np.zeros((0, 3)) if kept else np.asarray(mesh.faces_centers)
    points = np.concatenate([hull_points, wl_mid.reshape(-1, 3), *around])
    signs = [np.ones(3)]
    for plane in planes:
        flip = np.array([1.0, -1.0, 1.0]) if plane == "xOz" else np.array([-1.0, 1.0, 1.0])
        signs = signs + [s * flip for s in signs]
    scale = max(float(np.ptp(np.asarray(mesh.faces_centers), axis=0).max()), 1.0) / 2 ** len(planes)
    extra = len(drift_fields._closed_points(points, np.array(signs), scale)[0]) - len(points)
    n_hull = len(mesh.faces)
    return DriftPoints(hull=n_hull, waterline=len(wl_mid), surface=surface,
                       closed=len(points) + extra, evaluated=len(points))
