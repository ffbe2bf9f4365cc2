"""The case tables of the time domain: ``[[simulations]]`` and ``[check]``.

Keys, units and defaults are listed in ``docs/timedomain.md``. Headings are in degrees here
and in radians once parsed.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..case import Case
from ..casefile import Table
from ..conventions import heading_to_rad
from ..errors import CaseError, KeyedError
from ..waves import (
    WaveComponents,
    elevation_record,
    irregular_wave,
    jonswap,
    pierson_moskowitz,
    regular_wave,
    tabulated_spectrum,
)
from ..waves.headings import HeadingError, check_heading_table
from ..waves.sea import variance_above_nyquist
from ..waves.transfer import METHODS
from .coverage import BAND_LIMIT as BAND_LIMIT
from .coverage import Coverage as Coverage
from .coverage import check_coverage as check_coverage
from .coverage import check_database_headings as check_database_headings
from .coverage import check_step
from .coverage import sea_coverage as sea_coverage
from .coverage import simulation_coverage as simulation_coverage
from .drift import DRIFT_MODELS

WAVE_KINDS = ("regular", "jonswap", "pierson_moskowitz", "spectrum_table", "elevation_record")
INTEGRATORS = ("linear", "general")

# -- the schema of a [[simulations]] table: every key it may hold --------------------------------
SEA_COMMON_KEYS = ("waves", "heading", "allow_outside_band")
"""The keys of every sea table."""

_DRAWN = ("seed", "spreading", "spreading_headings", "omega_range")
SEA_KEYS: dict[str, tuple[str, ...]] = {
    "regular": ("height", "period", "phase"),
    "jonswap": ("hs", "tp", "gamma", *_DRAWN),
    "pierson_moskowitz": ("hs", "tp", *_DRAWN),
    "spectrum_table": ("spectrum_omega", "spectrum_density", *_DRAWN),
    "elevation_record": ("file",),
}
"""The keys of a sea of each kind (``waves``) beside :data:`SEA_COMMON_KEYS`."""

RUN_KEYS = ("name", "duration", "dt", "ramp", "integrator", "interpolation", "configuration",
            "wave_probes", "drift_force")
"""The keys of a ``[[simulations]]`` entry beside its sea's."""

SIMULATION_KEYS: tuple[str, ...] = tuple(dict.fromkeys(
    RUN_KEYS + SEA_COMMON_KEYS + tuple(k for kind in WAVE_KINDS for k in SEA_KEYS[kind])))
"""Every key a ``[[simulations]]`` table may hold (a key outside it is refused before it is
read; ``docs/timedomain.md`` documents each)."""

