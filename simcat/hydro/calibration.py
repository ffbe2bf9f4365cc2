"""The BEM's time estimate calibrated on the machine it runs on, at the moment it runs.

The default coefficients of :mod:`simcat.hydro.cost` were measured once on one machine; a
shared or different machine runs the BEM 2-5x faster or slower. Before a BEM whose default
estimate exceeds :data:`CALIBRATE_ABOVE`, :func:`measure_rates` times a small probe in this
process (same threads, same load): the configuration's own hulls meshed coarsely so that the
influence matrices hold about :data:`PROBE_ENTRIES` evaluated entries (a box for mesh-file
hulls), with the case's planes of symmetry and depth, at :data:`PROBE_FREQUENCIES` frequencies
spread over the case's own (its quantiles: the Green function in finite depth costs more at low
frequencies, 1.7x at 0.2 rad/s than above 0.8 rad/s for the 91 m barges in 347.8 m), and one
dense complex LU. :func:`calibrate` turns the probe's timings into :class:`MachineRates`:

- ``green_per_entry`` [s]: the influence matrices' build (Green function, S and K) per
  evaluated entry, n x n / 2^p with p planes of symmetry (Capytaine evaluates the whole mesh
  against the 1/2^p reference part), the median over the sampled frequencies;
- ``lu_per_cube`` [s]: a complex LU per m^3 (Capytaine 3.0 factorises K as n^3, or with one or
  two planes as two blocks of n / 2, n^3 / 4);
- ``per_problem`` [s]: one problem solved once its matrices are built (right-hand side, LU
  solve, potential, forces), at the probe's size (the median over the frequencies);
- ``setup_per_panel`` [s]: setting up one problem per panel (boundary condition, incident wave);
- ``fixed_per_panel`` [s]: once per configuration, per panel: Capytaine's mesh and body (its
  per-face geometry, the connected components of its irregular-frequency check).
- ``drift_per_entry`` [s]: with ``[hydrodynamics] mean_drift``, the drift's field evaluation
  (the Green function and its gradient, :mod:`simcat.hydro.drift_fields`) per field point and
  reference panel, timed on the larger probe mesh at each sampled frequency (the median); the
  estimate adds frequencies x ``drift_per_entry`` x (entries + ratio x work) of
  :class:`simcat.hydro.cost.BEMCost` (its ``drift_entries``, ``drift_work``).

and :func:`estimate_seconds` scales them to the real mesh:

    t = f n + builds (c + g n^2 / 2^p + L(n, p)) + problems (q - a0 + a(n, p) + s n)

with c a build's constant part: the probe also builds its hulls at four times its entries
(:func:`_large_probe`) at the same frequencies, and g, c come from the two sizes (in finite
depth c was 30-90 ms, most of a 344-panel probe's build, and g from the small probe alone made
the main job's estimate 1.6-2.5x its solve on idle cores);

with L(n, p) one factorisation of K and a(n, p) one problem's linear algebra (the LU solve and
the potential S sigma), both timed by :func:`time_algebra` on random matrices of Capytaine's
structure at the real size (a0 = a(n0, p) at the probe's; the rest of a problem, q - a0, is
taken as the probe's: on a machine loaded beyond its cores it is mostly threads waiting for a
core, which does not grow with the mesh; scaled as panels x DOFs it made the main job's
estimate 2.4x its solve at a load of 12 on two cores). Capytaine 3.0 factorises a
mesh of one or two planes as two blocks of n/2 (the nested form of two planes is turned into
its two-block form first) and multiplies S by the sources over the whole n^2: neither is
reduced further by a second plane. Without those timings (:func:`estimate_seconds`'s
``algebra`` None) L = l n^3 (p = 0) or l n^3 / 4, and a - a0 = 9 l (n^2 - n0^2) / 2^min(p, 1).
The rates are kept for the process (one probe per depth kind and number of planes): a run
solving several configurations probes once per kind.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from dataclasses import dataclass

import numpy as np

from ..case import Case

log = logging.getLogger(__name__)

PROBE_ENTRIES = 40_000
"""Evaluated influence-matrix entries of the probe, n0^2 / 2^p (n0 = 200 panels without
symmetry, 400 with two planes); the second probe has four times as many (module docstring)."""

PROBE_FREQUENCIES = 4
"""Frequencies of the probe: the 1/8, 3/8, 5/8 and 7/8 quantiles of the case's."""

CALIBRATE_ABOVE = 30.0
"""[s] A BEM whose default estimate is below this is not calibrated (the probe, 0.5-3 s, would
be a large share of it)."""

