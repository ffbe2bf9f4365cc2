"""The sea and the BEM set-up of a case: ``[environment]``, ``[mesh]`` (with its gap lid),
``[[wave_probes]]`` and ``[hydrodynamics]`` (frequencies and headings), and their readers for
:func:`simcat.case.read_foundation`. Every name is also importable from :mod:`simcat.case`.
"""

from __future__ import annotations

import logging
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .casefile import Table, check_array, check_float
from .conventions import GRAVITY, RHO_SEAWATER, repeated_direction

log = logging.getLogger("simcat.case")   # the case reader's messages keep their logger name


@dataclass(frozen=True)
class Environment:
    """Sea and gravity.

    Attributes
    ----------
    water_depth : float
        Water depth [m]; ``inf`` for deep water.
    rho : float
        Water density [kg/m^3].
    g : float
        Acceleration of gravity [m/s^2].
    allow_nonphysical : bool
        Accept a rho or g that no sea on Earth has (a scaled or non-dimensional model;
        :mod:`simcat.hydro.sanity_physics`).
    """

    water_depth: float = np.inf
    rho: float = RHO_SEAWATER
    g: float = GRAVITY
    allow_nonphysical: bool = False


@dataclass(frozen=True)
class GapLidSpec:
    """``[mesh] gap_lid``: a dissipative lid on the free surface of the gap(s) between hulls
    (:mod:`simcat.hydro.gaplid`).

    Attributes
    ----------
    epsilon : tuple of float
        The lid's damping factor(s) eps >= 0 (phi_z = nu (1 + i eps) phi on the lid); several
        values are a sweep: one database per value, solved together.
    taper : float
        Fraction of the gap's length, at each end, over which eps falls to 0 (half cosine);
        0: eps uniform.
    extent : tuple of (x0, x1, y0, y1)
        Explicit lid rectangles [m], global frame; empty: the clear gaps between facing hull
        sides over their common length, found from the hulls of each configuration.
    panel_size : float or None
        The lid's panel size [m]; default ``[mesh] panel_size``.
    damping_ratio : float or None
        A target damping ratio of the gap mode ``mode``: each configuration with a gap is
        solved at the eps that gives it, found from ``epsilon`` taken as the calibration sweep
        (:meth:`simcat.app.pipeline.Pipeline.database`).
    mode : str
        The mode ``damping_ratio`` is for: ``"piston"`` (default) or ``"sloshing n"``
        (:mod:`simcat.freqdomain.gaplid_calibration`).
    mode_frequency : float or None
        The mode's frequency [rad/s] (default: found from the gap's elevation without the lid).
    """

    epsilon: tuple[float, ...]
    taper: float = 0.0
    extent: tuple[tuple[float, float, float, float], ...] = ()
    panel_size: float | None = None
    damping_ratio: float | None = None
    mode_frequency: float | None = None
    mode: str = "piston"


@dataclass(frozen=True)
class WaveProbe:
    """A ``[[wave_probes]]`` entry: a point of the still free surface [m], global frame.

    ``relative_body`` and ``relative_point`` (``relative_to = {body, point}``): the elevation
    is also given relative to the vertical motion of that point of that body (a body or a hull
    of a rigid group; the point [m] in the global frame at rest), for the air gap."""

    name: str
    x: float
    y: float
    relative_body: str | None = None
    relative_point: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class MeshSpec:
    """Meshing options: ``panel_size`` [m], ``lid`` (irregular-frequency lid),
    ``lid_z`` [m] (its elevation, <= 0; default ``None``: 10% of each hull's draft below the
    waterline, which kept the Haskind relation better than a lid at z = 0 in simcat's tests),
    ``symmetry`` (use the geometry's planes of symmetry), ``gap_lid`` (a damping lid on the
    gaps' free surface, :class:`GapLidSpec`, or None), ``error_estimate`` (also solve on the
    mesh of panel size / sqrt(2) and store the discretisation error of each coefficient,
    :mod:`simcat.app.bem_error`; it leaves the database itself unchanged), ``grading``
    (``"uniform"`` or ``"cosine"``: the panel nodes of every box and cylinder side at
    (1 - cos(pi k / n)) / 2 of the side, fine at bilges, corners and waterline; the same panel
    counts, :func:`simcat.hydro.meshing.spacing`)."""

    panel_size: float = 2.0
    lid: bool = False
    lid_z: float | None = None
    symmetry: bool = True
    gap_lid: GapLidSpec | None = None
    error_estimate: bool = False
    grading: str = "uniform"