@dataclass(frozen=True)
class SeaSpec:
    """A sea state as a case gives it (see :meth:`components`)."""

    kind: str
    heading: float                      # [rad]
    height: float = 0.0                 # regular [m]
    period: float = 0.0                 # regular [s]
    phase: float = 0.0                  # regular [rad]
    hs: float = 0.0                     # [m]
    tp: float = 0.0                     # [s]
    gamma: float = 3.3
    spreading: float | None = None
    spreading_headings: np.ndarray | None = None     # [rad]
    spectrum_omega: np.ndarray | None = None
    spectrum_density: np.ndarray | None = None
    record_time: np.ndarray | None = None
    record_elevation: np.ndarray | None = None
    record_file: str | None = None
    seed: int = 0
    omega_range: tuple[float, float] | None = None
    allow_outside_band: bool = False

    def components(self, *, duration: float, dt: float) -> WaveComponents:
        """The wave components for a run of ``duration`` [s] at step ``dt`` [s]."""
        if self.kind == "regular":
            return regular_wave(height=self.height, period=self.period, heading=self.heading,
                                phase=self.phase)
        if self.kind == "elevation_record":
            return elevation_record(self._array(self.record_time, "file"),
                                    self._array(self.record_elevation, "file"), heading=self.heading)
        return irregular_wave(self._spectrum(), duration=duration, dt=dt, heading=self.heading,
                              spreading=self.spreading, spreading_headings=self.spreading_headings,
                              seed=self.seed, omega_range=self.omega_range,
                              parameters=self.attributes())

    def _spectrum(self) -> Callable[[np.ndarray], np.ndarray]:
        if self.kind == "jonswap":
            return functools.partial(jonswap, hs=self.hs, tp=self.tp, gamma=self.gamma)
        if self.kind == "pierson_moskowitz":
            return functools.partial(pierson_moskowitz, hs=self.hs, tp=self.tp)
        return tabulated_spectrum(self._array(self.spectrum_omega, "spectrum_omega"),
                                  self._array(self.spectrum_density, "spectrum_density"))

    def _array(self, value: np.ndarray | None, key: str) -> np.ndarray:
        """``value``, the array of the sea key ``key`` that this sea needs: a sea built without it
        (by hand, not from a case table) is refused by a :class:`KeyedError` naming the key."""
        if value is None:
            with_spreading = " with spreading" if key == "spreading_headings" else ""
            raise KeyedError(key, f"is required by a waves = {self.kind!r} sea{with_spreading}")
        return value

    def variance_above_nyquist(self, *, duration: float, dt: float,
                               fraction: float = 0.01) -> tuple[float, float]:
        """What a run at step ``dt`` [s] cannot hold of this sea: (variance [m^2] at and above
        the Nyquist frequency pi/dt, and the frequency [rad/s] above which at most
        ``fraction`` of the sea's variance lies).

        An irregular sea's realisation stops below pi/dt
        (:func:`simcat.waves.sea.variance_above_nyquist`); a regular wave or a record's
        components above pi/dt are aliased by the step.
        """
        if self.kind in ("regular", "elevation_record"):
            waves = self.components(duration=duration, dt=dt)
            power = 0.5 * np.sum(np.abs(waves.amplitude) ** 2, axis=0) * (waves.omega > 0)
            lost = float(power[waves.omega > np.pi / dt * (1 + 1e-9)].sum())
            order = np.argsort(waves.omega)
            tail = np.cumsum(power[order][::-1])[::-1]
            above = np.flatnonzero(tail > fraction * tail[0]) if tail[0] > 0 else np.array([0])
            return lost, float(waves.omega[order][above[-1]])
        if self.kind == "spectrum_table":
            top = float(self._array(self.spectrum_omega, "spectrum_omega")[-1])
        else:
            top = 10 * 2 * np.pi / self.tp      # JONSWAP, PM: S(10 omega_p) < 1e-4 S(omega_p)
        return variance_above_nyquist(self._spectrum(), duration=duration, dt=dt, omega_top=top,
                                      omega_range=self.omega_range, fraction=fraction)

    def attributes(self) -> dict[str, Any]:
        """The parameters as results-file attributes (headings in degrees)."""
        out: dict[str, Any] = {"waves": self.kind, "heading": float(np.rad2deg(self.heading))}
        if self.kind == "regular":
            out.update(height=self.height, period=self.period, phase=self.phase)
        elif self.kind in ("jonswap", "pierson_moskowitz"):
            out.update(hs=self.hs, tp=self.tp, seed=self.seed)
            if self.kind == "jonswap":
                out["gamma"] = self.gamma
        elif self.kind == "spectrum_table":
            out["seed"] = self.seed
        if self.spreading is not None:
            out["spreading"] = self.spreading
            out["spreading_headings"] = np.rad2deg(self._array(self.spreading_headings, "spreading_headings"))
        return out


@dataclass(frozen=True)
class SimulationSpec:
    """One ``[[simulations]]`` entry."""

    name: str
    sea: SeaSpec
    duration: float
    dt: float
    ramp: float
    integrator: str
    configuration: str | None = None
    interpolation: str = "dephased"
    nonlinear: tuple[Any, ...] = ()
    wave_probes: bool = False
    drift_force: str = "none"