PROBE_PROBLEMS = 6
"""Problems solved at each sampled frequency of the probe (five radiation, one diffraction):
the per-problem time is the median of the 20 later ones (with two threads on a busy machine a
cached solve takes 0.5 ms or, when a thread waits for a core, 30 ms)."""

LU_SIZE = 400
"""Size of the dense complex matrix whose LU is timed."""

ALGEBRA_BLOCK = 1000
"""Largest block :func:`time_algebra` builds (16 MB complex); larger ones are scaled from it."""


@dataclass(frozen=True)
class MachineRates:
    """Cost rates of the BEM on one machine (module docstring), for one depth kind and number
    of planes of symmetry.

    Attributes
    ----------
    green_per_entry : float
        [s] per evaluated influence-matrix entry.
    lu_per_cube : float
        [s] per m^3 of a dense complex LU of size m.
    per_problem : float
        [s] per problem at the probe's size, matrices built.
    setup_per_panel : float
        [s] per problem and panel, setting it up.
    fixed_per_panel : float
        [s] per panel, once per configuration.
    probe_panels : int
        n0, the probe's panels (0: not a probe's rates).
    source : str
        Where the rates come from, for the log.
    probe_algebra : float
        [s] a0, one problem's linear algebra at the probe's size (part of ``per_problem``).
    per_build : float
        [s] the part of an influence-matrix build that does not grow with its entries (from a
        second, larger probe mesh; 0 without one).
    drift_per_entry : float
        [s] the mean drift's field evaluation per field point and reference panel (the Green
        function and its gradient, :mod:`simcat.hydro.drift_fields`); 0: not timed.
    """

    green_per_entry: float
    lu_per_cube: float
    per_problem: float
    setup_per_panel: float
    fixed_per_panel: float = 0.0
    probe_panels: int = 0
    source: str = ""
    probe_algebra: float = 0.0
    per_build: float = 0.0
    drift_per_entry: float = 0.0


@dataclass(frozen=True)
class ProbeTimings:
    """What the probe measured (the input of :func:`calibrate`).

    Attributes
    ----------
    panels : int
        n0.
    planes : int
        p, planes of symmetry of the probe mesh.
    first_solve : tuple of float
        [s] the first problem at each sampled frequency: matrices built, K factorised, one solve.
    later_solves : tuple of float
        [s] each of the other ``problems - 1`` problems at each sampled frequency (matrices
        cached), one time a problem.
    setup : float
        [s] setting up all the probe's problems.
    fixed : float
        [s] building the probe's Capytaine mesh and body, and its irregular-frequency check.
    problems : int
        Problems solved at each sampled frequency.
    lu_seconds : float
        [s] one LU of a dense complex ``lu_size`` x ``lu_size`` matrix.
    lu_size : int
    algebra : (float, float), optional
        [s] :func:`time_algebra` at the probe's size and planes: its factorisation and one
        problem's linear algebra (None: the factorisation from ``lu_seconds``, the algebra 0).
    large_panels : int
        n1 of the second, larger probe mesh with the same planes (0: none).
    large_first : tuple of float
        [s] its first problem at each sampled frequency (matrices built, K factorised, one solve).
    drift_fields : tuple of float
        [s] at each sampled frequency, the drift's field evaluation (Green function and gradient)
        at ``drift_entries`` point-panel pairs (empty: not timed).
    drift_entries : int
    """

    panels: int
    planes: int
    first_solve: tuple[float, ...]
    later_solves: tuple[float, ...]
    setup: float
    fixed: float
    problems: int
    lu_seconds: float
    lu_size: int
    algebra: tuple[float, float] | None = None
    large_panels: int = 0
    large_first: tuple[float, ...] = ()
    drift_fields: tuple[float, ...] = ()
    drift_entries: int = 0


