"""What a database covers and whether a case's seas fit it: headings, the frequency band (to
:data:`BAND_LIMIT` of a sea's variance) and the time step's Nyquist limit; the checks of the
``[[simulations]]`` and ``[check]`` tables (:mod:`simcat.timedomain.case`, which re-exports
every public name here) against the database.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..case import Case
from ..conventions import heading_to_deg, heading_to_rad
from ..errors import CaseError
from ..waves.headings import HeadingError, check_heading_table, heading_weights
from .drift import qtf_heading_weights

if TYPE_CHECKING:
    from .case import CheckSpec, SeaSpec, SimulationSpec

BAND_LIMIT = 0.01
"""Largest fraction of a sea's variance that may lie outside the database's frequency band.

Outside its band the database's excitation is zero (:func:`simcat.waves.interpolate_transfer`):
a component there moves nothing, and a sea whose energy lies above the band gives motions of
exactly 0. Beyond 1 % (Hs 0.5 % low) the sea is an error unless its table says
``allow_outside_band = true`` (then a warning states the loss)."""



def check_step(sea: SeaSpec, dt: float, *, file: str, key: str) -> None:
    """Refuse a regular wave the time step cannot resolve: a period below 2 dt (above the
    Nyquist frequency pi/dt the step aliases the wave onto a slower one).

    Raises
    ------
    CaseError
        Naming ``key.dt``, dt and the period.
    """
    if sea.kind == "regular" and sea.period < 2 * dt * (1 - 1e-12):
        raise CaseError(file, f"{key}.dt", f"is above half the regular wave's period {sea.period:g} s "
                        f"(its Nyquist limit, omega = {2 * np.pi / sea.period:.3g} rad/s above "
                        f"pi/dt = {np.pi / dt:.3g} rad/s): the step aliases the wave onto a slower "
                        f"one; take dt <= {sea.period / 2:g} s (some 20 steps a period for an "
                        "accurate response)", dt)



# -- what the database covers --------------------------------------------------------------------
@dataclass(frozen=True)
class Coverage:
    """The frequencies and headings a database holds: what the time domain can drive.

    Attributes
    ----------
    omega : ndarray
        [rad/s].
    heading : ndarray
        [rad].
    source : str
        Where they come from, for messages (``"[hydrodynamics]"`` or the imported file).
    qtf_heading : ndarray or None
        [rad]: the headings of the database's difference-frequency QTF, when it has one.
    """

    omega: np.ndarray
    heading: np.ndarray
    source: str = "[hydrodynamics]"
    qtf_heading: np.ndarray | None = None

    @classmethod
    def of_case(cls, case: Case) -> Coverage:
        """The BEM's frequencies and headings as the case's ``[hydrodynamics]`` gives them."""
        spec = case.hydrodynamics
        return cls(omega=np.asarray(spec.omega, dtype=float),
                   heading=np.atleast_1d(heading_to_rad(np.asarray(spec.heading, dtype=float))))

    @classmethod
    def of_database(cls, db: Any, *, source: str) -> Coverage:
        """A database's frequencies [rad/s] and headings [rad]."""
        qtf = getattr(db, "qtf_heading", None)
        return cls(omega=np.asarray(db.omega, dtype=float),
                   heading=np.atleast_1d(np.asarray(db.heading, dtype=float)), source=source,
                   qtf_heading=None if qtf is None else np.atleast_1d(np.asarray(qtf, dtype=float)))

    @property
    def band(self) -> tuple[float, float]:
        """(lowest, highest) frequency [rad/s]."""
        return float(np.min(self.omega)), float(np.max(self.omega))

    def describe_headings(self) -> str:
        """The headings in degrees, for messages."""
        return "[" + ", ".join(f"{h:g}" for h in heading_to_deg(self.heading)) + "] deg"