@dataclass(frozen=True)
class CheckSpec:
    """The ``[check]`` table: what ``simcat check`` compares and its tolerances."""

    heading: float                          # [rad]
    periods: np.ndarray                     # [s]
    wave_height: float = 1.0                # [m]
    regular_duration: float = 1200.0        # [s]
    cycles: int = 10
    irregular: SeaSpec | None = None
    irregular_duration: float = 10800.0     # [s]
    dt: float = 0.1                         # [s]
    ramp: float = 200.0                     # [s]
    settle: float = 400.0                   # [s] after the ramp before (b), (c) compare
    significance: float = 0.02
    amplitude_tolerance: float = 0.01
    phase_tolerance: float = 2.0            # [deg]
    std_tolerance: float = 0.05
    rms_tolerance: float = 0.02
    configuration: str | None = None
    interpolation: str = "dephased"


def _sea(t: Table, folder: Path, *, kinds: tuple[str, ...] = WAVE_KINDS) -> SeaSpec:
    kind = t.str("waves", choices=kinds)
    for key in t.data:
        if key in _ALL_SEA_KEYS and key not in SEA_KEYS[kind]:
            raise t.error(key, f"is not a key of a waves = {kind!r} sea; its keys: "
                          + ", ".join(SEA_COMMON_KEYS + SEA_KEYS[kind]))
    heading = float(heading_to_rad(t.float("heading", 0.0)))
    kw: dict[str, Any] = {"kind": kind, "heading": heading,
                          "allow_outside_band": t.bool("allow_outside_band", False)}
    if kind == "regular":
        kw.update(height=t.float("height", positive=True), period=t.float("period", positive=True),
                  phase=float(np.deg2rad(t.float("phase", 0.0))))
        return SeaSpec(**kw)
    if kind == "elevation_record":
        path = folder / t.str("file")
        try:
            data = np.loadtxt(path, delimiter=None if path.suffix != ".csv" else ",", ndmin=2)
        except (OSError, ValueError) as exc:
            raise t.error("file", f"cannot be read as two columns time [s], elevation [m]: {exc}",
                          str(path)) from None
        if data.shape[1] != 2 or data.shape[0] < 4:
            raise t.error("file", "must hold two columns (time [s], elevation [m]), >= 4 rows",
                          str(path))
        dtr = np.diff(data[:, 0])
        if np.any(dtr <= 0) or not np.allclose(dtr, dtr[0], rtol=1e-6):
            raise t.error("file", "must be sampled at a uniform time step", str(path))
        kw.update(record_time=data[:, 0], record_elevation=data[:, 1], record_file=str(path))
        return SeaSpec(**kw)
    if kind in ("jonswap", "pierson_moskowitz"):
        kw.update(hs=t.float("hs", positive=True), tp=t.float("tp", positive=True))
        if kind == "jonswap":
            kw["gamma"] = t.float("gamma", 3.3, min=1.0)
    else:
        w = t.array("spectrum_omega", positive=True)
        s = t.array("spectrum_density", min=0.0)
        if w.ndim != 1 or w.shape != s.shape or len(w) < 2 or np.any(np.diff(w) <= 0):
            raise t.error("spectrum_omega", "and spectrum_density must be matching increasing "
                          "1-D arrays of >= 2 values", w.tolist())
        kw.update(spectrum_omega=w, spectrum_density=s)
    kw["seed"] = t.int("seed", 0, min=0)
    if t.has("spreading"):
        kw["spreading"] = t.float("spreading", positive=True)
        heads = t.array("spreading_headings")
        if heads.ndim != 1 or len(heads) < 2 or np.any(np.diff(heads) <= 0):
            raise t.error("spreading_headings", "must be >= 2 increasing headings [deg]",
                          heads.tolist())
        _check_spreading(t, heads, t.float("heading", 0.0))
        kw["spreading_headings"] = heading_to_rad(heads)
    if t.has("omega_range"):
        r = t.array("omega_range", shape=(2,), min=0.0)
        if not r[0] < r[1]:
            raise t.error("omega_range", "must be [low, high] with low < high [rad/s]", r.tolist())
        kw["omega_range"] = (float(r[0]), float(r[1]))
    return SeaSpec(**kw)


