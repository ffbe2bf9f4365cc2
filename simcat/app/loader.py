"""Reading a case file: the foundation tables, then each stage's table by its own parser.

Each stage owns and validates its table and returns a frozen spec; :data:`STAGE_TABLES`
registers the parser with the type of spec it returns, and :func:`case_from_dict` checks that
every parsed table is of that type and keeps them in a :class:`Stages`, one typed field a table
(the case a stage sees is a ``Case[Stages]``, :data:`LoadedCase`). :class:`Stages` lives here,
not beside :class:`~simcat.case.Case`: the case module is ground, below every stage, and may not
import their spec types; :class:`~simcat.case.Case` is generic in the type of its ``stages``
instead, so a type checker sees each field's type on a ``LoadedCase``.

``[[variants]]`` (dotted overrides of a whole case, the BEM shared) is read here:
each variant is re-parsed as a whole case, its stage tables included.
"""

from __future__ import annotations

import dataclasses
import re
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeAlias

import numpy as np

from ..case import (
    FOUNDATION_TABLES,
    Case,
    EpsilonToCalibrate,
    GivenEpsilon,
    read_foundation,
    with_overrides,
    with_stages,
)
from ..casefile import Table
from ..connectors.case import ConnectorSpec, parse_connectors
from ..errors import CaseError
from ..freqdomain.case import FrequencyDomainSpec, parse_frequency_domain
from ..post.sweeps import SweepSpec, parse_sweeps
from ..radiation.case import RadiationSpec, parse_radiation
from ..timedomain.case import CheckSpec, SimulationSpec, parse_check, parse_simulations
from ..timedomain.moorings import MooringSpec, parse_moorings
from ..timedomain.nonlinear import ElementSpec, parse_nonlinear_forces
from .preflight import (
    check_member_damping,
    check_on_load,
    check_simulation_paths,
    check_sweep_limits,
    check_sweep_variants,
    check_sweeps_moorings,
    check_time_domain_bodies,
    warn_on_load,
)


@dataclass(frozen=True)
class Variant:
    """One ``[[variants]]`` entry: a name, its overrides, and the case they give."""

    name: str
    overrides: Mapping[str, Any]
    case: LoadedCase
    description: str = ""


@dataclass(frozen=True)
class Stages:
    """The parsed stage tables of a case, one field a top-level table (:data:`STAGE_TABLES`);
    a table the case does not have is empty (an array of tables) or None.

    Attributes
    ----------
    connectors : tuple of ConnectorSpec
        ``[[connectors]]`` (:mod:`simcat.connectors.case`).
    frequency_domain : FrequencyDomainSpec or None
        ``[frequency_domain]`` (:mod:`simcat.freqdomain.case`).
    variants : tuple of Variant
        ``[[variants]]``, each with its whole case.
    radiation : RadiationSpec or None
        ``[radiation]`` (:mod:`simcat.radiation.case`); None: the fit's defaults, when a stage
        asks for it.
    simulations : tuple of SimulationSpec
        ``[[simulations]]`` (:mod:`simcat.timedomain.case`).
    check : CheckSpec or None
        ``[check]``.
    nonlinear_forces : tuple of ElementSpec
        ``[[nonlinear_forces]]`` (:mod:`simcat.timedomain.nonlinear`).
    moorings : tuple of MooringSpec
        ``[[moorings]]`` (:mod:`simcat.timedomain.moorings`).
    sweeps : tuple of SweepSpec
        ``[[sweeps]]`` (:mod:`simcat.post.sweeps`).
    """

    connectors: tuple[ConnectorSpec, ...] = ()
    frequency_domain: FrequencyDomainSpec | None = None
    variants: tuple[Variant, ...] = ()
    radiation: RadiationSpec | None = None
    simulations: tuple[SimulationSpec, ...] = ()
    check: CheckSpec | None = None
    nonlinear_forces: tuple[ElementSpec, ...] = ()
    moorings: tuple[MooringSpec, ...] = ()
    sweeps: tuple[SweepSpec, ...] = ()


LoadedCase: TypeAlias = Case[Stages]
"""A case as the loader returns it: the foundation and its :class:`Stages`."""


@dataclass(frozen=True)
class StageTable:
    """A registered stage table: its parser, the spec type it returns, array of tables or not."""

    parse: Callable[[Any, Case], Any]
    spec: type
    array: bool