def calibrate(t: ProbeTimings, *, source: str = "") -> MachineRates:
    """The rates that reproduce the probe's timings (module docstring).

    Parameters
    ----------
    t : ProbeTimings
    source : str
        For the log.

    Returns
    -------
    MachineRates
    """
    n0, p = float(t.panels), t.planes
    lu = t.lu_seconds / float(t.lu_size) ** 3
    # medians over the sampled frequencies: one of them slowed by another process on a shared
    # machine does not set the estimate (the Green function's own spread over the band is 1.3x)
    per_problem = float(np.median(t.later_solves))
    factor, algebra = (lu * _lu_cube(n0, p), 0.0) if t.algebra is None else t.algebra
    builds = [max(0.0, first - per_problem - factor) for first in t.first_solve]
    green, per_build = float(np.median(builds)) / (n0 * n0 / 2**p), 0.0
    if t.large_panels and len(t.large_first) == len(t.first_solve):
        # two sizes at each frequency: a build's cost per entry apart from its constant part
        # (in finite depth the constant is most of a probe's build: 60-90 ms of 60-100 ms)
        n1 = float(t.large_panels)
        e0, e1 = n0 * n0 / 2**p, n1 * n1 / 2**p
        large = [max(0.0, s - per_problem - lu * _lu_cube(n1, p)) for s in t.large_first]
        if e1 > 2.0 * e0:   # a mesh too small to coarsen leaves the two probes alike: no fit
            slope = float(np.median([(b1 - b0) / (e1 - e0) for b0, b1 in zip(builds, large, strict=True)]))
            if 0 < slope < green:
                green, per_build = slope, float(np.median(builds)) - slope * e0
    setup = t.setup / (len(t.first_solve) * t.problems * n0)
    drift = float(np.median(t.drift_fields)) / t.drift_entries if t.drift_fields and t.drift_entries else 0.0
    return MachineRates(green_per_entry=green, lu_per_cube=lu, per_problem=per_problem,
                        setup_per_panel=setup, fixed_per_panel=t.fixed / n0, probe_panels=int(n0),
                        source=source, probe_algebra=min(algebra, per_problem), per_build=per_build,
                        drift_per_entry=drift)


def _lu_cube(n: float, planes: int) -> float:
    """m^3 of the LU factorisations of K (Capytaine 3.0: two blocks of n/2 with one or two planes)."""
    return n**3 if planes == 0 else n**3 / 4