def check_database_headings(cover: Coverage, *, file: str) -> None:
    """Refuse a database (or its QTF) whose headings give a direction twice (0 and 360 deg, a
    repeat): the time domain could not interpolate between the copies.

    Raises
    ------
    CaseError
        Naming ``file``, ``hydrodynamics.source`` (an imported database) or
        ``hydrodynamics.headings``, and the repeated heading [deg].
    """
    try:
        check_heading_table(cover.heading)
        if cover.qtf_heading is not None:
            try:
                check_heading_table(cover.qtf_heading)
            except HeadingError as exc:
                raise HeadingError(f"its QTF: {exc.reason}", exc.heading, target=False) from None
    except HeadingError as exc:
        imported = cover.source != "[hydrodynamics]"
        raise CaseError(file, "hydrodynamics.source" if imported else "hydrodynamics.headings",
                        f"the database's headings ({cover.source}): {exc.reason}; simcat cannot "
                        "interpolate between two copies of a direction: "
                        + ("remove the copy from the imported files" if imported
                           else "give each direction once"), exc.heading) from None


def _check_headings(headings_deg: np.ndarray, cover: Coverage, *, file: str, key: str) -> None:
    check_database_headings(cover, file=file)
    try:
        heading_weights(cover.heading, heading_to_rad(np.asarray(headings_deg, dtype=float)))
    except HeadingError as exc:
        raise CaseError(file, key, f"heading {exc.heading:g} deg is outside the database's headings "
                        f"{cover.describe_headings()} ({cover.source}) that simcat interpolates "
                        f"between: {exc.reason}; add it (or headings around it) to [hydrodynamics] "
                        "headings (a BEM case) or choose one the database can give",
                        exc.heading) from None


def _check_qtf_headings(sea: SeaSpec, cover: Coverage, *, file: str, key: str) -> None:
    """A ``drift_force = "qtf"`` run: the imported QTF must hold the sea's headings."""
    if cover.qtf_heading is None:
        return
    heads, name = ((sea.spreading_headings, "spreading_headings") if sea.spreading_headings is not None
                   else (np.array([sea.heading]), "heading"))
    try:
        qtf_heading_weights(cover.qtf_heading, heads)
    except HeadingError as exc:
        raise CaseError(file, f"{key}.{name}", f"drift_force = 'qtf': {exc.reason} "
                        f"({cover.source})", exc.heading) from None


def _band_key(sea: SeaSpec) -> tuple[str, Any]:
    """The key (and its value) that puts a sea's energy where it is."""
    if sea.omega_range is not None:
        return "omega_range", list(sea.omega_range)
    if sea.kind in ("jonswap", "pierson_moskowitz"):
        return "tp", sea.tp
    if sea.kind == "regular":
        return "period", sea.period
    if sea.kind == "spectrum_table" and sea.spectrum_omega is not None:
        return "spectrum_omega", [float(sea.spectrum_omega[0]), float(sea.spectrum_omega[-1])]
    return "file", sea.record_file


def sea_coverage(sea: SeaSpec, cover: Coverage, *, duration: float, dt: float, file: str,
                 key: str, dt_key: str | None = None) -> str | None:
    """Check that a database covers a sea's headings and (to :data:`BAND_LIMIT`) its energy.

    Parameters
    ----------
    sea : SeaSpec
    cover : Coverage
    duration, dt : float
        Of the run [s]: the sea's components are those it will use.
    file, key : str
        The case file and the dotted key of the sea's table (``"simulations[0]"``).
    dt_key : str, optional
        The dotted key of the run's time step (default ``key.dt``).

    Returns
    -------
    str or None
        A warning stating the loss, for a sea with ``allow_outside_band`` that loses more
        than :data:`BAND_LIMIT` of its variance.

    Raises
    ------
    CaseError
        A heading the database cannot reach, or a loss above :data:`BAND_LIMIT` not allowed.
    """
    if sea.spreading_headings is not None:
        _check_headings(heading_to_deg(sea.spreading_headings), cover, file=file,
                        key=f"{key}.spreading_headings")
    else:
        _check_headings(np.array([heading_to_deg(sea.heading)]), cover, file=file,
                        key=f"{key}.heading")
    check_step(sea, dt, file=file, key=key)
    lo, hi = cover.band
    try:
        waves = sea.components(duration=duration, dt=dt)
    except ValueError as exc:
        raise CaseError(file, key, f"gives no wave components: {exc}") from None
    kept = waves.variance - float(np.sum(np.abs(waves.amplitude[:, waves.omega == 0]) ** 2))
    nyquist, omega_cut = sea.variance_above_nyquist(duration=duration, dt=dt, fraction=BAND_LIMIT)
    below, above = waves.variance_outside(lo, hi)
    above -= waves.variance_outside(lo, max(hi, np.pi / dt))[1]     # above pi/dt: counted there
    recorded = sea.kind in ("regular", "elevation_record")         # its nyquist part is in waves
    total = kept + (0.0 if recorded else nyquist)
    fraction = (below + above + nyquist) / total if total > 0 else 0.0
    if fraction <= BAND_LIMIT:
        return None
    return _band_loss(sea, cover, key=key, file=file, dt=dt, parts=(below, above, nyquist),
                      total=total, omega_cut=omega_cut, dt_key=dt_key or f"{key}.dt")