STAGE_TABLES: dict[str, StageTable] = {
    "connectors": StageTable(parse_connectors, ConnectorSpec, array=True),
    "frequency_domain": StageTable(parse_frequency_domain, FrequencyDomainSpec, array=False),
    "variants": StageTable(lambda t, case: parse_variants(t, case), Variant, array=True),
    "radiation": StageTable(parse_radiation, RadiationSpec, array=False),
    "simulations": StageTable(parse_simulations, SimulationSpec, array=True),
    "check": StageTable(parse_check, CheckSpec, array=False),
    "nonlinear_forces": StageTable(parse_nonlinear_forces, ElementSpec, array=True),
    "moorings": StageTable(parse_moorings, MooringSpec, array=True),
    "sweeps": StageTable(parse_sweeps, SweepSpec, array=True),
}
"""Top-level table name (a field of :class:`Stages`) -> its parser and spec type.

A parser is called as ``parse(table, case)`` where ``table`` is the raw TOML value wrapped in a
:class:`Table` (or a list of them for an array of tables) and ``case`` is the case with its
foundation tables read; it validates every key and returns the spec (an array of tables: a
tuple of specs). ``case.stages`` (a :class:`Stages`) holds the tables parsed before it, the
others at their defaults: every table but
``[[variants]]`` and ``[[sweeps]]`` first, then ``[[variants]]``, then ``[[sweeps]]`` (which
names simulations and variants).
"""

_LAST = {"variants": 1, "sweeps": 2}


def load_case(path: str | Path) -> LoadedCase:
    """Read and validate a case file.

    Parameters
    ----------
    path : str or Path
        The TOML case file.

    Returns
    -------
    Case[Stages]

    Raises
    ------
    CaseError
        Naming the file, the key and the value of the first bad entry.
    """
    path = Path(path)
    file = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise CaseError(file, "", f"cannot be read: {exc.strerror}") from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(file, "", f"is not valid TOML: {exc}") from None
    return case_from_dict(raw, path=path, text=text)


def case_from_dict(raw: Mapping[str, Any], *, path: Path, text: str = "") -> LoadedCase:
    """Build a :class:`Case` from an already parsed TOML mapping (see :func:`load_case`).

    ``extends`` is resolved relative to ``path.parent``; ``text`` is the file's own text.
    """
    file = str(path)
    case, top = read_foundation(raw, path=path, text=text)
    check_imported_arrangement(case)     # before the lid's eps sweep adds configurations
    case = expand_gap_lid(case)
    check_drift_solvable(case)
    check_member_damping(case)
    check_on_load(case)    # mesh files: readable, closed, normals outward (docs/checks.md)
    stages: dict[str, Any] = {}
    # [[variants]] last: each variant re-reads the whole case, so the case's own tables are
    # validated (and their errors named) first, not reported as an invalid variant
    # a sweep names simulations and variants: it comes after both
    for key in sorted(case.raw, key=lambda k: _LAST.get(k, 0)):
        if key in FOUNDATION_TABLES:
            continue
        if key not in STAGE_TABLES:
            raise CaseError(file, key, "is not a known table; known: "
                            + ", ".join(sorted((*FOUNDATION_TABLES, *STAGE_TABLES))))
        top.raw(key)
        entry = STAGE_TABLES[key]
        spec = entry.parse(_wrap(case.raw[key], file, key), with_stages(case, Stages(**stages)))
        items = spec if entry.array else (spec,)
        if not all(isinstance(s, entry.spec) for s in items):
            raise TypeError(f"the parser of [{key}] returned {type(spec).__name__}, not "
                            f"{entry.spec.__name__}" + (" entries" if entry.array else ""))
        stages[key] = spec
    top.finish()
    loaded = with_stages(case, Stages(**stages))
    check_fit_grid(loaded)
    check_time_domain_bodies(loaded)   # contacts and moorings on the main configuration's bodies
    check_sweeps_moorings(loaded)
    check_simulation_paths(loaded)     # the general path with nonlinear forces and moorings
    check_sweep_limits(loaded)         # a limit names an output: before the BEM, not after the fit
    check_sweep_variants(loaded)       # and its variants have the same outputs
    warn_on_load(loaded)   # seas beyond breaking, far-field drift in shallow water (docs/checks.md)
    return loaded