_ALL_SEA_KEYS = frozenset(k for keys in SEA_KEYS.values() for k in keys)


def _check_spreading(t: Table, heads: np.ndarray, mean: float) -> None:
    """Spreading headings [deg]: each direction once, and the mean heading [deg] among them."""
    try:
        check_heading_table(heading_to_rad(heads))
    except HeadingError as exc:
        raise t.error("spreading_headings", exc.reason, heads.tolist()) from None
    offset = float(np.mod(mean - heads[0], 360.0))
    if offset > heads[-1] - heads[0] + 1e-7:
        raise t.error("spreading_headings", f"do not hold the mean heading {mean:g} deg: the sea "
                      f"would be the cos-2s tail of {mean:g} deg renormalised onto "
                      f"{heads[0]:g}-{heads[-1]:g} deg, coming from elsewhere; give headings on "
                      f"both sides of {mean:g} deg (e.g. {mean - 45:g} to {mean + 45:g})",
                      heads.tolist())


def _configuration(t: Table, case: Case) -> str | None:
    name = t.str("configuration", None)
    if name is not None:
        known = [c.name for c in case.configurations]
        if name not in known:
            raise t.error("configuration", f"names no configuration; known: {known}", name)
    return name


def parse_simulations(tables: list[Table], case: Case) -> tuple[SimulationSpec, ...]:
    """Parse ``[[simulations]]`` (registered in :data:`simcat.app.loader.STAGE_TABLES`)."""
    if isinstance(tables, Table):
        raise CaseError(tables.file, "simulations", "must be an array of tables [[simulations]]")
    folder = Path(case.path).parent
    out = []
    names: list[str] = []
    for t in tables:
        for key in t.data:
            if key not in SIMULATION_KEYS:
                raise t.error(key, "is not a key of [[simulations]]; its keys: "
                              + ", ".join(SIMULATION_KEYS))
        name = t.str("name")
        if not name or any(c in name for c in "./ ") or name in names:
            raise t.error("name", "must be unique, non-empty, without '.', '/' or spaces", name)
        names.append(name)
        sea = _sea(t, folder)
        duration = t.float("duration", positive=True)
        dt = t.float("dt", 0.1, positive=True)
        if duration < 10 * dt:
            raise t.error("duration", f"must be at least 10 time steps (dt = {dt} s)", duration)
        ramp = t.float("ramp", min(100.0, duration / 10), min=0.0)
        if ramp >= duration:
            raise t.error("ramp", f"must be shorter than duration = {duration:g} s (the excitation "
                          "would never reach its full size)", ramp)
        check_step(sea, dt, file=t.file, key=t.key)
        integrator = t.str("integrator", "linear", choices=INTEGRATORS)
        interp = t.str("interpolation", "dephased", choices=METHODS)
        drift = t.str("drift_force", "none", choices=DRIFT_MODELS)
        own_bem = case.hydrodynamics.source is None
        if drift == "qtf" and own_bem and case.hydrodynamics.qtf_strip is None:
            raise t.error("drift_force", "'qtf' needs a difference-frequency QTF: set both mean_drift = "
                          "true and qtf = {strip = ...} (rad/s) in [hydrodynamics] for simcat's BEM "
                          "to build it, or [hydrodynamics] source = a WAMIT run with its .12d", drift)
        hinged = next((i for i, g in enumerate(case.groups) if g.modes), None)
        if drift != "none" and own_bem and hinged is not None:
            raise t.error("drift_force", f"with groups[{hinged}].modes: the mean drift of a hinge mode "
                          "is not built (NaN, docs/drift.md), so the slow drift cannot drive it; set "
                          "drift_force = \"none\" or drop the modes", drift)
        if drift != "none" and own_bem and not case.hydrodynamics.mean_drift:
            raise t.error("drift_force", "needs the mean drift: set [hydrodynamics] mean_drift = true",
                          drift)
        config = _configuration(t, case)
        probes = t.bool("wave_probes", False)
        if probes and not case.wave_probes and case.mesh.gap_lid is None:
            raise t.error("wave_probes", "needs probes: [[wave_probes]] or [mesh] gap_lid (its "
                          "default probes along the gap)", probes)
        t.finish()
        out.append(SimulationSpec(name=name, sea=sea, duration=duration, dt=dt, ramp=ramp,
                                  integrator=integrator, configuration=config,
                                  interpolation=interp, wave_probes=probes, drift_force=drift))
        if case.hydrodynamics.source is None:   # an imported database: checked once it is read
            simulation_coverage(out[-1], len(out) - 1, Coverage.of_case(case), file=t.file)
    return tuple(out)