def time_algebra(panels: int, planes: int, *, repeats: int = 5) -> tuple[float, float]:
    """[s] One factorisation of K and one problem's linear algebra (LU solve, S @ sources) at
    this size, on random matrices of Capytaine's structure for ``planes`` (dense, block
    circulant, nested block circulant): the least of 3 factorisations and of ``repeats`` problems.

    Above :data:`ALGEBRA_BLOCK` panels a block, a block of that size is timed and the times
    scaled as m^3 and m^2 (the memory of a larger one is not spent on a timing).
    """
    from capytaine.tools.block_circulant_matrices import BlockCirculantMatrix, NestedBlockCirculantMatrix, lu_decompose

    nb = 2**planes
    m = max(1, panels // nb)
    mt = min(m, ALGEBRA_BLOCK)
    rng = np.random.default_rng(1)

    def matrix() -> object:
        blocks = rng.standard_normal((nb, mt, mt)) + 1j * rng.standard_normal((nb, mt, mt))
        blocks[0] += 4.0 * mt * np.eye(mt)    # well conditioned, as K's dominant diagonal
        return blocks[0] if nb == 1 else (BlockCirculantMatrix(blocks) if nb == 2
                                          else NestedBlockCirculantMatrix(blocks))

    S, K = matrix(), matrix()
    # the least of a few timings: another process or the BLAS threads waking only add time
    # (a median of five solves was measured 20x its least on an idle machine)
    lu_times = []
    for _ in range(3):
        t0 = time.perf_counter()
        lu = lu_decompose(K)
        lu_times.append(time.perf_counter() - t0)
    times = []
    for _ in range(repeats):
        b = rng.standard_normal(nb * mt) + 1j * rng.standard_normal(nb * mt)
        t1 = time.perf_counter()
        S @ lu.solve(b)  # type: ignore[operator]
        times.append(time.perf_counter() - t1)
    return min(lu_times) * (m / mt) ** 3, min(times) * (m / mt) ** 2


def estimate_seconds(rates: MachineRates, *, panels: int, planes: int, builds: int, problems: int,
                     n_jobs: int = 1, green: bool = True,
                     algebra: tuple[float, float] | None = None) -> float:
    """[s] The BEM's wall time at these rates (module docstring).

    Parameters
    ----------
    rates : MachineRates
    panels : int
        n, the whole mesh (hulls and lid).
    planes : int
        p, planes of symmetry.
    builds : int
        Influence-matrix builds (frequencies, omega = inf included).
    problems : int
        Radiation and diffraction problems.
    n_jobs : int
        Processes solving at once.
    green : bool
        Each build evaluates the Green function (False: the matrices are another mesh's
        blocks, :mod:`simcat.hydro.shared`; only the LU factorisations).
    algebra : (float, float), optional
        [s] L(n, p) and a(n, p) timed at this size (:func:`time_algebra`); default: from
        the rates' LU per m^3 (module docstring).
    """
    n, n0, p = float(panels), float(rates.probe_panels), planes
    if algebra is None:
        lu = rates.lu_per_cube * _lu_cube(n, p)
        la = rates.probe_algebra + 9.0 * rates.lu_per_cube * max(0.0, n * n - n0 * n0) / 2 ** min(p, 1)
    else:
        lu, la = algebra
    # the rest of a problem (boundary condition, pressure integrals, Python): its time at the
    # probe's size; scaled as panels x DOFs it overestimated a loaded machine 3x, where a
    # problem's time is mostly threads waiting for a core (module docstring)
    rest = max(0.0, rates.per_problem - rates.probe_algebra)
    per_build = (rates.per_build + rates.green_per_entry * n * n / 2**p) * green + lu
    per_problem = rest + la + rates.setup_per_panel * n
    return rates.fixed_per_panel * n + (builds * per_build + problems * per_problem) / max(1, n_jobs)


_RATES: dict[tuple[bool, int], MachineRates] = {}
"""Rates measured in this process, by (finite depth, planes)."""


def _probe_mesh(case: Case, configuration: str | None, planes: tuple[str, ...], entries: float = PROBE_ENTRIES):
    """The probe's mesh: the configuration's box and cylinder hulls coarsened to about
    :data:`PROBE_ENTRIES` entries, else a 20 x 8 x 2 m box; with ``planes`` where it has them.
    Returns the PanelMesh and the planes it has."""
    from .bem import _join, _symmetric_capytaine_mesh
    from .cost import configuration_hulls, hull_panel_count
    from .meshing import box_mesh, hull_mesh

    hulls = configuration_hulls(case, configuration)
    target = (entries * 2 ** len(planes)) ** 0.5
    size = case.mesh.panel_size
    if all(h.hull.kind in ("box", "cylinder") for h in hulls):
        for _ in range(8):
            n = sum(hull_panel_count(h, panel_size=size) for h in hulls)
            if n <= 1.3 * target:
                break
            size *= 1.05 * (n / target) ** 0.5
        mesh = _join([hull_mesh(h, panel_size=size, grading=case.mesh.grading) for h in hulls])
    else:
        mesh = box_mesh(length=20.0, beam=8.0, draft=2.0, panel_size=2.5 * (200 / target) ** 0.5)
    if planes and _symmetric_capytaine_mesh(mesh, planes, "probe") is None:
        planes = ()
    return mesh, planes


def _large_probe(case: Case, configuration: str | None, planes: tuple[str, ...]):
    """The probe's hulls at four times its entries with the same planes, as a Capytaine body
    (None when that mesh has other planes): its build against the probe's separates a build's
    constant part from its cost per entry (:func:`calibrate`)."""
    import capytaine as cpt

    from .bem import _symmetric_capytaine_mesh

    panel_mesh, used = _probe_mesh(case, configuration, planes, entries=4 * PROBE_ENTRIES)
    if tuple(used) != tuple(planes):
        return None
    mesh = (_symmetric_capytaine_mesh(panel_mesh, used, "probe_large") if used
            else panel_mesh.to_capytaine(name="probe_large"))
    return cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0)), name="probe_large")