GRADINGS = ("uniform", "cosine")
"""The values of ``[mesh] grading``."""


@dataclass(frozen=True)
class HydroSpec:
    """BEM frequencies and headings.

    Attributes
    ----------
    omega : ndarray
        Angular frequencies [rad/s], sorted, > 0.
    heading : ndarray
        Wave headings [deg] as the case gives them.
    infinite_frequency : bool
        Solve at omega = inf for the infinite-frequency added mass.
    mean_drift : bool
        Also build the near-field mean drift operator and the Kochin functions from the same
        problems (:mod:`simcat.hydro.drift`).
    qtf_strip : float or None
        ``qtf = {strip = ...}``: also build the quadratic part of the difference-frequency QTF
        for the pairs 0 <= omega_i - omega_j <= strip [rad/s] (:mod:`simcat.hydro.qtf`); needs
        ``mean_drift = true``.
    source : Path or None
        An imported hydrodynamic database to use instead of running the BEM.
    source_format : str or None
    """

    omega: np.ndarray
    heading: np.ndarray
    infinite_frequency: bool = True
    mean_drift: bool = False
    qtf_strip: float | None = None
    source: Path | None = None
    source_format: str | None = None


def _read_environment(t: Table | None, file: str) -> Environment:
    if t is None:
        return Environment()
    depth = t.raw("water_depth", "infinite")
    if isinstance(depth, str):
        if depth != "infinite":
            raise t.error("water_depth", 'must be a depth in metres or "infinite"', depth)
        depth = np.inf
    else:
        depth = t.float("water_depth", positive=True)
    env = Environment(water_depth=depth, rho=t.float("rho", RHO_SEAWATER, positive=True),
                      g=t.float("g", GRAVITY, positive=True),
                      allow_nonphysical=t.bool("allow_nonphysical", False))
    t.finish()
    return env


def _read_mesh(t: Table | None, file: str) -> MeshSpec:
    if t is None:
        return MeshSpec()
    spec = MeshSpec(panel_size=t.float("panel_size", 2.0, positive=True),
                    lid=t.bool("lid", False), lid_z=t.float("lid_z", None, max=0.0),
                    symmetry=t.bool("symmetry", True), gap_lid=_read_gap_lid(t.table("gap_lid", None)),
                    error_estimate=t.bool("error_estimate", False),
                    grading=t.str("grading", "uniform", choices=GRADINGS))
    t.finish()
    if spec.gap_lid is not None and spec.lid:
        raise t.error("gap_lid", "cannot be combined with the irregular-frequency lid (lid = true) "
                      "yet: set lid = false")
    return spec


CALIBRATION_EPSILON = (0.0, 0.02, 0.05)
"""The calibration sweep of ``gap_lid = {damping_ratio = ...}`` without ``epsilon``."""
_REQUIRED = object()


def _read_gap_lid(t: Table | None) -> GapLidSpec | None:
    if t is None:
        return None
    target = t.float("damping_ratio", None, positive=True, max=0.5)
    raw = t.raw("epsilon", list(CALIBRATION_EPSILON) if target is not None else _REQUIRED)
    if raw is _REQUIRED:
        raw = t.raw("epsilon")
    values = raw if isinstance(raw, list) else [raw]
    if not values:
        raise t.error("epsilon", "must be a value >= 0 or a list of them", raw)
    eps = tuple(check_float(v, file=t.file, key=t.path("epsilon"), min=0.0, max=1.0) for v in values)
    if len(set(eps)) != len(eps):
        raise t.error("epsilon", "lists a value twice", raw)
    if target is not None and len(eps) < 2:
        raise t.error("epsilon", "with damping_ratio is the calibration sweep: give at least two "
                      "values (default [0.0, 0.02, 0.05])", raw)
    extent_raw = t.raw("extent", [])
    if not isinstance(extent_raw, list):
        raise t.error("extent", "must be a list of rectangles [x0, x1, y0, y1] [m]", extent_raw)
    extent: list[tuple[float, float, float, float]] = []
    for i, r in enumerate(extent_raw):
        a = check_array(r, file=t.file, key=f"{t.path('extent')}[{i}]", shape=(4,))
        if not (a[1] > a[0] and a[3] > a[2]):
            raise t.error(f"extent[{i}]", "must be [x0, x1, y0, y1] with x1 > x0 and y1 > y0", r)
        extent.append((float(a[0]), float(a[1]), float(a[2]), float(a[3])))
    spec = GapLidSpec(epsilon=eps, taper=t.float("taper", 0.0, min=0.0, max=0.5),
                      extent=tuple(extent), panel_size=t.float("panel_size", None, positive=True),
                      damping_ratio=target,
                      mode_frequency=t.float("mode_frequency", None, positive=True),
                      mode=_read_gap_mode(t, target))
    t.finish()
    return spec


