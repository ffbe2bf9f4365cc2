"""The typed case: what every stage reads of the bodies, the sea and the BEM set-up.

:func:`read_foundation` reads the foundation tables (``[environment]``, ``[[bodies]]``,
``[[groups]]``, ``[[configurations]]``, ``[mesh]``, ``[hydrodynamics]``) into a :class:`Case`.
Every other top-level table belongs to a stage, which validates it with its own parser; the
application (:mod:`simcat.app.loader`) reads the file, calls the parsers it registers and keeps
their frozen specs in :attr:`Case.stages`: a typed record of them (``simcat.app.loader.Stages``)
that this module cannot name (the stages sit above it), so :class:`Case` is generic in the type of
its ``stages`` and the application's case is ``Case[Stages]`` (``LoadedCase``).

A case may start from another with ``extends = "other.toml"``: see :mod:`simcat.extends`.

The bodies, groups and configurations are defined and read in :mod:`simcat.case_bodies`, the
environment, mesh, wave probes and hydrodynamics in :mod:`simcat.case_hydro`; their public
names are importable from here.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, TypeVar

import numpy as np

from .case_bodies import (
    NO_LID,
    BodySpec,
    Configuration,
    EpsilonToCalibrate,
    GapLidEpsilon,
    GivenEpsilon,
    GroupSpec,
    HingeModeSpec,
    Hull,
    ModeSpec,
    NoLid,
    _check_unique,
    _read_body,
    _read_configurations,
    _read_group,
)
from .case_hydro import (
    CALIBRATION_EPSILON,
    GRADINGS,
    Environment,
    GapLidSpec,
    HydroSpec,
    MeshSpec,
    WaveProbe,
    _read_environment,
    _read_hydrodynamics,
    _read_mesh,
    _read_probes,
    mode_label,
    parse_gap_mode,
)
from .casefile import Table
from .errors import CaseError
from .extends import record_text, resolve_extends_with_texts
from .extends import resolve_extends as resolve_extends  # public here: simcat.case.resolve_extends
from .extends import with_overrides as with_overrides  # public here: simcat.case.with_overrides

__all__ = ["CALIBRATION_EPSILON", "CASE_NAME", "FOUNDATION_TABLES", "GRADINGS", "NO_LID", "BodySpec", "Case",
           "Configuration", "Environment", "EpsilonToCalibrate", "GapLidEpsilon", "GapLidSpec",
           "GivenEpsilon", "GroupSpec", "HingeModeSpec", "Hull", "HydroSpec", "MeshSpec", "ModeSpec",
           "NoLid", "StagesT", "WaveProbe", "mode_label", "parse_gap_mode", "read_foundation",
           "resolve_extends", "with_overrides",
           "with_stages"]

FOUNDATION_TABLES = ("name", "description", "environment", "bodies", "groups", "configurations",
                     "mesh", "hydrodynamics", "wave_probes")

StagesT = TypeVar("StagesT", covariant=True)
"""The type of :attr:`Case.stages`: ``None`` for the foundation alone (:func:`read_foundation`),
``simcat.app.loader.Stages`` once the loader has parsed the stage tables; a stage below the
application names the tables it reads with a :class:`typing.Protocol` (covariant: a
``Case[Stages]`` is a ``Case[P]`` for every protocol ``P`` that ``Stages`` satisfies)."""
_T = TypeVar("_T")

CASE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.+-]{0,99}")
"""A case name: one path component of letters, digits, ``_``, ``.``, ``+``, ``-`` (at most 100
characters, not starting with ``.`` or ``-``), so that ``results/<name>/`` stays a folder
directly under ``results/``: ``""``, ``"."``, ``".."``, ``"a/b"`` and ``"-x"`` are refused."""


@dataclass(frozen=True)
class Case(Generic[StagesT]):
    """A whole analysis, read from a case file.

    Attributes
    ----------
    path : Path
        The case file.
    name : str
        Case name (default: the file's stem); results go to ``results/<name>/``.
    text : str
        The file's full text, followed by the text of every file it extends (stored in results
        files).
    raw : Mapping
        The parsed TOML with ``extends`` resolved, for stages that derive variants of their
        tables.
    stages : StagesT
        The parsed stage tables: ``None`` from :func:`read_foundation`, a
        ``simcat.app.loader.Stages`` (one typed field a table, see
        :data:`simcat.app.loader.STAGE_TABLES`) from the loader.
    wave_probes : tuple of WaveProbe
    """

    path: Path
    name: str
    text: str
    raw: Mapping[str, Any]
    environment: Environment
    bodies: tuple[BodySpec, ...]
    groups: tuple[GroupSpec, ...]
    configurations: tuple[Configuration, ...]
    mesh: MeshSpec
    hydrodynamics: HydroSpec
    stages: StagesT
    wave_probes: tuple[WaveProbe, ...] = ()

    def body(self, name: str) -> BodySpec:
        """The ``[[bodies]]`` entry called ``name``."""
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(name)

    def group(self, name: str) -> GroupSpec:
        """The ``[[groups]]`` entry called ``name``."""
        for g in self.groups:
            if g.name == name:
                return g
        raise KeyError(name)

    def configuration(self, name: str | Configuration | None = None) -> Configuration:
        """A configuration by name; the first (main) one when ``name`` is None; a
        :class:`Configuration` itself as given (one whose eps the pipeline has resolved)."""
        if isinstance(name, Configuration):
            return name
        if name is None:
            return self.configurations[0]
        for c in self.configurations:
            if c.name == name:
                return c
        raise CaseError(str(self.path), "configurations", f"has no configuration {name!r}; "
                        f"known: {[c.name for c in self.configurations]}")


# -- reading ----------------------------------------------------------------------------------
def with_stages(case: Case[Any], stages: _T) -> Case[_T]:
    """``case`` with its :attr:`Case.stages` replaced by ``stages`` (of another type)."""
    return Case(path=case.path, name=case.name, text=case.text, raw=case.raw,
                environment=case.environment, bodies=case.bodies, groups=case.groups,
                configurations=case.configurations, mesh=case.mesh,
                hydrodynamics=case.hydrodynamics, stages=stages, wave_probes=case.wave_probes)


def read_foundation(raw: Mapping[str, Any], *, path: Path, text: str = "") -> tuple[Case[None], Table]:
    """The :class:`Case` of a parsed TOML mapping's foundation tables (no stage tables yet).

    ``extends`` is resolved relative to ``path.parent``; ``text`` is the file's own text.
    Returns the case (``stages`` None, ``raw`` the resolved mapping) and the top-level
    :class:`Table`, on which the caller reads the stage tables and calls ``finish()``.
    """
    file = str(path)
    if "extends" in raw:
        raw, parents = resolve_extends_with_texts(raw, path.parent, file=file)
        text = record_text(text, parents)
    top = Table(raw, file=file)
    name = top.str("name", path.stem)
    if not CASE_NAME.fullmatch(name):
        given = "name" in raw
        raise CaseError(file, "name", "must be one folder name of letters, digits, '_', '.', '+' or "
                        "'-' (not starting with '.' or '-', at most 100 characters), so that the "
                        "results stay under results/<name>/"
                        + ("" if given else "; it defaults to the file's stem: set name = \"...\""),
                        name)
    top.str("description", "")
    environment = _read_environment(top.table("environment", None), file)
    mesh = _read_mesh(top.table("mesh", None), file)
    bodies = tuple(_read_body(t, path.parent) for t in top.tables("bodies"))
    if not bodies:
        raise CaseError(file, "bodies", "needs at least one body")
    names = [b.name for b in bodies]
    _check_unique(names, file, "bodies")
    groups = tuple(_read_group(t, names) for t in top.tables("groups", []))
    _check_unique(names + [g.name for g in groups], file, "groups")
    grouped = [m for g in groups for m in g.members]
    for i, g in enumerate(groups):
        for m in g.members:
            if grouped.count(m) > 1 and not top.has("configurations"):
                raise CaseError(file, f"groups[{i}].members", f"body {m!r} is in two groups")
    configurations = _read_configurations(top.tables("configurations", None), bodies, groups, file)
    hydro = _read_hydrodynamics(top.table("hydrodynamics"), path.parent)
    for i, g in enumerate(groups):
        if g.modes and hydro.source is not None:
            raise CaseError(file, f"groups[{i}].modes", "hinge modes of a group are solved by simcat's BEM; "
                            "an imported database's modes (hydrodynamics.source) take [[bodies.modes]]",
                            [m.name for m in g.modes])
    for i, b in enumerate(bodies):
        if b.modes and hydro.source is None:
            raise CaseError(file, f"bodies[{i}].modes", "generalised modes need a database that has them "
                            "([hydrodynamics] source = a WAMIT NEWMDS run or a Capytaine dataset with the "
                            "extra dofs); simcat's own BEM solves the six rigid DOFs",
                            [m.name for m in b.modes])

    probes = _read_probes(top.tables("wave_probes", []), names + [g.name for g in groups])

    case = Case(path=path, name=name, text=text, raw=raw, environment=environment,
                bodies=bodies, groups=groups, configurations=configurations, mesh=mesh,
                hydrodynamics=hydro, stages=None, wave_probes=probes)
    if probes and mesh.lid:
        raise CaseError(file, "wave_probes", "need the direct BEM solve, which does not take the "
                        "irregular-frequency lid (lid = true) yet: set [mesh] lid = false")
    for b in bodies:
        if mesh.grading != "uniform" and b.hull.kind == "mesh":
            raise CaseError(file, "mesh.grading", f"cannot act on body {b.name!r}'s mesh file "
                            f"(bodies[{names.index(b.name)}].hull.file), whose panels are its own: grade "
                            "them in the mesher, or set grading = \"uniform\"", mesh.grading)
        if mesh.lid and mesh.lid_z is not None and b.hull.kind != "mesh" and -mesh.lid_z >= b.hull.draft:
            raise CaseError(file, "mesh.lid_z", f"must lie above the keel of body {b.name!r} "
                            f"(draft {b.hull.draft} m)", mesh.lid_z)
        if b.hull.kind != "mesh" and np.isfinite(environment.water_depth) \
                and b.hull.draft >= environment.water_depth:
            raise CaseError(file, f"bodies[{names.index(b.name)}].hull.draft",
                            f"must be less than the water depth {environment.water_depth} m",
                            b.hull.draft)
    return case, top
