"""What a BEM run will cost, estimated from the case before any hull is meshed.

Capytaine's default solver (``BEMSolver()``, the indirect method with its LU solver) builds,
for each frequency, two dense influence matrices of the whole mesh (hull and lid panels), S and
K, each n x n complex128 (16 bytes an entry), and keeps the LU factors of K beside them; with
planes of symmetry it keeps the reference blocks, their block-circulant forms and the factors
of the block-diagonalised K. The peak, measured (the process's resident memory during a solve,
Capytaine 3.0 with simcat's engine, :func:`simcat.hydro.green.bem_solver`; twin and single
barges, 344-1628 panels):

    memory ~ F + m_p x 16 n^2 + problems x 16 n,   m_p = 4.6 (no symmetry), 2.6 (one plane),
                                                   2.9 (two planes), F = 12 MB

(the problems' boundary conditions the last term; Capytaine's own estimate, 3 x 16 n^2 x 1, 2/3,
5/12, is 1.5-2.3x low). Each frequency costs the Green-function evaluation of n x n / 2^p entries (p planes of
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

MATRIX_EQUIVALENTS = {0: 4.6, 1: 2.6, 2: 2.9}
"""Peak memory of a frequency's matrices in units of 16 n^2 bytes, by number of planes of
symmetry (measured: S, K, the LU factors and the working copies; module docstring)."""

FIXED_MEMORY = 12e6
"""[bytes] What a BEM run adds beside the matrices (the Green function's tables, work arrays)."""

GREEN_SECONDS_PER_ENTRY = {"deep": {0: 0.80e-6, 1: 0.40e-6, 2: 0.38e-6},
                           "finite": {0: 2.4e-6, 1: 1.25e-6, 2: 0.90e-6}}
"""Seconds per n x n entry of the influence matrices, by depth and planes of symmetry
(measured; the Green function in finite depth costs about four times the deep-water one)."""

LU_SECONDS_PER_CUBE = 7.6e-11
"""Seconds per n^3 of a complex LU factorisation (8/3 n^3 flops at ~35 Gflop/s, measured)."""

OVERHEAD_SECONDS_PER_PROBLEM = 0.07
"""Fixed cost of one radiation or diffraction problem (right-hand side, forces) [s]."""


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

    def describe(self) -> str:
        """One line: panels, symmetry, problems, memory and time."""
        sym = "+".join(self.planes) if self.planes else "none"
        lid = f" ({self.lid_panels:,} of them lid)" if self.lid_panels else ""
        return (f"{self.panels:,} panels{lid}, symmetry {sym}, {self.problems:,} problems at "
                f"{self.frequencies} frequencies; estimated peak memory {format_bytes(self.memory)} "
                f"(dense {self.panels:,}^2 complex128 matrices: S, K and K's LU factors"
                + (", reduced by the symmetry" if self.planes else "") + ", with their working copies), "
                f"time ~{format_seconds(self.seconds)} ("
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
    seconds = (builds * per_build + problems * OVERHEAD_SECONDS_PER_PROBLEM) / max(1, n_jobs)
    memory = (max(1, n_jobs) * MATRIX_EQUIVALENTS[p] * BYTES_PER_ENTRY * float(n) ** 2 + FIXED_MEMORY
              + problems * BYTES_PER_ENTRY * float(n))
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
    return BEMCost(panels=int(n), hull_panels=counts, lid_panels=int(lid), planes=planes,
                   frequencies=builds, problems=int(problems), memory=memory, seconds=seconds,
                   from_mesh_files=any(h.hull.kind == "mesh" for h in hulls))


def _solve_seconds(n: float, planes: int, builds: int, problems: int) -> float:
    """[s] At the default rates: a mesh's LU factorisations and problems, no Green function."""
    return (builds * LU_SECONDS_PER_CUBE * n ** 3 / (1 if planes == 0 else 4)
            + problems * OVERHEAD_SECONDS_PER_PROBLEM)


def with_shared(case: Case, cost: BEMCost, configurations: Sequence[str]) -> BEMCost:
    """``cost`` of a configuration solved together with ``configurations`` (some of its hulls)
    from its influence matrices (:func:`simcat.hydro.shared.solve_shared`).

    Each adds its LU factorisations (of its own, smaller matrices), its problems and its
    matrices' memory (S, K and the factors; plus the source's S and K kept beside the source's
    factors), but no Green-function evaluation.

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
        seconds += _solve_seconds(float(own.panels), p, own.frequencies, own.problems)
        memory += (MATRIX_EQUIVALENTS[p] * BYTES_PER_ENTRY * float(own.panels) ** 2
                   + own.problems * BYTES_PER_ENTRY * float(own.panels))
    memory += 2 * BYTES_PER_ENTRY * float(cost.panels) ** 2 / 2 ** len(cost.planes)
    return replace(cost, shared=tuple(parts), seconds=seconds, memory=memory)