def parse_gap_mode(text: str) -> int:
    """The index n of a named gap mode: ``"piston"`` -> 0, ``"sloshing n"`` -> n (n >= 1).

    Raises
    ------
    ValueError
        For any other text.
    """
    t = " ".join(str(text).lower().split())
    if t == "piston":
        return 0
    m = re.fullmatch(r"sloshing (\d+)", t)
    if m is None or int(m.group(1)) < 1:
        raise ValueError(f"{text!r} is not a gap mode: give \"piston\" or \"sloshing n\" (n = 1, 2, ...)")
    return int(m.group(1))


def mode_label(n: int) -> str:
    """``"piston"`` or ``"sloshing n"``."""
    return "piston" if n == 0 else f"sloshing {n}"


def _read_gap_mode(t: Table, target: float | None) -> str:
    """``mode`` of ``gap_lid``: "piston" or "sloshing n", canonical; only with a target."""
    if not t.has("mode"):
        return "piston"
    raw = t.raw("mode")
    if target is None:
        raise t.error("mode", "names the mode damping_ratio calibrates on: give damping_ratio too", raw)
    try:
        return mode_label(parse_gap_mode(raw))
    except ValueError:
        raise t.error("mode", 'must be "piston" or "sloshing n" (n = 1, 2, ...)', raw) from None


def _read_probes(tables: list[Table], bodies: list[str]) -> tuple[WaveProbe, ...]:
    out: list[WaveProbe] = []
    for i, t in enumerate(tables):
        pos = t.array("position", shape=(2,))
        name = t.str("name", f"probe{i + 1}")
        if name in [p.name for p in out]:
            raise t.error("name", "is used by another probe", name)
        body, point = None, None
        rel = t.table("relative_to", None)
        if rel is not None:
            body = rel.str("body", choices=bodies)
            x, y, z = (float(v) for v in rel.vector3("point"))
            point = (x, y, z)
            rel.finish()
        out.append(WaveProbe(name=name, x=float(pos[0]), y=float(pos[1]), relative_body=body,
                             relative_point=point))
        t.finish()
    return tuple(out)


def _read_frequencies(t: Table) -> np.ndarray:
    """The BEM frequencies [rad/s] of ``[hydrodynamics]``: the grid (``omega`` or ``periods``),
    then each ``refine`` range, which must lie within the grid's band (its smallest to its
    largest value, in the grid's own unit). A value the user's list repeats is an error;
    refinement points that coincide with others (to 12 decimals) are merged, and the log
    (level INFO, shown by the command line) says how many."""
    if t.has("omega") == t.has("periods"):
        raise t.error("omega", "give exactly one of omega [rad/s] or periods [s]")
    key = "omega" if t.has("omega") else "periods"
    unit = "rad/s" if key == "omega" else "s"
    value = t.raw(key)
    if isinstance(value, Mapping):
        sub = Table(value, file=t.file, key=t.path(key))
        start = sub.float("start", positive=True)
        stop = sub.float("stop", positive=True)
        num = sub.int("num", min=1)
        sub.finish()
        if num > 1 and start == stop:
            raise sub.error("stop", f"equals start with num = {num}: the grid would repeat one "
                            "value; give num = 1 or a stop beyond start", stop)
        values = np.linspace(start, stop, num)
    else:
        values = t.array(key, positive=True)
        if values.ndim != 1 or values.size == 0:
            raise t.error(key, "must be a non-empty list of numbers", value)
        repeated = _first_repeat(values)
        if repeated is not None:
            raise t.error(key, f"lists {repeated:g} {unit} twice; give each value once", repeated)
    lo, hi = float(values.min()), float(values.max())
    grid = values if key == "omega" else 2 * np.pi / values
    extras = []
    for r in t.tables("refine", []):
        start = r.float("from", positive=True)
        stop = r.float("to", positive=True)
        step = r.float("step", positive=True)
        r.finish()
        if stop <= start:
            raise r.error("to", f"must exceed from = {start}", stop)
        slack = 1e-9 * hi
        for name, v in (("from", start), ("to", stop)):
            if not lo - slack <= v <= hi + slack:
                raise r.error(name, f"lies outside the band {lo:g}-{hi:g} {unit} of "
                              f"{t.path(key)}; a refinement only adds points within the band: "
                              "move the range into it or widen the band", v)
        extra = np.arange(start, stop + 0.5 * step, step)  # in the grid's own unit, rad/s or s
        extra = extra[extra <= stop * (1 + 1e-9)]             # never beyond `to`
        extras.append(extra if key == "omega" else 2 * np.pi / extra)
    omega = np.concatenate([grid, *extras])
    merged = np.unique(np.round(omega, 12))
    if extras and merged.size < omega.size:
        log.info("%s: %s: %d refinement frequencies coincide with others of the grid and were "
                 "merged; %d BEM frequencies", t.file, t.path("refine"), omega.size - merged.size,
                 merged.size)
    return merged