def check_drift_solvable(case: Case[Any]) -> None:
    """Refuse ``[hydrodynamics] mean_drift = true`` where simcat's BEM cannot build the drift,
    when the case is read (before any BEM work): hinge modes (``[[groups.modes]]``) with a gap
    lid or wave probes (the lid / probe path solves no rigid pieces,
    :mod:`simcat.hydro.drift_modes`), and the own QTF (``qtf``) with hinge modes. The message
    names both keys. (The drift alone composes with a gap lid, wave probes or hinge modes:
    :mod:`simcat.hydro.drift_direct`, :mod:`simcat.hydro.drift_modes`.)

    Raises
    ------
    CaseError
    """
    if not case.hydrodynamics.mean_drift:
        return
    file = str(case.path)
    for i, g in enumerate(case.groups):
        if not g.modes:
            continue
        direct = "mesh.gap_lid" if case.mesh.gap_lid is not None else "wave_probes" if case.wave_probes else None
        if direct is not None:
            raise CaseError(file, "hydrodynamics.mean_drift", f"= true with groups[{i}].modes and {direct}: "
                            "the drift of hinge modes is built from rigid pieces, which the gap lid / "
                            f"probe solve does not solve; drop {direct}, the modes or the drift", True)
        if len(g.modes) > 1:
            raise CaseError(file, "hydrodynamics.mean_drift", f"= true with groups[{i}].modes: group "
                            f"{g.name!r} has {len(g.modes)} hinges, and the drift's second-order hinge "
                            "kinematics are built for one a group; drop the drift or all hinges but one", True)
        if case.hydrodynamics.qtf_strip is not None:
            raise CaseError(file, "hydrodynamics.qtf", f"with groups[{i}].modes: simcat's own QTF is "
                            f"built for rigid bodies and group {g.name!r} has hinge modes; drop qtf "
                            "or the modes", {"strip": case.hydrodynamics.qtf_strip})


def check_imported_arrangement(case: Case[Any]) -> None:
    """Refuse, when the case is read, what an imported database (``[hydrodynamics] source``)
    cannot be: its bodies and coefficients are the file's, one arrangement, solved without a
    lid or probes. So a second configuration, a group of its bodies, a gap lid or wave
    probes would be given the file's database as it stands (a configuration of one body the
    two-body coefficients, a group or a lid nothing). The message names both keys.

    Raises
    ------
    CaseError
    """
    source = case.hydrodynamics.source
    if source is None:
        return
    file, why = str(case.path), f"the imported database (hydrodynamics.source {str(source)!r}) is "
    if len(case.configurations) > 1:
        raise CaseError(file, "configurations", why + "one arrangement of its bodies, the file's; "
                        "each configuration would get it as it stands: import each configuration's "
                        "database in a case of its own", [c.name for c in case.configurations])
    if case.groups:
        raise CaseError(file, "groups[0].members", why + "solved for its bodies apart; a group of "
                        "them would move them as they are (list the bodies without [[groups]], or "
                        "import the group's own database)", list(case.groups[0].members))
    if case.mesh.gap_lid is not None:
        raise CaseError(file, "mesh.gap_lid", why + "solved without simcat's gap lid, which would "
                        "not act: drop the lid or solve the case with simcat's BEM", True)
    if case.mesh.grading != "uniform":
        raise CaseError(file, "mesh.grading", why + "solved on its own mesh; simcat's grading would "
                        "not act: drop it or solve the case with simcat's BEM", case.mesh.grading)
    if case.wave_probes:
        raise CaseError(file, "wave_probes", why + "without simcat's wave probes, whose elevations it "
                        "does not hold: drop [[wave_probes]] or solve the case with simcat's BEM",
                        [w.name for w in case.wave_probes])


def check_fit_grid(case: LoadedCase) -> None:
    """Refuse, when the case is read, a ``[hydrodynamics]`` grid the radiation fit cannot take
    (:func:`simcat.radiation.fit.fit_grid_problem`) in a case that asks for the fit
    (``[radiation]``, ``[[simulations]]``, ``[check]``, ``[[sweeps]]``) and solves its own BEM:
    before the BEM, not after it. An imported database's grid is checked once read."""
    from ..radiation.fit import fit_grid_problem

    stages = case.stages
    wants_fit = bool(stages.simulations or stages.sweeps) or stages.check is not None \
        or stages.radiation is not None
    if not wants_fit or case.hydrodynamics.source is not None:
        return
    problem = fit_grid_problem(case.hydrodynamics.omega)
    if problem is not None:
        raise CaseError(str(case.path), "hydrodynamics.omega", problem,
                        np.asarray(case.hydrodynamics.omega).tolist())


def sweep_name(base: str, epsilon: float) -> str:
    """Name of the configuration an eps sweep derives from ``base``: ``twin_eps0p02``."""
    return f"{base}_eps{epsilon:g}".replace(".", "p").replace("-", "m")