def parse_check(t: Table, case: Case) -> CheckSpec:
    """Parse ``[check]`` (registered in :data:`simcat.app.loader.STAGE_TABLES`)."""
    folder = Path(case.path).parent
    heading = float(heading_to_rad(t.float("heading", 90.0)))
    periods = t.array("periods", positive=True)
    if periods.ndim != 1 or len(periods) < 1:
        raise t.error("periods", "must be a list of wave periods [s]", periods.tolist())
    irregular = None
    if t.has("irregular"):
        sub = t.table("irregular")
        if not sub.has("heading"):
            sub = Table({**sub.data, "heading": float(np.rad2deg(heading))}, file=sub.file,
                        key=sub.key)
        irregular = _sea(sub, folder, kinds=("jonswap", "pierson_moskowitz", "spectrum_table"))
        sub.finish()
    spec = CheckSpec(
        heading=heading, periods=periods,
        wave_height=t.float("wave_height", 1.0, positive=True),
        regular_duration=t.float("regular_duration", 1200.0, positive=True),
        cycles=t.int("cycles", 10, min=2),
        irregular=irregular,
        irregular_duration=t.float("irregular_duration", 10800.0, positive=True),
        dt=t.float("dt", 0.1, positive=True), ramp=t.float("ramp", 200.0, min=0.0),
        settle=t.float("settle", 400.0, min=0.0),
        significance=t.float("significance", 0.02, min=0.0, max=1.0),
        amplitude_tolerance=t.float("amplitude_tolerance", 0.01, positive=True),
        phase_tolerance=t.float("phase_tolerance", 2.0, positive=True),
        std_tolerance=t.float("std_tolerance", 0.05, positive=True),
        rms_tolerance=t.float("rms_tolerance", 0.02, positive=True),
        configuration=_configuration(t, case),
        interpolation=t.str("interpolation", "dephased", choices=METHODS))
    if float(periods.min()) < 2 * spec.dt * (1 - 1e-12):
        raise t.error("dt", f"is above half the shortest check period {float(periods.min()):g} s "
                      f"(its Nyquist limit, pi/dt = {np.pi / spec.dt:.3g} rad/s): the step aliases "
                      f"that wave onto a slower one; take dt <= {float(periods.min()) / 2:g} s",
                      spec.dt)
    if spec.regular_duration <= spec.ramp + spec.cycles * float(periods.max()):
        raise t.error("regular_duration", "must exceed ramp + cycles x the longest period",
                      spec.regular_duration)
    if spec.irregular is not None and spec.irregular_duration <= spec.ramp + spec.settle + 600:
        raise t.error("irregular_duration", "must exceed ramp + settle by at least 600 s",
                      spec.irregular_duration)
    t.finish()
    if case.hydrodynamics.source is None:   # an imported database: checked once it is read
        check_coverage(spec, Coverage.of_case(case), file=t.file)
    return spec
