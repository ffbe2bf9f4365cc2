"""The sanity checks of a case's physical model, run before any BEM work.

The checks are the stages' (:mod:`simcat.hydro.sanity` and its siblings
:mod:`~simcat.hydro.sanity_geometry`, :mod:`~simcat.hydro.sanity_physics`); this module decides
when they run and with what:

- :func:`check_on_load` when the case loads (:func:`simcat.app.loader.case_from_dict`): rho and
  g, the damping fractions, the modes' stiffness, the mesh files of ``type = "mesh"`` hulls;
  :func:`warn_on_load` once the stage tables are read: seas beyond breaking, the far-field
  drift in shallow water;
- :func:`check_configuration` before a configuration's database is solved, read or reused
  (:meth:`simcat.app.pipeline.Pipeline.database`): its hulls (waterline, sea floor, volume,
  overlaps, unmeshed faces, hinge lines, keel clearance, gap lid) and statics -- the main
  configuration's with the stiffness of the case's connectors and of each variant's, the others
  free floating, as the pipeline solves them;
- :func:`check_attachments` once per case with it: where the connectors and
  ``[[nonlinear_forces]]`` attach, where the wave probes and their relative points stand;
- :func:`check_time_domain_bodies` when the case loads: the ``[[nonlinear_forces]]`` and
  ``[[moorings]]`` ends name bodies of the main configuration (not a group's member);
- :func:`check_member_damping` when the case loads: no ``extra_damping`` on a body that
  moves only as a group's member;
- :func:`check_sweeps_moorings` when the case loads: a ``[[sweeps]]`` over a linear-path
  simulation in a case with ``[[moorings]]``;
- :func:`check_simulation_paths` when the case loads: every ``[[simulations]]`` entry of a case
  with ``[[nonlinear_forces]]`` or ``[[moorings]]`` on the general path, without probe records;
- :func:`check_sweep_limits` when the case loads: every ``[[sweeps]]`` ``limits`` key names an
  output the sweep can have (:func:`sweep_outputs`; a connector's master node is known only
  once its model is built, and checked then); :func:`check_sweep_variants`: the variants of a
  sweep have the same connectors and nonlinear elements;
- :func:`check_database` on an imported database once read: its rho and g, its modes'
  restoring.

A case whose ``[hydrodynamics]`` imports a database (``source``) has no BEM and its hull
entries need not describe the imported geometry: only its mesh files, the case file's values
and the database are checked.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..case import Case
from ..connectors import build_connectors
from ..connectors.case import attachment_points
from ..errors import CaseError
from ..hydro.bodies import configuration_bodies
from ..hydro.meshing import PanelMesh, hull_mesh
from ..hydro.sanity import (
    check_attachment,
    check_geometry,
    check_mesh_file,
    check_statics,
    configuration_hulls,
    static_model,
)
from ..hydro.sanity_geometry import (
    check_gap_lid,
    check_hinge_lines,
    check_omitted_faces,
    check_probes,
    warn_keel_clearance,
)
from ..hydro.sanity_physics import (
    check_damping,
    check_database_constants,
    check_database_modes,
    check_environment,
    check_mode_stiffness,
    warn_shallow_drift,
    warn_steepness,
)
from ..timedomain.moorings import attachment_points as mooring_attachments
from ..timedomain.nonlinear import EARTH

if TYPE_CHECKING:
    from .loader import LoadedCase


def check_on_load(case: Case[Any]) -> None:
    """The case's constants, damping and mode stiffnesses
    (:mod:`simcat.hydro.sanity_physics`), the mesh file of every ``type = "mesh"`` hull
    (:func:`simcat.hydro.sanity.check_mesh_file`)."""
    check_environment(case)
    check_damping(case)
    check_mode_stiffness(case)
    for i, body in enumerate(case.bodies):
        if body.hull.kind == "mesh":
            check_mesh_file(body.hull, file=str(case.path), key=f"bodies[{i}].hull")


def warn_on_load(case: LoadedCase) -> None:
    """Once the stage tables are read: warn of seas beyond the breaking limit and of the
    far-field drift in shallow water (:mod:`simcat.hydro.sanity_physics`)."""
    warn_steepness(case)
    warn_shallow_drift(case)


def check_database(case: Case[Any], db: object) -> None:
    """An imported database's rho and g and its modes' restoring
    (:func:`simcat.hydro.sanity_physics.check_database_constants`,
    :func:`~simcat.hydro.sanity_physics.check_database_modes`)."""
    check_database_constants(case, db)
    check_database_modes(case, db)


def check_configuration(case: LoadedCase, configuration: str | None = None) -> None:
    """Hulls and statics of one configuration, before its BEM.

    Raises
    ------
    CaseError
        From :func:`simcat.hydro.sanity.check_geometry` and
        :func:`~simcat.hydro.sanity.check_statics`.
    """
    if case.hydrodynamics.source is not None:
        return
    name = case.configuration(configuration).name
    check_geometry(case, name)
    check_omitted_faces(case, name)
    check_hinge_lines(case, name)
    hulls = [case.body(h) for h in configuration_hulls(case, name)]
    meshes = [hull_mesh(s, panel_size=case.mesh.panel_size, grading=case.mesh.grading) for s in hulls]
    warn_keel_clearance(case, hulls, meshes)
    check_gap_lid(case, name)
    bodies = configuration_bodies(case, name)
    main = name == case.configuration(None).name    # the connectors act on the main one only
    runs: list[tuple[str, LoadedCase]] = [("", case)]
    if main:
        runs += [(f" (variant {v.name!r})", v.case) for v in case.stages.variants]
    model = None
    for where, run in runs:
        specs = run.stages.connectors if main else ()
        stiffness = None
        if specs:
            model = static_model(case, bodies) if model is None else model
            stiffness = build_connectors(specs, model).stiffness
        check_statics(case, bodies, stiffness, where=where)


def check_attachments(case: LoadedCase) -> None:
    """Every connector node (of the case and of each variant) and every ``[[nonlinear_forces]]``
    point stands near the body it attaches to (:func:`simcat.hydro.sanity.check_attachment`);
    the wave probes stand on open water, their relative points near their bodies
    (:func:`simcat.hydro.sanity_geometry.check_probes`)."""
    meshes: dict[str, PanelMesh] = {}
    seen: set[tuple] = set()
    runs = [("", case)] + [(f" (variant {v.name!r})", v.case) for v in case.stages.variants]
    for where, run in runs:
        for spec in run.stages.connectors:
            for body, point, key, what in attachment_points(spec):
                mark = (body, tuple(np.round(point, 9)), key)
                if mark in seen:
                    continue
                seen.add(mark)
                check_attachment(case, body, point, file=spec.file, key=key, what=what + where,
                                 meshes=meshes)
    for i, element in enumerate(case.stages.nonlinear_forces):
        for body, point, key in ((element.body, element.point, "point"),
                                 (element.body_b, element.point_b, "point_b")):
            check_attachment(case, body, point, file=str(case.path), key=f"nonlinear_forces[{i}].{key}",
                             what=f"{element.kind} {element.name!r}", meshes=meshes)
    for body, point, key, what in mooring_attachments(case.stages.moorings):
        check_attachment(case, body, point, file=str(case.path), key=key, what=what, meshes=meshes)
    check_probes(case, meshes)


def check_time_domain_bodies(case: LoadedCase) -> None:
    """Refuse, when the case is read, a ``[[nonlinear_forces]]`` or ``[[moorings]]`` end on a
    body the main configuration does not have as a body of its own: a hull moving as a member
    of a ``[[groups]]`` entry (the group is the body of the database the time domain runs on) or
    a body the main configuration leaves out. Without this the BEM ran and the time domain
    stopped afterwards. The message names the end's key and the group's or configuration's
    ``members``.

    Raises
    ------
    CaseError
    """
    main = case.configuration(None)
    file = str(case.path)
    ends: list[tuple[str, str]] = []
    for i, element in enumerate(case.stages.nonlinear_forces):
        ends += [(f"nonlinear_forces[{i}].body", element.body),
                 (f"nonlinear_forces[{i}].body_b", element.body_b)]
    for spec in case.stages.moorings:
        # a line's body (its anchor on the earth) is the spec's second end
        second = "body" if spec.kind == "line" else "body_b"
        ends += [(f"{spec.key}.body", spec.body), (f"{spec.key}.{second}", spec.body_b)]
        ends += [(f"{spec.key}.bodies", b) for b in spec.bodies]
    for key, body in ends:
        if body == EARTH or body in main.members:
            continue
        for j, g in enumerate(case.groups):
            if body in g.members and g.name in main.members:
                raise CaseError(file, key, f"names {body!r}, a member of groups[{j}].members "
                                f"(group {g.name!r}, one rigid body in configuration {main.name!r}): "
                                f"attach it to {g.name!r} (its points are global) or take "
                                f"{body!r} out of the group", body)
        raise CaseError(file, key, f"names {body!r}, which is not among configurations[0].members "
                        f"{list(main.members)} (configuration {main.name!r}, the one the time "
                        "domain runs): attach it to one of them", body)


def check_sweeps_moorings(case: LoadedCase) -> None:
    """Refuse, when the case is read, a ``[[sweeps]]`` entry in a case with ``[[moorings]]``
    whose base simulation is on the linear fast path (MoorDyn's lines need the general path;
    :func:`simcat.app.sweep.variant_model` refuses it too, but only once the BEM and the fit
    are done). The message names the simulation's key and the moorings.

    Raises
    ------
    CaseError
    """
    if not (case.stages.sweeps and case.stages.moorings):
        return
    names = [s.name for s in case.stages.simulations]
    for spec in case.stages.sweeps:
        sim = spec.simulation
        if sim.integrator == "linear":
            raise CaseError(str(case.path), f"simulations[{names.index(sim.name)}].integrator",
                            f"sweep {spec.name!r} runs simulation {sim.name!r} on the linear fast "
                            f"path, which cannot take the case's {len(case.stages.moorings)} "
                            "[[moorings]] entries (MoorDyn's lines): set integrator = \"general\"",
                            sim.integrator)


def check_member_damping(case: Case[Any]) -> None:
    """Refuse, when the case is read, an ``extra_damping`` on a body that moves only as a
    member of a ``[[groups]]`` entry (in no configuration as a body of its own): the group's
    own ``extra_damping`` acts there, the member's never did (it was dropped without a word).
    The message names both keys.

    Raises
    ------
    CaseError
    """
    alone = {m for c in case.configurations for m in c.members}
    for i, body in enumerate(case.bodies):
        if body.name in alone or not any(np.any(np.asarray(v) != 0)
                                         for v in body.extra_damping.values()):
            continue
        for j, g in enumerate(case.groups):
            if body.name in g.members:
                raw = case.raw["bodies"][i].get("extra_damping") if isinstance(
                    case.raw.get("bodies"), list) else None
                raise CaseError(str(case.path), f"bodies[{i}].extra_damping",
                                f"body {body.name!r} moves only as a member of groups[{j}].members "
                                f"(group {g.name!r}), whose own extra_damping acts instead: give "
                                f"the damping as groups[{j}].extra_damping (about the group's "
                                "reference point)", raw)


def check_simulation_paths(case: LoadedCase) -> None:
    """Refuse, when the case is read, a ``[[simulations]]`` entry the time domain cannot run
    in a case with ``[[nonlinear_forces]]`` or ``[[moorings]]``: on the linear fast path
    (``integrator = "linear"``, the default; it takes no nonlinear force and no MoorDyn line)
    or with ``wave_probes = true`` (the probe records are synthesised from the linear system's
    probe RAOs, which such a run does not follow). Without this the BEM and the radiation fit
    ran and ``simulate`` stopped afterwards. The message names the simulation's key, its value
    and the entry that forbids it.

    Raises
    ------
    CaseError
    """
    stages = case.stages
    if stages.nonlinear_forces:
        cause = (f"[[nonlinear_forces]] (nonlinear_forces[0] {stages.nonlinear_forces[0].name!r})",
                 "a nonlinear force")
    elif stages.moorings:
        first = stages.moorings[0]
        cause = (f"[[moorings]] ({first.key or 'moorings[0]'} {first.name!r})",
                 "a MoorDyn line")
    else:
        return
    file = str(case.path)
    for i, spec in enumerate(stages.simulations):
        if spec.integrator == "linear":
            raise CaseError(file, f"simulations[{i}].integrator", f"simulation {spec.name!r} asks for "
                            f"the linear fast path, which cannot take {cause[1]}, in a case with "
                            f"{cause[0]}: set integrator = \"general\"", spec.integrator)
        if spec.wave_probes:
            raise CaseError(file, f"simulations[{i}].wave_probes", f"simulation {spec.name!r}: "
                            "the probe records are synthesised from the linear system's probe "
                            f"RAOs, which a run with {cause[0]} does not follow: leave wave_probes "
                            "out of it", spec.wave_probes)
        main = case.configurations[0].name if case.configurations else None
        if (stages.moorings and spec.drift_force != "none" and spec.configuration is not None
                and spec.configuration != main):
            raise CaseError(file, f"simulations[{i}].configuration", f"simulation {spec.name!r} "
                            f"with drift_force = {spec.drift_force!r} on a configuration other than "
                            f"the main one ({main!r}) in a case with {cause[0]}: the lines' statics "
                            "and the moored RAOs its drift needs are solved for the main "
                            "configuration only; run it on the main configuration",
                            spec.configuration)


def sweep_outputs(case: LoadedCase, index: int) -> tuple[list[str], list[str], list[str]]:
    """What the outputs of ``[[sweeps]]`` entry ``index`` are, from the case alone (no mesh,
    no BEM): the DOF names of its base simulation's configuration (``<member>.<dof>``, a
    group's hinge modes after its six), the names of the connectors and the element outputs
    (``<element>.force``) of the case and of the sweep's variants. A task's connector outputs
    are ``<connector>.<master node>.<fx..mz>``, whose nodes only the built model knows.

    Returns
    -------
    dofs, connectors, elements : list of str
    """
    from ..conventions import RIGID_DOFS
    from ..post.sweeps import BASE_VARIANT

    spec = case.stages.sweeps[index]
    dofs: list[str] = []
    for member in case.configuration(spec.simulation.configuration).members:
        group = next((g for g in case.groups if g.name == member), None)
        modes = [m.name for m in group.modes] if group is not None else []
        dofs += [f"{member}.{d}" for d in (*RIGID_DOFS, *modes)]
    runs = [case if v == BASE_VARIANT else next(x.case for x in case.stages.variants if x.name == v)
            for v in spec.variants]
    connectors = sorted({c.name for run in runs for c in run.stages.connectors})
    elements = sorted({f"{e.name}.force" for run in runs for e in run.stages.nonlinear_forces})
    return dofs, connectors, elements


def check_sweep_limits(case: LoadedCase) -> None:
    """Refuse, when the case is read, a ``[[sweeps]]`` ``limits`` key that names no output the
    sweep can have (:func:`sweep_outputs`): before, a misspelt limit was refused only once the
    BEM and the radiation fit were done. A connector output is checked here up to its
    connector's name and force component; its master node once the model is built. A case
    with an imported database (``[hydrodynamics] source``) names its DOFs in the file: checked
    once read. The message names the key, its value and the outputs.

    Raises
    ------
    CaseError
    """
    from ..connectors.fem import FORCE_COMPONENTS

    if case.hydrodynamics.source is not None:
        return
    for i, spec in enumerate(case.stages.sweeps):
        if not spec.limits:
            continue
        dofs, connectors, elements = sweep_outputs(case, i)
        for key, value in spec.limits_as_given.items():
            parts = key.split(".")
            if key in dofs or key in elements or (
                    len(parts) == 3 and parts[0] in connectors and parts[2] in FORCE_COMPONENTS):
                continue
            joined = f"; <connector>.<master node>.<fx..mz> of {connectors}" if connectors else ""
            raise CaseError(str(case.path), f"sweeps[{i}].limits.{key}",
                            f"names no output of sweep {spec.name!r}; outputs: {', '.join(dofs)}"
                            + (f", {', '.join(elements)}" if elements else "") + joined, value)


def check_sweep_variants(case: LoadedCase) -> None:
    """Refuse, when the case is read, a ``[[sweeps]]`` entry whose variants have other
    connectors or nonlinear elements (names, in order) than its first: a sweep compares
    variants with the same outputs. Before, this was refused once the BEM and the fit were
    done; the connectors' master nodes are compared there still. The message names the
    sweep's ``variants`` and the two lists.

    Raises
    ------
    CaseError
    """
    from ..post.sweeps import BASE_VARIANT

    cases = {BASE_VARIANT: case, **{v.name: v.case for v in case.stages.variants}}
    for i, spec in enumerate(case.stages.sweeps):
        named = [(v, [c.name for c in cases[v].stages.connectors],
                  [e.name for e in cases[v].stages.nonlinear_forces]) for v in spec.variants]
        first = named[0]
        for v, connectors, elements in named[1:]:
            if (connectors, elements) != first[1:]:
                raise CaseError(str(case.path), f"sweeps[{i}].variants",
                                f"variant {v!r} has other connectors and nonlinear elements "
                                f"({connectors}, {elements}) than {first[0]!r} ({first[1]}, "
                                f"{first[2]}): a sweep compares variants with the same outputs; "
                                "sweep those variants apart", list(spec.variants))