def expand_gap_lid(case: Case[None]) -> Case[None]:
    """The configurations of a case with ``[mesh] gap_lid``: each configuration that has a gap
    (or every one, with an explicit ``extent``) takes the first eps under its own name, and
    each further eps gives a configuration ``<name>_eps<value>`` (``.`` written ``p``) right
    after it, solved together with it (:func:`simcat.hydro.bem.solve_sweep`) and analysed
    like any configuration. Configurations without a gap keep no lid. With ``damping_ratio``
    every eps is a derived configuration (the calibration sweep) and the configuration keeps
    its name with an :class:`~simcat.case.EpsilonToCalibrate`, its eps chosen later."""
    from ..hydro.gaplid import configuration_lid

    spec = case.mesh.gap_lid
    if spec is None:
        return case
    out = []
    names = {c.name for c in case.configurations}
    for c in case.configurations:
        if configuration_lid(case, c.name) is None:
            out.append(c)
            continue
        if spec.damping_ratio is not None:
            # the configuration itself at the eps for the target, chosen once the calibration
            # sweep <name>_eps<value> is solved (simcat.app.pipeline.Pipeline.database)
            out.append(dataclasses.replace(c, gap_lid_epsilon=EpsilonToCalibrate(spec.damping_ratio)))
            calibration = spec.epsilon
        else:
            out.append(dataclasses.replace(c, gap_lid_epsilon=GivenEpsilon(spec.epsilon[0])))
            calibration = spec.epsilon[1:]
        for eps in calibration:
            name = sweep_name(c.name, eps)
            if name in names:
                raise CaseError(str(case.path), "mesh.gap_lid.epsilon", f"derives configuration "
                                f"{name!r}, a name the case uses already", eps)
            names.add(name)
            out.append(dataclasses.replace(c, name=name, gap_lid_epsilon=GivenEpsilon(eps), base=c.name))
    if not any(c.has_gap_lid for c in out):
        raise CaseError(str(case.path), "mesh.gap_lid", "finds no gap between facing hull sides in "
                        "any configuration: give its extent = [[x0, x1, y0, y1]] [m]")
    return dataclasses.replace(case, configurations=tuple(out))


def _wrap(value: Any, file: str, key: str) -> Any:
    if isinstance(value, list):
        return [Table(v, file=file, key=f"{key}[{i}]") for i, v in enumerate(value)]
    return Table(value, file=file, key=key)


# -- [[variants]] ----------------------------------------------------------------------------
# Top-level tables whose change would change the BEM inputs; a variant may not touch them,
# except the extra damping of bodies and groups.
_SHARED = ("name", "description", "environment", "bodies", "groups", "configurations", "mesh",
           "hydrodynamics", "wave_probes", "variants", "sweeps")
_DAMPING_KEY = re.compile(r"^(bodies|groups)\[\d+\]\.extra_damping(\.|$)")
_NAME = re.compile(r"^[A-Za-z0-9_\-]+$")


def parse_variants(tables: list[Table], case: Case[Any]) -> tuple[Variant, ...]:
    """Validate ``[[variants]]`` and build each variant's case.

    ``set`` holds dotted keys of the case file (see :func:`simcat.case.with_overrides`). A
    variant may change the stage tables (connectors, ...) and the bodies' and groups'
    ``extra_damping``; what the BEM sees (geometry, masses, mesh, frequencies, environment,
    configurations) is shared and cannot be overridden.
    """
    if isinstance(tables, Table):
        raise tables.error("", "must be an array of tables: write [[variants]]")
    # a variant's case has neither variants nor sweeps (the sweeps run the variants)
    base = {k: v for k, v in case.raw.items() if k not in ("variants", "sweeps")}
    out: list[Variant] = []
    for t in tables:
        name = t.str("name")
        if not _NAME.match(name) or name == "base":
            raise t.error("name", "must be letters, digits, '_' or '-' (and not 'base')", name)
        if name in [v.name for v in out]:
            raise t.error("name", "is used by another variant", name)
        overrides = t.raw("set")
        if not isinstance(overrides, Mapping) or not overrides:
            raise t.error("set", 'must be a table of dotted keys, e.g. { "connectors[0].EI" = 1e20 }',
                          overrides)
        for key in overrides:
            if key.split(".")[0].split("[")[0] in _SHARED and not _DAMPING_KEY.match(key):
                raise t.error(f"set.{key}", "changes what the BEM sees (shared by all variants); "
                              "a variant may change stage tables and extra_damping only")
        try:
            raw = with_overrides(base, overrides)
        except KeyError as exc:
            raise t.error(f"set.{exc.args[0]}", "names no entry of the case file") from None
        try:
            variant_case = case_from_dict(raw, path=case.path, text=case.text)
        except CaseError as exc:
            raise t.error("set", f"gives an invalid case: {exc}") from None
        out.append(Variant(name=name, overrides=dict(overrides), case=variant_case,
                           description=t.str("description", "")))
        t.finish()
    return tuple(out)