def measure_rates(case: Case, configuration: str | None, planes: tuple[str, ...]) -> MachineRates:
    """Time the probe (module docstring) and calibrate; kept for the process.

    Parameters
    ----------
    case : Case
    configuration : str or None
    planes : tuple of str
        The planes of symmetry the real mesh has.
    """
    import capytaine as cpt
    import scipy.linalg

    finite = bool(np.isfinite(case.environment.water_depth))
    cached = _RATES.get((finite, len(planes)))
    if cached is not None:
        return cached
    from capytaine.bem.problems_checks import _check_wavelength_and_irregular_frequencies

    from .bem import _symmetric_capytaine_mesh
    from .green import bem_solver

    start = time.perf_counter()
    panel_mesh, used = _probe_mesh(case, configuration, planes)
    p = len(used)
    mesh = _symmetric_capytaine_mesh(panel_mesh, used, "probe") if used else panel_mesh.to_capytaine(name="probe")
    body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0)), name="probe")
    large = _large_probe(case, configuration, used)
    omega = np.sort(np.asarray(case.hydrodynamics.omega, dtype=float))
    sample = sorted({float(np.quantile(omega, (k + 0.5) / PROBE_FREQUENCIES, method="nearest"))
                     for k in range(PROBE_FREQUENCIES)})
    env = case.environment
    common = dict(body=body, water_depth=env.water_depth, rho=env.rho, g=env.g)
    first, later, setup, large_first, drift_fields = [], [], 0.0, [], []
    # the drift's fields timed on the larger probe: more reference panels a chunk of points, as
    # on the real mesh, so that a chunk's fixed cost weighs as there
    drift_points, drift_ref = (_drift_probe_points(body if large is None else large)
                               if case.hydrodynamics.mean_drift else (None, 0))
    checks = logging.getLogger("capytaine")
    level = checks.level
    checks.setLevel(logging.ERROR)
    try:
        _check_wavelength_and_irregular_frequencies([cpt.RadiationProblem(**common, radiating_dof="Heave",
                                                                          omega=sample[0])])
        fixed = time.perf_counter() - start
        for w in sample:
            solver = bem_solver()
            t0 = time.perf_counter()
            problems = [cpt.RadiationProblem(**common, radiating_dof=d, omega=w) for d in list(body.dofs)
                        [:PROBE_PROBLEMS - 1]] + [cpt.DiffractionProblem(**common, wave_direction=0.0, omega=w)]
            t1 = time.perf_counter()
            solver.solve(problems[0], keep_details=False, _check_wavelength=False)
            first.append(time.perf_counter() - t1)
            setup += t1 - t0
            for pb in problems[1:]:
                t2 = time.perf_counter()
                solver.solve(pb, keep_details=False, _check_wavelength=False)
                later.append(time.perf_counter() - t2)
            drift_solver, drift_problem = solver, problems[0]
            if large is not None:   # the larger mesh at the same frequency, a fresh solver
                pb = cpt.RadiationProblem(**{**common, "body": large}, radiating_dof="Heave", omega=w)
                drift_solver, drift_problem = bem_solver(), pb
                t3 = time.perf_counter()
                drift_solver.solve(pb, keep_details=False, _check_wavelength=False)
                large_first.append(time.perf_counter() - t3)
            if drift_points is not None:   # the drift's field evaluation, on the larger mesh if any
                drift_fields.append(_time_drift_fields(drift_solver, drift_problem, drift_points))
            del drift_solver
            release_green_caches()   # the frequency's solvers and their 10 MB tables
    finally:
        checks.setLevel(level)
    rng = np.random.default_rng(0)
    a = rng.standard_normal((LU_SIZE, LU_SIZE)) + 1j * rng.standard_normal((LU_SIZE, LU_SIZE))
    t0 = time.perf_counter()
    scipy.linalg.lu_factor(a, overwrite_a=True, check_finite=False)
    lu_seconds = time.perf_counter() - t0
    timings = ProbeTimings(panels=int(mesh.nb_faces), planes=p, first_solve=tuple(first),
                           later_solves=tuple(later), setup=setup, fixed=fixed, problems=PROBE_PROBLEMS,
                           lu_seconds=lu_seconds, lu_size=LU_SIZE, algebra=time_algebra(int(mesh.nb_faces), p),
                           large_panels=int(large.mesh.nb_faces) if large is not None else 0,
                           large_first=tuple(large_first), drift_fields=tuple(drift_fields),
                           drift_entries=0 if drift_points is None else len(drift_points) * drift_ref)
    elapsed = time.perf_counter() - start
    rates = calibrate(timings, source=f"calibrated on this machine by a {timings.panels}-panel probe "
                      f"in {elapsed:.1f} s")
    log.info("BEM cost rates %s: %.3g us per influence entry and %.3g ms per build, %.3g ms per "
             "problem, %.3g ms per panel fixed, LU %.3g ns per m^3, %.3g us per drift field entry",
             rates.source, rates.green_per_entry * 1e6, rates.per_build * 1e3, rates.per_problem * 1e3,
             rates.fixed_per_panel * 1e3, rates.lu_per_cube * 1e9, rates.drift_per_entry * 1e6)
    _RATES[(finite, len(planes))] = rates
    release_green_caches()
    _release_freed_memory()
    return rates


def _drift_probe_points(body) -> tuple[np.ndarray, int]:
    """Field points of the probe's drift timing: its panel centres moved half a panel into the
    fluid (as many as its panels), and the panels of the mesh's reference part."""
    from .drift_fields import symmetry_blocks

    mesh = body.mesh_including_lid
    merged = mesh.merged() if hasattr(mesh, "merged") else mesh
    sym = symmetry_blocks(mesh)
    reference = merged if sym is None else sym[0]
    centres, normals = np.asarray(merged.faces_centers), np.asarray(merged.faces_normals)
    step = 0.5 * float(np.sqrt(np.median(np.asarray(merged.faces_areas))))
    return centres + step * normals, int(reference.nb_faces)


