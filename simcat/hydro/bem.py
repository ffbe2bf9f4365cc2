"""The BEM core: radiation and diffraction of all bodies together, on Capytaine.

All hulls of a configuration are one Capytaine ``FloatingBody`` whose mesh is the union of the
wetted hull meshes, with six rigid-body DOFs per simcat body given as face-wise motion fields
(zero on the other bodies' panels): full hydrodynamic interaction, DOFs about each body's
reference point. Where the arrangement is symmetric about the xOz plane (y -> -y, e.g. twin
barges placed about y = 0) and/or the yOz plane (x -> -x, fore/aft), the mesh is handed over
as a (nested) ``ReflectionSymmetricMesh`` of the half (quarter); the DOFs, which need not be
symmetric, are unchanged, so the results are the plain path's within round-off.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..case import Case, Configuration
from ..conventions import CAPYTAINE_DOFS, RIGID_DOFS, heading_to_rad
from ..errors import BEMError
from ..versions import stage_version
from .blocks import BEMSetup, assemble_blocks, block_drift, block_of, block_problems, solve_problems
from .bodies import RigidBody, body_matrices, configuration_bodies
from .database import HydroDB
from .meshing import PanelMesh, lid_mesh_for, owner_of_faces, symmetric_half
from .modes import mode_fields, modes_key

if TYPE_CHECKING:
    import capytaine as cpt  # no type stubs: its classes are Any to mypy

log = logging.getLogger(__name__)

DRIFT_FORMAT = 2
"""Version of the mean drift operator stored with a database (:mod:`simcat.hydro.drift`); part
of the BEM key when ``[hydrodynamics] mean_drift`` is on."""


@dataclass(frozen=True)
class BEMModel:
    """What Capytaine solves: the body, its DOF names and the symmetry planes used."""

    body: cpt.FloatingBody
    dof_names: tuple[str, ...]
    planes: tuple[str, ...]
    nb_faces: int


def _join(meshes: list[PanelMesh]) -> PanelMesh:
    out = meshes[0]
    for m in meshes[1:]:
        out = out.join(m)
    return out


def _symmetric_capytaine_mesh(mesh: PanelMesh, planes: tuple[str, ...], name: str):
    """Capytaine mesh of ``mesh`` using ``planes`` (outer first), or None if not symmetric."""
    import capytaine as cpt

    part = mesh
    for plane in planes:
        half = symmetric_half(part, plane)
        if half is None:
            return None
        part = half
    cpt_mesh = part.to_capytaine(name=name)
    for plane in reversed(planes):
        cpt_mesh = cpt.ReflectionSymmetricMesh(half=cpt_mesh, plane=plane, name=name)
    return cpt_mesh


def find_symmetry(mesh: PanelMesh, lid: PanelMesh | None) -> tuple[str, ...]:
    """The symmetry planes the hull (and lid) meshes have: ``("xOz", "yOz")``, one, or none."""
    for planes in (("xOz", "yOz"), ("xOz",), ("yOz",)):
        if _symmetric_capytaine_mesh(mesh, planes, "probe") is None:
            continue
        if lid is not None and _symmetric_capytaine_mesh(lid, planes, "probe") is None:
            continue
        return planes
    return ()


def build_bem_model(case: Case, bodies: list[RigidBody], *, symmetry: bool | None = None) -> BEMModel:
    """The Capytaine body of a configuration.

    Parameters
    ----------
    case : Case
    bodies : list of RigidBody
        From :func:`simcat.hydro.bodies.configuration_bodies`.
    symmetry : bool, optional
        Use the planes of symmetry the geometry has; default from ``[mesh] symmetry``.
    """
    import capytaine as cpt

    symmetry = case.mesh.symmetry if symmetry is None else symmetry
    labelled = [(i, m) for i, b in enumerate(bodies) for m in b.meshes]
    hull = _join([m for _, m in labelled])
    lid = None
    if case.mesh.lid:
        lids = [lid_mesh_for(spec, panel_size=case.mesh.panel_size, z=case.mesh.lid_z if case.mesh.lid_z is not None
                              else -0.1 * spec.hull.draft)
                for b in bodies for spec in b.hulls]
        placed = [lm.translated(spec.position) for lm, spec in
                  zip(lids, [s for b in bodies for s in b.hulls], strict=True) if lm is not None]
        lid = _join(placed) if placed else None
    planes = find_symmetry(hull, lid) if symmetry else ()
    if planes:
        cpt_mesh = _symmetric_capytaine_mesh(hull, planes, "hulls")
        cpt_lid = _symmetric_capytaine_mesh(lid, planes, "lid") if lid is not None else None
    else:
        cpt_mesh = hull.to_capytaine(name="hulls")
        cpt_lid = lid.to_capytaine(name="lid") if lid is not None else None
    centers = np.asarray(cpt_mesh.faces_centers)
    owner = owner_of_faces(centers, labelled)
    dofs: dict[str, np.ndarray] = {}
    names: list[str] = []
    for i, b in enumerate(bodies):
        mask = (owner == i)[:, None].astype(float)
        arm = centers - b.reference_point
        for k, dof in enumerate(RIGID_DOFS):
            axis = np.eye(3)[k % 3]
            field = np.broadcast_to(axis, centers.shape) if k < 3 else np.cross(axis, arm)
            name = f"{b.name}__{CAPYTAINE_DOFS[k]}"
            dofs[name] = field * mask
            names.append(f"{b.name}.{dof}")
        if b.modes:  # a group's hinges: custom dofs, the rigid motion of each hull (simcat.hydro.modes)
            hull_index = np.full(len(centers), -1)
            hull_index[owner == i] = owner_of_faces(centers[owner == i], list(enumerate(b.meshes)))
            for mode, field in zip(b.modes, mode_fields(b, centers, hull_index), strict=True):
                dofs[f"{b.name}__{mode.name}"] = field
                names.append(f"{b.name}.{mode.name}")
    body = cpt.FloatingBody(mesh=cpt_mesh, dofs=dofs, lid_mesh=cpt_lid, name="simcat")
    log.info("BEM mesh: %d panels%s, symmetry %s", cpt_mesh.nb_faces,
             f" + {cpt_lid.nb_faces} lid panels" if cpt_lid is not None else "",
             "+".join(planes) if planes else "none")
    return BEMModel(body=body, dof_names=tuple(names), planes=planes, nb_faces=int(cpt_mesh.nb_faces))


def prepare_bem(case: Case, configuration: str | None = None, *,
                symmetry: bool | None = None) -> tuple[BEMSetup, list[RigidBody]]:
    """Step (a) of :func:`solve_case`: the checks, the bodies and the Capytaine body of a
    configuration solved by Capytaine's own solve (:mod:`simcat.hydro.blocks`).

    Parameters
    ----------
    case : Case
    configuration : str, optional
        Name of a configuration; the main one by default.
    symmetry : bool, optional
        Override ``[mesh] symmetry``.

    Returns
    -------
    setup : BEMSetup
    bodies : list of RigidBody

    Raises
    ------
    BEMError
        For a frequency too low in finite depth.
    """
    env, spec = case.environment, case.hydrodynamics
    bodies = configuration_bodies(case, configuration)
    model = build_bem_model(case, bodies, symmetry=symmetry)
    omega = np.asarray(spec.omega, dtype=float)
    if np.isfinite(env.water_depth) and omega.min() <= 0.02:
        raise BEMError(f"{case.path}: hydrodynamics: omega = {omega.min()} rad/s is too low for "
                       "Capytaine in finite depth (it fails at omega <= 0.02 rad/s)")
    mass, stiffness = body_matrices(bodies, rho=env.rho, g=env.g)
    setup = BEMSetup(path=str(case.path), body=model.body, dof_names=model.dof_names,
                     bodies=tuple(b.info() for b in bodies), mass=mass, stiffness=stiffness,
                     omega=omega, heading=heading_to_rad(spec.heading), water_depth=env.water_depth,
                     rho=env.rho, g=env.g, infinite_frequency=bool(spec.infinite_frequency),
                     mean_drift=bool(spec.mean_drift),
                     reference_points=np.array([b.reference_point for b in bodies], dtype=float).reshape(-1, 3))
    return setup, bodies


def solve_case(case: Case, configuration: str | None = None, *, symmetry: bool | None = None,
               progress: bool = False, n_jobs: int = 1) -> HydroDB:
    """Solve the BEM problems of a configuration and return its :class:`HydroDB`.

    Radiation for every DOF and frequency (and omega = inf when the case asks), diffraction for
    every frequency and heading, all bodies together: :func:`prepare_bem`, then every
    frequency as one block (:func:`simcat.hydro.blocks.block_problems`) and its assembly
    (:func:`simcat.hydro.blocks.assemble_blocks`), the steps a Dask cluster runs block by block.

    Parameters
    ----------
    case : Case
    configuration : str, optional
        Name of a configuration; the main one by default.
    symmetry : bool, optional
        Override ``[mesh] symmetry``.
    progress : bool
        Show Capytaine's progress bar on the terminal.
    n_jobs : int
        Processes for Capytaine (joblib).

    Raises
    ------
    BEMError
        When some problems return non-finite values; the message names them.
    """
    from .green import bem_solver

    if uses_direct_solver(case, configuration):
        name = case.configuration(configuration).name
        return solve_sweep(case, [name], symmetry=symmetry, progress=progress)[name]
    spec = case.hydrodynamics
    setup, bodies = prepare_bem(case, configuration, symmetry=symmetry)
    omega, heading = setup.omega, setup.heading
    problems = block_problems(setup, omega, infinite=setup.infinite_frequency)
    solver = bem_solver()
    hinged = any(b.modes for b in bodies)
    # the panel fields (sources, potential, hull velocity) are kept only for the drift operator
    velocity: dict | None = {} if spec.mean_drift and not hinged else None
    results = solve_problems(problems, solver, progress=progress, n_jobs=n_jobs,
                             keep_details=bool(spec.mean_drift), velocity=velocity)
    block = block_of(setup, omega, results)
    if spec.mean_drift and not block.failed and not hinged:
        block = dataclasses.replace(block, drift=block_drift(setup, solver, results, omega, velocity=velocity))
    # hinge modes: the drift is built below from the hulls as rigid pieces, not from the blocks
    db = assemble_blocks(dataclasses.replace(setup, mean_drift=False) if hinged else setup, [block])
    env = case.environment
    if spec.mean_drift and hinged:   # hinge modes: the hulls as rigid pieces (hydro/drift_modes)
        from .drift_modes import modes_drift

        db = db.replace(drift=modes_drift(solver, setup, bodies, progress=progress, n_jobs=n_jobs))
    if spec.mean_drift and spec.qtf_strip is not None:
        from .qtf import qtf_operator

        db = db.replace(qtf_operator=qtf_operator(
            solver, results, omega=omega, heading=heading, strip=spec.qtf_strip,
            reference_points=np.array([b.reference_point for b in bodies]), rho=env.rho, g=env.g))
    return db


def uses_direct_solver(case: Case, configuration: str | Configuration | None = None) -> bool:
    """Whether a configuration is solved by the direct method of :mod:`simcat.hydro.gaplid`
    (it has a gap lid, or the case has wave probes) rather than Capytaine's own solve."""
    return case.configuration(configuration).has_gap_lid or bool(case.wave_probes)