def _first_repeat(values: np.ndarray) -> float | None:
    """The first value of ``values`` that an earlier one repeats (to 12 decimals), or None."""
    seen: set[float] = set()
    for v in np.round(values, 12):
        if float(v) in seen:
            return float(v)
        seen.add(float(v))
    return None


_BEM_ONLY_KEYS = ("qtf", "mean_drift", "omega", "headings", "infinite_frequency")
"""``[hydrodynamics]`` keys of simcat's BEM, refused beside ``source`` (in this order)."""


def _read_hydrodynamics(t: Table, folder: Path) -> HydroSpec:
    source = t.str("source", None)
    if source is not None:
        src = folder / source
        if not src.exists():
            raise t.error("source", "no such file or folder", str(src))
        spec = HydroSpec(omega=np.zeros(0), heading=np.zeros(0), source=src,
                         source_format=t.str("source_format", None))
        for key in _BEM_ONLY_KEYS:    # what simcat's BEM computes: the file holds what it holds
            if t.has(key):
                raise t.error(key, f"is an input of simcat's BEM, which hydrodynamics.source ({source!r}) "
                              "replaces: the imported database brings its own frequencies, headings, "
                              "mean drift (WAMIT .7/.8/.9) and QTF (.12d); drop the key or the source",
                              t.raw(key))
        t.finish()
        return spec
    omega = _read_frequencies(t)
    heading = t.array("headings", [0.0])
    heading = np.atleast_1d(heading)
    if heading.ndim != 1:
        raise t.error("headings", "must be a list of headings in degrees", heading.tolist())
    if heading.size == 0:
        raise t.error("headings", "must list at least one wave heading [deg] (or leave the key "
                      "out for 0 deg)", [])
    bad = heading[(heading < -360) | (heading > 360)]
    if bad.size:
        raise t.error("headings", "must lie in [-360, 360] deg", float(bad[0]))
    pair = repeated_direction(np.deg2rad(heading))
    if pair is not None:
        i, j = pair
        same = "is listed twice" if heading[i] == heading[j] else \
            f"is the direction of {heading[i]:g} deg (headings are taken modulo 360)"
        raise t.error("headings", f"heading {heading[j]:g} deg (entry {j}) {same}: give each "
                      "direction once (a repeated direction gives no new BEM problem and the time "
                      "domain could not interpolate between the two)", float(heading[j]))
    mean_drift = t.bool("mean_drift", False)
    spec = HydroSpec(omega=omega, heading=heading,
                     infinite_frequency=t.bool("infinite_frequency", True),
                     mean_drift=mean_drift, qtf_strip=_read_qtf(t, omega, mean_drift))
    t.finish()
    return spec


def _read_qtf(t: Table, omega: np.ndarray, mean_drift: bool) -> float | None:
    """``[hydrodynamics] qtf = {strip = ...}`` [rad/s], or None."""
    q = t.table("qtf", None)
    if q is None:
        return None
    strip = q.float("strip", positive=True)
    q.finish()
    if not mean_drift:
        raise t.error("qtf", "needs mean_drift = true (the QTF is built from the mean drift's panel "
                      "fields): set [hydrodynamics] mean_drift = true or drop qtf", {"strip": strip})
    steps = np.diff(np.sort(omega))
    least = 2 * float(steps.max()) if steps.size else 0.0
    if strip <= least:
        raise q.error("strip", f"must exceed two frequency steps of the grid ({least:g} rad/s): the "
                      "time domain sums the pairs up to the strip less two steps; widen the strip "
                      "or refine the frequencies", strip)
    return strip