def _time_drift_fields(solver, problem, points: np.ndarray) -> float:
    """[s] The drift's evaluation of the Green function and its gradient at ``points`` against
    the reference panels of ``problem``'s mesh, chunk by chunk as
    :func:`simcat.hydro.drift_fields.green_fields` does (without its products)."""
    from .drift_fields import CHUNK, symmetry_blocks

    mesh = problem.body.mesh_including_lid
    sym = symmetry_blocks(mesh)
    reference = (mesh.merged() if hasattr(mesh, "merged") else mesh) if sym is None else sym[0]
    gf = dict(free_surface=problem.free_surface, water_depth=problem.water_depth,
              wavenumber=problem.encounter_wavenumber)
    t0 = time.perf_counter()
    for start in range(0, len(points), CHUNK):
        solver.engine.green_function.evaluate(points[start:start + CHUNK], reference, early_dot_product=False,
                                              diagonal_term_in_double_layer=False, **gf)
    return time.perf_counter() - t0


def release_green_caches() -> None:
    """Drop what Capytaine's class-level caches keep of finished solvers.

    Capytaine 3.0 caches the finite-depth decomposition of each Green function instance
    (``Delhommeau.find_best_exponential_decomposition``, an ``lru_cache`` of 128 calls on the
    method: it keeps the instance alive, and with it its 10 MB tabulation) and the two-block
    form of the last nested block-circulant matrices. The probe's eight solvers kept 8 x 10 MB
    and its larger mesh's matrices resident after it (the process held 170 MB more after the
    probe than before). The cached values are recomputed, the same, by whoever needs them.
    """
    from capytaine.green_functions.delhommeau import Delhommeau
    from capytaine.tools import block_circulant_matrices

    for cached in (getattr(Delhommeau, "find_best_exponential_decomposition", None),
                   getattr(getattr(block_circulant_matrices, "NestedBlockCirculantMatrix", None),
                           "to_BlockCirculantMatrix", None)):
        clear = getattr(cached, "cache_clear", None)
        if clear is not None:
            clear()


def _release_freed_memory() -> None:
    """Hand the probe's freed matrices back to the system (glibc's ``malloc_trim``), so that the
    BEM's memory measured after it (:class:`simcat.app.guards.BEMMeter`, resident memory above
    its start) is not taken from the probe's leftover heap; nothing where there is no glibc."""
    import ctypes

    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


def calibrated_cost(case: Case, configuration: str | None, cost, *, rates: MachineRates | None = None,
                    n_jobs: int = 1):
    """``cost`` (a :class:`~simcat.hydro.cost.BEMCost`) with its time from this machine's
    rates (measured when not given), when its default estimate exceeds :data:`CALIBRATE_ABOVE`
    (else unchanged)."""
    from .bem import uses_direct_solver

    if rates is None:
        if cost.seconds < CALIBRATE_ABOVE or uses_direct_solver(case, configuration):
            return cost       # small, or the direct method of a gap lid (not the probe's): the table's
        rates = measure_rates(case, configuration, cost.planes)
    seconds = estimate_seconds(rates, panels=cost.panels, planes=len(cost.planes), builds=cost.frequencies,
                               problems=cost.problems, n_jobs=n_jobs,
                               algebra=time_algebra(cost.panels, len(cost.planes)))
    # the configurations solved from its matrices: their own factorisations and problems
    seconds += sum(estimate_seconds(rates, panels=n, planes=p, builds=cost.frequencies, problems=k,
                                    green=False, algebra=time_algebra(n, p)) for _, n, p, k in cost.shared)
    if cost.drift_entries:   # the mean drift's fields and forms at the probe's drift rate
        from .cost import DRIFT_GREEN_RATIO, DRIFT_WORK_RATIO

        per_entry = rates.drift_per_entry or DRIFT_GREEN_RATIO * rates.green_per_entry
        seconds += (cost.frequencies - 1 if case.hydrodynamics.infinite_frequency else cost.frequencies) * (
            per_entry * (cost.drift_entries + DRIFT_WORK_RATIO * cost.drift_work)) / max(1, n_jobs)
    return dataclasses.replace(cost, seconds=seconds, calibration=rates.source)