def sweep_siblings(case: Case, configuration: str | Configuration | None = None) -> list[str]:
    """The configurations solved together with ``configuration``: those of the same members
    that an eps sweep of ``[mesh] gap_lid`` derived from the same configuration of the file
    (the configuration alone without a lid)."""
    c = case.configuration(configuration)
    if not c.in_sweep:
        return [c.name]      # a configuration calibrated to a target is solved once its eps is known
    base = c.base or c.name
    return [o.name for o in case.configurations if (o.base or o.name) == base and o.in_sweep]


def solve_sweep(case: Case, configurations: Sequence[str | Configuration], *, symmetry: bool | None = None,
                progress: bool = False) -> dict[str, HydroDB]:
    """Solve configurations that differ only in the gap lid's eps together: the direct
    method's matrices are built once per frequency and the lid rows changed for each eps
    (:func:`simcat.hydro.gaplid.solve_frequency`).

    Parameters
    ----------
    case : Case
    configurations : sequence of str or Configuration
        Names (or configurations whose eps the pipeline has resolved); all of the same members
        (:func:`sweep_siblings`).
    symmetry : bool, optional
        Override ``[mesh] symmetry``.
    progress : bool
        Log each frequency.

    Returns
    -------
    dict
        Configuration name -> HydroDB (with its ``gap_lid_epsilon``, probes and elevations).

    Raises
    ------
    BEMError
        When some frequencies return non-finite values.
    """
    from .gaplid import configuration_lid, direct_model, probe_names, probe_points
    from .green import bem_solver

    configs = [case.configuration(n) for n in configurations]
    members = {c.members for c in configs}
    if len(members) != 1:
        raise ValueError(f"solve_sweep: configurations {[c.name for c in configs]} have different members")
    env, spec = case.environment, case.hydrodynamics
    bodies = configuration_bodies(case, configs[0].name)
    symmetry = case.mesh.symmetry if symmetry is None else symmetry
    model = build_bem_model(case, bodies, symmetry=False)
    hull = _join([m for b in bodies for m in b.meshes])
    lid = configuration_lid(case, configs[0].name) if configs[0].has_gap_lid else None
    planes = find_symmetry(hull, lid.mesh if lid is not None else None) if symmetry else ()
    dm = direct_model(model.body, hull, lid, planes)
    probes = probe_points(case, lid)
    try:
        eps = np.array([c.epsilon or 0.0 for c in configs])
    except ValueError:
        raise ValueError(f"configurations {[c.name for c in configs]}: a gap lid eps is not chosen yet "
                         "(damping_ratio: the pipeline calibrates it first)") from None
    omega = np.asarray(spec.omega, dtype=float)
    heading = heading_to_rad(spec.heading)
    if np.isfinite(env.water_depth) and omega.min() <= 0.02:
        raise BEMError(f"{case.path}: hydrodynamics: omega = {omega.min()} rad/s is too low for "
                       "Capytaine in finite depth (it fails at omega <= 0.02 rad/s)")
    log.info("BEM (lid/probe solve) of %s: %d hull panels + %d lid panels, symmetry %s, eps %s, %d probes",
             [c.name for c in configs], len(dm.hull_index), len(dm.lid_index), "+".join(planes) or "none",
             eps.tolist(), len(probes))
    solver = bem_solver()
    fields: list | None = [] if spec.mean_drift else None    # the drift's panel fields, each frequency
    F, FD, ER, ED, FK = _sweep_frequencies(dm, model.body, omega, heading, eps, lid, env, probes,
                                           solver, progress, fields=fields)
    nw, n_p = len(omega), len(probes)
    bad = [f"omega={omega[k]:.4g} rad/s" for k in range(nw)
           if not (np.all(np.isfinite(F[:, k])) and np.all(np.isfinite(FD[:, :, k])))]
    if bad:
        raise BEMError(f"{case.path}: the direct BEM solve returned non-finite values at "
                       + ", ".join(bad[:5]) + (f" and {len(bad) - 5} more" if len(bad) > 5 else ""))
    A_inf = None
    if spec.infinite_frequency:
        A_inf = _infinite_added_mass(model.body, env, solver)
    mass, stiffness = body_matrices(bodies, rho=env.rho, g=env.g)
    out = {}
    names = probe_names(case, n_p)
    for e, c in enumerate(configs):
        out[c.name] = HydroDB(
            dof_names=model.dof_names, bodies=tuple(b.info() for b in bodies), omega=omega, heading=heading,
            added_mass=F[e].real / omega[:, None, None] ** 2, radiation_damping=F[e].imag / omega[:, None, None],
            excitation_force=FK + FD[e], froude_krylov_force=FK, diffraction_force=FD[e],
            added_mass_inf=A_inf, hydrostatic_stiffness=stiffness, mass_matrix=mass,
            water_depth=env.water_depth, rho=env.rho, g=env.g, gap_lid_epsilon=c.epsilon,
            probe_positions=probes if n_p else None, probe_names=names if n_p else (),
            radiation_elevation=ER[e] if n_p else None, diffraction_elevation=ED[e] if n_p else None)
        if fields is not None:
            out[c.name] = _with_direct_drift(out[c.name], solver, model.body, lid, float(eps[e]),
                                             [(f[0][e], f[1][e]) for f in fields], bodies, case)
    return out


