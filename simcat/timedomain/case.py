"""The case tables of the time domain: ``[[simulations]]`` and ``[check]``.

Depends on: :mod:`simcat.casefile`, :mod:`simcat.errors`, :mod:`simcat.waves`.

Keys, units and defaults are listed in ``docs/timedomain.md``. Headings are in degrees here
and in radians once parsed.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..case import Case
from ..casefile import Table
from ..conventions import heading_to_rad
from ..errors import CaseError
from ..waves import (
    WaveComponents,
    elevation_record,
    irregular_wave,
    jonswap,
    pierson_moskowitz,
    regular_wave,
    tabulated_spectrum,
)
from ..waves.transfer import METHODS

WAVE_KINDS = ("regular", "jonswap", "pierson_moskowitz", "spectrum_table", "elevation_record")
INTEGRATORS = ("linear", "general")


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
    seed: int = 0
    omega_range: tuple[float, float] | None = None

    def components(self, *, duration: float, dt: float) -> WaveComponents:
        """The wave components for a run of ``duration`` [s] at step ``dt`` [s]."""
        if self.kind == "regular":
            return regular_wave(height=self.height, period=self.period, heading=self.heading,
                                phase=self.phase)
        if self.kind == "elevation_record":
            return elevation_record(self.record_time, self.record_elevation, heading=self.heading)
        if self.kind == "jonswap":
            spec = functools.partial(jonswap, hs=self.hs, tp=self.tp, gamma=self.gamma)
        elif self.kind == "pierson_moskowitz":
            spec = functools.partial(pierson_moskowitz, hs=self.hs, tp=self.tp)
        else:
            spec = tabulated_spectrum(self.spectrum_omega, self.spectrum_density)
        return irregular_wave(spec, duration=duration, dt=dt, heading=self.heading,
                              spreading=self.spreading, spreading_headings=self.spreading_headings,
                              seed=self.seed, omega_range=self.omega_range,
                              parameters=self.attributes())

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
            out["spreading_headings"] = np.rad2deg(self.spreading_headings)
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
    heading = float(heading_to_rad(t.float("heading", 0.0)))
    kw: dict[str, Any] = {"kind": kind, "heading": heading}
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
        kw.update(record_time=data[:, 0], record_elevation=data[:, 1])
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
        kw["spreading_headings"] = heading_to_rad(heads)
    if t.has("omega_range"):
        r = t.array("omega_range", shape=(2,), min=0.0)
        if not r[0] < r[1]:
            raise t.error("omega_range", "must be [low, high] with low < high [rad/s]", r.tolist())
        kw["omega_range"] = (float(r[0]), float(r[1]))
    return SeaSpec(**kw)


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
        integrator = t.str("integrator", "linear", choices=INTEGRATORS)
        interp = t.str("interpolation", "dephased", choices=METHODS)
        config = _configuration(t, case)
        t.finish()
        out.append(SimulationSpec(name=name, sea=sea, duration=duration, dt=dt, ramp=ramp,
                                  integrator=integrator, configuration=config,
                                  interpolation=interp))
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
    if spec.regular_duration <= spec.ramp + spec.cycles * float(periods.max()):
        raise t.error("regular_duration", "must exceed ramp + cycles x the longest period",
                      spec.regular_duration)
    if spec.irregular is not None and spec.irregular_duration <= spec.ramp + spec.settle + 600:
        raise t.error("irregular_duration", "must exceed ramp + settle by at least 600 s",
                      spec.irregular_duration)
    t.finish()
    return spec