def _band_loss(sea: SeaSpec, cover: Coverage, *, key: str, file: str, dt: float,
               parts: tuple[float, float, float], total: float, omega_cut: float,
               dt_key: str) -> str:
    """The message of a loss above :data:`BAND_LIMIT`: a warning (returned) when the sea allows
    it, else the error (raised), naming the key that puts most of the loss where it is."""
    below, above, nyquist = parts
    lo, hi = cover.band
    pb, pa, pn = (100 * v / total for v in parts)
    told = []
    if below + above > 0 or nyquist == 0:
        told.append(f"{pb + pa:.1f} % ({pb:.1f} % below, {pa:.1f} % above) lies outside the "
                    f"database's frequency band {lo:.3g}-{hi:.3g} rad/s ({cover.source}), where "
                    "the bodies get no wave force")
    if nyquist > 0:
        told.append(f"{pn:.1f} % lies above the Nyquist frequency pi/dt = {np.pi / dt:.3g} rad/s "
                    f"of the time step dt = {dt:g} s, which the run's record cannot hold")
    loss = (f"{pb + pa + pn:.1f} % of the sea's variance ({sum(parts):.3g} of {total:.3g} m^2) "
            "is lost: " + "; ".join(told))
    if sea.allow_outside_band:
        return f"{file}: {key}: {loss} (allow_outside_band = true: accepted)"
    if nyquist >= below + above:
        raise CaseError(file, dt_key, f"{loss}; take dt < {np.pi / omega_cut:.3g} s (the step "
                        f"that keeps all but {100 * BAND_LIMIT:g} %), keep the sea below pi/dt with "
                        "omega_range, or set allow_outside_band = true to accept the loss", dt)
    name, value = _band_key(sea)
    raise CaseError(file, f"{key}.{name}", f"{loss}; widen [hydrodynamics] omega, keep the sea "
                    "inside the band with omega_range, or set allow_outside_band = true to accept "
                    f"the loss (limit {100 * BAND_LIMIT:g} %)", value)


def simulation_coverage(spec: SimulationSpec, index: int, cover: Coverage, *, file: str) -> list[str]:
    """:func:`sea_coverage` of ``[[simulations]]`` entry ``index``; returns its warnings."""
    key = f"simulations[{index}]"
    text = sea_coverage(spec.sea, cover, duration=spec.duration, dt=spec.dt, file=file, key=key)
    if spec.drift_force == "qtf":
        _check_qtf_headings(spec.sea, cover, file=file, key=key)
    return [text] if text else []


def check_coverage(spec: CheckSpec, cover: Coverage, *, file: str) -> list[str]:
    """The ``[check]`` table against a database: its heading, its regular periods (inside the
    band: each is moved to the nearest BEM frequency, which outside it would be the band's
    edge) and its irregular sea (:func:`sea_coverage`); returns the warnings."""
    _check_headings(np.array([heading_to_deg(spec.heading)]), cover, file=file, key="check.heading")
    lo, hi = cover.band
    for period in np.asarray(spec.periods, dtype=float):
        w = 2 * np.pi / period
        if not lo * (1 - 1e-9) <= w <= hi * (1 + 1e-9):
            raise CaseError(file, "check.periods", f"the period {period:g} s (omega = {w:.3g} rad/s) "
                            f"lies outside the database's frequency band {lo:.3g}-{hi:.3g} rad/s "
                            f"({cover.source}) and would be moved to its edge; give periods from "
                            f"{2 * np.pi / hi:.3g} to {2 * np.pi / lo:.3g} s", float(period))
    if spec.irregular is None:
        return []
    text = sea_coverage(spec.irregular, cover, duration=spec.irregular_duration, dt=spec.dt,
                        file=file, key="check.irregular", dt_key="check.dt")
    return [text] if text else []