def _with_direct_drift(db: HydroDB, solver: Any, body: Any, lid: Any, epsilon: float, fields: list,
                       bodies: list[RigidBody], case: Case) -> HydroDB:
    """``db`` with the mean drift (and own QTF) of one eps of the lid / probe path
    (:func:`simcat.hydro.drift_direct.direct_drift`)."""
    from .drift_direct import direct_drift

    env, spec = case.environment, case.hydrodynamics
    log.info("mean drift (lid/probe solve, eps %g): panel fields of %d frequencies", epsilon, len(fields))
    drift, qtf = direct_drift(solver, body, lid, epsilon, fields, omega=db.omega, heading=db.heading,
                              reference_points=np.array([b.reference_point for b in bodies]),
                              water_depth=env.water_depth, rho=env.rho, g=env.g, qtf_strip=spec.qtf_strip)
    return db.replace(drift=drift, qtf_operator=qtf)


def _sweep_frequencies(dm: Any, body: Any, omega: np.ndarray, heading: np.ndarray, eps: np.ndarray,
                       lid: Any, env: Any, probes: np.ndarray, solver: Any, progress: bool,
                       fields: list | None = None
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The frequency loop of :func:`solve_sweep`: the direct solve of every eps at each frequency
    (:func:`simcat.hydro.gaplid.solve_frequency`) and Capytaine's Froude-Krylov force.

    Parameters
    ----------
    dm : DirectModel
        The hull and lid panels (:func:`simcat.hydro.gaplid.direct_model`).
    body : capytaine FloatingBody
        The joined bodies with their DOFs.
    omega : ndarray (nw,)
        [rad/s].
    heading : ndarray (nb,)
        [rad].
    eps : ndarray (ne,)
        Gap lid damping of each configuration [-].
    lid : GapLid or None
    env : Environment
        Water depth [m], rho [kg/m^3], g [m/s^2].
    probes : ndarray (n_p, 3)
        Free-surface probe points [m].
    solver : capytaine BEMSolver
    progress : bool
        Log each frequency.
    fields : list, optional
        Appended with each frequency's panel sources and potential (ne, n_panels, n + nb), for
        the mean drift (:attr:`simcat.hydro.gaplid.DirectSolution.sources`).

    Returns
    -------
    F, FD, ER, ED, FK : ndarray (complex)
        Radiation force (ne, nw, n, n), diffraction force (ne, nb, nw, n), radiation and
        diffraction elevations at the probes (ne, nw, n, n_p), (ne, nb, nw, n_p), and the
        Froude-Krylov force (nb, nw, n), in Capytaine's units (F = omega^2 A + i omega B).
    """
    import capytaine as cpt
    from capytaine.bem.airy_waves import froude_krylov_force

    from .gaplid import solve_frequency

    n, nw, nb, ne, n_p = body.nb_dofs, len(omega), len(heading), len(eps), len(probes)
    F = np.zeros((ne, nw, n, n), dtype=complex)
    FD = np.zeros((ne, nb, nw, n), dtype=complex)
    ER = np.zeros((ne, nw, n, n_p), dtype=complex)
    ED = np.zeros((ne, nb, nw, n_p), dtype=complex)
    FK = np.zeros((nb, nw, n), dtype=complex)
    cpt_dofs = list(body.dofs)
    for k, w in enumerate(omega):
        sol = solve_frequency(dm, omega=float(w), headings=heading, epsilons=eps,
                              weight=lid.weight if lid is not None else None, depth=env.water_depth,
                              rho=env.rho, g=env.g, probes=probes, solver=solver,
                              keep_fields=fields is not None)
        if fields is not None:
            fields.append((sol.sources, sol.potential))
        F[:, k], FD[:, :, k] = sol.radiation_force, sol.diffraction_force
        ER[:, k], ED[:, :, k] = sol.radiation_elevation, sol.diffraction_elevation
        for m, b in enumerate(heading):
            pb = cpt.DiffractionProblem(body=body, wave_direction=float(b), omega=float(w),
                                        water_depth=env.water_depth, rho=env.rho, g=env.g)
            f = froude_krylov_force(pb)
            FK[m, k] = [f[d] for d in cpt_dofs]
        if progress:
            log.info("omega %.4g rad/s done (%d/%d)", w, k + 1, nw)
    return F, FD, ER, ED, FK


def _infinite_added_mass(body: Any, env: Any, solver: Any) -> np.ndarray:
    """A_inf (n, n) [kg, kg m, kg m^2] of ``body`` by Capytaine at omega = inf (phi = 0 on the
    lid at omega = inf, as on the free surface: no lid term)."""
    import capytaine as cpt

    cpt_dofs = list(body.dofs)
    common = dict(body=body, water_depth=env.water_depth, rho=env.rho, g=env.g)
    res = solver.solve_all([cpt.RadiationProblem(**common, radiating_dof=d, omega=np.inf)
                            for d in cpt_dofs], progress_bar=False)
    return np.array([[r.added_mass[d] for r in res] for d in cpt_dofs])


def capytaine_version() -> str:
    """Capytaine's version, from its installed metadata (importing Capytaine, some 0.5 s,
    is left to the BEM itself); its ``__version__`` where it runs from a source tree."""
    from importlib import metadata

    try:
        return metadata.version("capytaine")
    except metadata.PackageNotFoundError:
        import capytaine

        return str(capytaine.__version__)


def bem_input_hash(case: Case, configuration: str | Configuration | None = None) -> str:
    """SHA-256 of everything the BEM of a configuration depends on.

    Hull geometry and placement, mesh file contents, each body's reference point, mesh options,
    frequencies, headings, environment, Capytaine's version; not the mass properties (the body
    matrices are recomputed from the case, :func:`simcat.hydro.bodies.with_body_matrices`).
    A configuration derived from another's solution (:func:`simcat.hydro.reuse.reuse_source`)
    is keyed on that configuration's key and the transform
    (:func:`simcat.hydro.reuse.derived_key`).

    ``configuration`` may be one whose eps the pipeline has resolved (its calibrated eps is
    keyed, like a given one).

    Raises
    ------
    ValueError
        For a configuration whose eps is still to be calibrated.
    """
    from .reuse import derived_key, dof_names_of, reuse_source, transform_of

    source = reuse_source(case, configuration)
    if source is not None:   # derived from the source's solution (simcat.hydro.reuse), no solve
        name = case.configuration(configuration).name
        return derived_key(bem_input_hash(case, source), transform_of(case, source, name),
                           dof_names_of(configuration_bodies(case, name)))
    bodies = configuration_bodies(case, case.configuration(configuration).name)
    hulls = []
    for b in bodies:
        for h in b.hulls:
            entry = {"kind": h.hull.kind, "length": h.hull.length, "beam": h.hull.beam,
                     "radius": h.hull.radius, "draft": h.hull.draft, "omit": list(h.hull.omit_faces),
                     "position": h.position.tolist()}
            if h.hull.file is not None:
                entry["file"] = hashlib.sha256(Path(h.hull.file).read_bytes()).hexdigest()
            hulls.append(entry)
    key = {
        "format": stage_version("hydro"), "capytaine": capytaine_version(),
        "bodies": [[b.name, b.reference_point.tolist(), [h.name for h in b.hulls]] for b in bodies],
        "hulls": hulls, "mesh": [case.mesh.panel_size, case.mesh.lid, case.mesh.lid_z, case.mesh.symmetry],
        "omega": np.asarray(case.hydrodynamics.omega).tolist(),
        "heading": np.asarray(case.hydrodynamics.heading).tolist(),
        "inf": case.hydrodynamics.infinite_frequency,
        "env": [case.environment.water_depth, case.environment.rho, case.environment.g],
    }
    if case.mesh.grading != "uniform":
        # a graded mesh is another mesh; the uniform default keeps the key it had before the key
        key["grading"] = case.mesh.grading
    if case.hydrodynamics.mean_drift:
        # the drift operator's form (2: with the hydrostatic second-order terms): a stored
        # operator of an earlier form is computed again; without the drift the key is what it
        # was before the drift existed, so stored databases stay valid
        key["drift"] = DRIFT_FORMAT
        if case.hydrodynamics.qtf_strip is not None:
            from .qtf import QTF_FORMAT

            key["qtf"] = [QTF_FORMAT, case.hydrodynamics.qtf_strip]
    if uses_direct_solver(case, configuration):
        from .gaplid import configuration_lid, probe_points

        config = case.configuration(configuration)
        lid = configuration_lid(case, config.name) if config.has_gap_lid else None
        key["direct"] = {
            "epsilon": config.epsilon,
            "lid": None if lid is None else [list(lid.rectangles), lid.mesh.vertices.round(9).tolist(),
                                             lid.mesh.faces.tolist(), lid.weight.round(12).tolist()],
            "probes": probe_points(case, lid).tolist(),
            "probe_names": [p.name for p in case.wave_probes]}
    if any(b.modes for b in bodies):
        key["modes"] = modes_key(bodies)
    text = json.dumps(key, sort_keys=True, default=float)
    return hashlib.sha256(text.encode()).hexdigest()
