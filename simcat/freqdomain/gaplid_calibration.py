"""The gap lid's eps for a target damping ratio of a named gap mode.

A gap mode is named as in the gap-resonance analysis (:func:`simcat.freqdomain.gap.gap_resonance_table`,
docs/freqdomain.md): ``"piston"`` (n = 0), the gap's lowest mode, or ``"sloshing n"``
(n >= 1), the n-th sloshing mode across the gap, whose wavelength lambda puts the gap's width
d (the lid rectangle's shorter side) near d/lambda = n/2: its band is d/lambda in
[n/2 - 1/4, n/2 + 1/4). On the calibration sweep's database of the smallest eps,
:func:`find_gap_mode` finds the resonance peaks of the incident + diffracted elevation (hulls
held fixed) at each probe on the gap, in the heading most nearly across the gap (beam sea for
hulls side by side along x, within 30 deg), and takes for the named mode:

- the piston: the lowest-frequency peak (wherever it lies: on wide gaps it falls in sloshing
  1's band; the longitudinal modes of a narrow gap lie above it);
- sloshing n: the largest peak of its band that is not the piston (as the gap-resonance table
  takes the largest peak of a band);

at the probe where that peak is largest (the mode's antinode). Its damping ratio is fitted at
each eps of the sweep (:func:`mode_damping`, over +-15 % of its frequency or half the distance
to the next peak of that curve, whichever is less) and :func:`epsilon_for_damping` draws
the line zeta = zeta_0 + s eps through the pairs.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

from ..case_hydro import mode_label, parse_gap_mode
from ..conventions import omega_from_wavenumber
from ..hydro.database import HydroDB

log = logging.getLogger(__name__)

MIN_FIT_FREQUENCIES = 6
"""Grid frequencies needed within the fitted window of a mode (:func:`mode_damping`)."""

PEAK_PROMINENCE = 0.05
"""A resonance counts when its peak's prominence exceeds this fraction of the largest |eta|
of its curve within the mode's band (the damping peaks' rule of :func:`simcat.freqdomain.gap.damping_peaks`)."""


class GapModeError(ValueError):
    """The named gap mode cannot be calibrated on: ``key`` is the ``[mesh] gap_lid`` key at fault
    (``mode`` or ``mode_frequency``)."""

    def __init__(self, message: str, key: str) -> None:
        super().__init__(message)
        self.key = key


@dataclass(frozen=True)
class GapModeChoice:
    """Where a named gap mode is measured: its frequency, heading and probe.

    Attributes
    ----------
    mode : int
        0 piston, n sloshing n.
    omega : float
        The peak's grid frequency [rad/s] (the fit's centre).
    heading : int
        Index of the heading.
    probe : int
        Index of the probe.
    band : (float, float)
        The mode's band in omega [rad/s] (d/lambda in [n/2 - 1/4, n/2 + 1/4)).
    window : float
        Half-width of the fit's band, a fraction of ``omega``.
    """

    mode: int
    omega: float
    heading: int
    probe: int
    band: tuple[float, float]
    window: float


def mode_band(n: int, width: float, depth: float, g: float) -> tuple[float, float]:
    """The band [rad/s] of sloshing mode ``n`` >= 1 across a gap of ``width`` d [m]: d/lambda in
    [n/2 - 1/4, n/2 + 1/4), in water of ``depth`` [m], gravity ``g``; the piston's (n = 0) is
    the whole axis (it is the lowest resonance wherever it lies)."""
    if n == 0:
        return (0.0, float("inf"))
    w = omega_from_wavenumber(2 * np.pi * np.array([n / 2 - 0.25, n / 2 + 0.25]) / width, depth, g)
    return (float(w[0]), float(w[1]))


def _on_gap(positions: np.ndarray, gap: tuple[float, float, float, float]) -> np.ndarray:
    x0, x1, y0, y1 = gap
    tol = 1e-6 * max(1.0, float(np.abs(np.asarray(gap)).max()))
    x, y = positions[:, 0], positions[:, 1]
    return np.flatnonzero((x >= x0 - tol) & (x <= x1 + tol) & (y >= y0 - tol) & (y <= y1 + tol))


def gap_peaks(omega: np.ndarray, eta: np.ndarray, probes: np.ndarray) -> list[tuple[float, float, int, int]]:
    """The resonance peaks (omega [rad/s], |eta|, heading, probe) of |eta| (nb, nw, n_probe) at
    the ``probes`` in every heading: interior maxima of prominence at least
    :data:`PEAK_PROMINENCE` of the curve's largest value."""
    out = []
    for kb in range(eta.shape[0]):
        for kp in probes:
            curve = eta[kb, :, kp]
            top = curve.max(initial=0.0)
            if top > 0:
                idx, _ = find_peaks(curve, prominence=PEAK_PROMINENCE * top)
                out += [(float(omega[k]), float(curve[k]), kb, int(kp)) for k in idx]
    return out


def across_heading(heading: np.ndarray, gap: tuple[float, float, float, float]) -> int:
    """Index of the heading [rad] most nearly across the gap (perpendicular to its longer side:
    beam sea for hulls side by side along x), where its modes are excited.

    Raises
    ------
    GapModeError
        When none lies within 30 deg of it (key ``damping_ratio``).
    """
    across = np.pi / 2 if (gap[1] - gap[0]) >= (gap[3] - gap[2]) else 0.0
    h = np.asarray(heading, dtype=float)
    off = np.minimum(np.abs(np.angle(np.exp(1j * (h - across)))), np.abs(np.angle(np.exp(1j * (h - across + np.pi)))))
    kb = int(np.argmin(off))
    if off[kb] > np.deg2rad(30.0):
        raise GapModeError(f"no heading within 30 deg of {np.rad2deg(across):g} deg (across the gap), where "
                           "its modes are excited: add one to hydrodynamics.headings", "damping_ratio")
    return kb


def find_gap_mode(omega: np.ndarray, heading: np.ndarray, elevation: np.ndarray, positions: np.ndarray,
                  gap: tuple[float, float, float, float], mode: int, *, depth: float, g: float,
                  near: float | None = None, window: float = 0.15) -> GapModeChoice:
    """Where to measure gap mode ``mode`` (module docstring).

    Parameters
    ----------
    omega : ndarray (nw,)
        [rad/s].
    heading : ndarray (nb,)
        [rad]; the one most nearly across the gap is used (:func:`across_heading`).
    elevation : ndarray (nb, nw, n_probe) complex
        Incident + diffracted elevation, hulls fixed [m/m].
    positions : ndarray (n_probe, 2 or 3)
        Probe positions [m].
    gap : (x0, x1, y0, y1)
        The lid rectangle [m]; its shorter side is the gap's width.
    mode : int
        0 piston, n sloshing n.
    depth, g : float
        [m] (inf: deep), [m/s^2].
    near : float, optional
        The mode's frequency [rad/s] (``mode_frequency``): the fit is centred there (a sloshing
        mode's must lie in its band), at the probe of the largest |eta| within ``window`` of it.
    window : float
        Half-width of the fitted band, a fraction of the mode's frequency; narrowed to half the
        distance to the neighbouring peak of the same curve, so that the fit sees one mode.

    Raises
    ------
    GapModeError
        No probe on the gap; ``near`` outside the mode's band; no resonance of the mode on the
        grid; fewer than :data:`MIN_FIT_FREQUENCIES` frequencies within the window of it.
    """
    omega = np.asarray(omega, dtype=float)
    label = mode_label(mode)
    width = min(gap[1] - gap[0], gap[3] - gap[2])
    band = mode_band(mode, width, depth, g)
    inside = _on_gap(np.asarray(positions, dtype=float), gap)
    kb = across_heading(heading, gap)
    eta = np.abs(np.asarray(elevation))[kb:kb + 1]
    where = ("the piston mode (the gap's lowest resonance)" if mode == 0 else
             f"the {label} mode's band, d/lambda in [{mode / 2 - 0.25:g}, {mode / 2 + 0.25:g}) for the "
             f"gap's width d = {width:.4g} m: omega {band[0]:.4g}-{band[1]:.4g} rad/s")
    if not len(inside):
        raise GapModeError("no wave probe lies on the gap (the default probes along its centreline "
                           "do; [[wave_probes]] replace them)", "mode")
    peaks = gap_peaks(omega, eta, inside)
    if near is not None:
        if not band[0] <= near < band[1]:
            raise GapModeError(f"lies outside {where}", "mode_frequency")
        sel = np.abs(omega - near) <= window * near
        if not sel.any():
            raise GapModeError(f"no frequency of the grid within {window:.0%} of it", "mode_frequency")
        w_fit, kp, fraction = float(near), int(inside[np.argmax(eta[0][sel][:, inside].max(axis=0))]), window
    else:
        w_low = min((c[0] for c in peaks), default=np.inf)
        near_low = [c for c in peaks if abs(c[0] - w_low) <= 0.5 * window * w_low]
        # the piston: the lowest peak, where it stands highest; sloshing n: the largest peak of
        # its band that is not the piston
        cands = near_low if mode == 0 else [c for c in peaks if band[0] <= c[0] < band[1] and c not in near_low]
        if not cands:
            raise GapModeError(f"no resonance of the gap's elevation (hulls fixed) at the probes on the gap "
                               f"for {where}, on the frequency grid {omega.min():.4g}-{omega.max():.4g} "
                               "rad/s: the grid does not reach or resolve the mode (extend or refine "
                               "hydrodynamics.omega there, or name another mode)", "mode")
        w_fit, _, _, kp = max(cands, key=lambda c: c[1])
        others = [abs(c[0] - w_fit) for c in peaks if c[3] == kp and c[0] != w_fit]
        fraction = min([window] + [0.5 * d / w_fit for d in others])
    count = int(np.sum(np.abs(omega - w_fit) <= fraction * w_fit))
    if count < MIN_FIT_FREQUENCIES:
        raise GapModeError(f"the frequency grid has {count} frequencies within {fraction:.0%} of the {label} "
                           f"mode at {w_fit:.4g} rad/s (±{window:.0%}, or half the distance to the next "
                           f"peak), {MIN_FIT_FREQUENCIES} needed to fit its damping: refine "
                           "hydrodynamics.omega there", "mode")
    return GapModeChoice(mode=mode, omega=float(w_fit), heading=kb, probe=int(kp), band=band, window=fraction)


@dataclass(frozen=True)
class ModeDamping:
    """One resonance identified in a transfer function: natural frequency and damping ratio.

    Attributes
    ----------
    omega_n : float
        Undamped natural frequency [rad/s] of the fitted single-mode model.
    zeta : float
        Damping ratio [-] (fraction of critical).
    peak : float
        |H| at the largest grid value within the window [units of the response].
    rms_misfit : float
        RMS of the fit's residual relative to ``peak`` [-].
    """

    omega_n: float
    zeta: float
    peak: float
    rms_misfit: float


def mode_damping(omega: np.ndarray, response: np.ndarray, *, near: float, window: float = 0.15) -> ModeDamping:
    """The damping ratio of the resonance of a complex transfer function nearest ``near``.

    Fits H(omega) = r / (omega_n^2 - omega^2 - 2 i zeta omega_n omega) + c0 + c1 omega (time
    convention exp(-i omega t); r, c0, c1 complex) by least squares over the grid points within
    ``near`` (1 +- ``window``), starting from the largest |H| there; a fit rather than the
    half-power width, so that a peak a few grid steps wide is measured.

    Parameters
    ----------
    omega : ndarray (nw,)
        [rad/s].
    response : ndarray (nw,) complex
        E.g. the gap's elevation per unit wave amplitude (``hydro/diffraction_elevation``).
    near : float
        [rad/s], roughly where the mode is.
    window : float
        Half-width of the fitted band, a fraction of ``near``.
    """
    from scipy.optimize import least_squares

    omega = np.asarray(omega, dtype=float)
    h = np.asarray(response, dtype=complex)
    inside = np.abs(omega - near) <= window * near
    if inside.sum() < 6:
        raise ValueError(f"only {int(inside.sum())} frequencies within {window:.0%} of {near} rad/s: "
                         "too few to fit a resonance")
    w, hw = omega[inside], h[inside]
    k = int(np.argmax(np.abs(hw)))
    w0 = float(w[k])

    def model(p: np.ndarray) -> np.ndarray:
        wn, z = p[0], p[1]
        r, c0, c1 = p[2] + 1j * p[3], p[4] + 1j * p[5], p[6] + 1j * p[7]
        return r / (wn**2 - w**2 - 2j * z * wn * w) + c0 + c1 * w

    def residual(p: np.ndarray) -> np.ndarray:
        d = model(p) - hw
        return np.concatenate([d.real, d.imag])

    fits = []
    for z0 in (0.005, 0.02, 0.08):
        r0 = hw[k] * (-2j * z0 * w0**2)
        p0 = np.array([w0, z0, r0.real, r0.imag, 0, 0, 0, 0], dtype=float)
        fits.append(least_squares(residual, p0, bounds=([0.5 * w0, 1e-5] + [-np.inf] * 6,
                                                        [1.5 * w0, 1.0] + [np.inf] * 6)))
    best = min(fits, key=lambda f: f.cost)       # the first of equal costs, as before
    peak = float(np.abs(hw).max())
    misfit = float(np.sqrt(np.mean(np.abs(model(best.x) - hw) ** 2)) / peak)
    return ModeDamping(omega_n=float(best.x[0]), zeta=float(best.x[1]), peak=peak, rms_misfit=misfit)


def epsilon_for_damping(epsilon: np.ndarray, zeta: np.ndarray, target: float) -> float:
    """The lid's eps that gives a gap mode the damping ratio ``target``, from measured pairs
    (eps, zeta) (e.g. of :func:`mode_damping` on an eps sweep): the least-squares line
    zeta = zeta_0 + s eps through them, solved for ``target`` (zeta grows about linearly with
    eps for small eps; docs/freqdomain.md gives the twin barges' slope).

    Raises
    ------
    ValueError
        When the target lies below the damping without the lid (no eps >= 0 gives it) or the
        pairs do not rise with eps.
    """
    eps, z = np.asarray(epsilon, dtype=float), np.asarray(zeta, dtype=float)
    slope, zeta0 = np.polyfit(eps, z, 1)
    if not slope > 0:
        raise ValueError("the damping ratios do not grow with eps: no calibration from them")
    if target < zeta0:
        raise ValueError(f"target damping ratio {target:g} is below the mode's own radiation damping "
                         f"{zeta0:.4g} without a lid: no eps >= 0 gives it")
    return float((target - zeta0) / slope)



@dataclass(frozen=True)
class LidCalibration:
    """The eps chosen for a target damping ratio of a named gap mode, and what it came from.

    Attributes
    ----------
    epsilon : float
        The chosen eps [-].
    target : float
        The damping ratio asked for [-].
    epsilons, zetas : tuple of float
        The calibration sweep's eps and the mode's measured damping ratio at each.
    omega_n : tuple of float
        The mode's natural frequency at each eps [rad/s].
    probe : str
        The probe whose elevation was fitted (where the mode's peak is largest).
    heading : float
        The heading used [rad] (where the mode's peak is largest).
    mode : str
        The mode calibrated on (``"piston"``, ``"sloshing n"``).
    """

    epsilon: float
    target: float
    epsilons: tuple[float, ...]
    zetas: tuple[float, ...]
    omega_n: tuple[float, ...]
    probe: str
    heading: float
    mode: str = "piston"


def calibrate_epsilon(dbs: list[HydroDB], gap: tuple[float, float, float, float], target: float, *,
                      mode: str = "piston", near: float | None = None, window: float = 0.15) -> LidCalibration:
    """The lid's eps for a target damping ratio of the named gap mode (module docstring).

    On each database of a calibration sweep (the same configuration at several eps, with
    probes), the mode's damping ratio is fitted (:func:`mode_damping`, +-``window`` of its
    frequency) to the incident + diffracted elevation (bodies held fixed,
    ``diffraction_elevation``) at the heading and probe :func:`find_gap_mode` chooses on the
    database of the smallest eps, and :func:`epsilon_for_damping` draws the line
    zeta = zeta_0 + s eps through them.

    Parameters
    ----------
    dbs : list of HydroDB
        The sweep (>= 2 eps), each with ``gap_lid_epsilon`` and probes.
    gap : (x0, x1, y0, y1)
        The lid rectangle of the gap [m].
    target : float
        Damping ratio [-].
    mode : str
        ``"piston"`` (default) or ``"sloshing n"``.
    near : float, optional
        The mode's frequency [rad/s]; default found from the elevation (:func:`find_gap_mode`).
    window : float
        Half-width of the fitted band, a fraction of the mode's frequency.

    Raises
    ------
    GapModeError
        When the mode cannot be found or fitted on the grid (see :func:`find_gap_mode`).
    ValueError
        No probes, or a target the sweep cannot reach (see :func:`epsilon_for_damping`).
    """
    n = parse_gap_mode(mode)
    if any(d.gap_lid_epsilon is None for d in dbs):
        raise ValueError("a calibration database has no gap lid (gap_lid_epsilon is None)")
    eps_of = {id(d): float(d.gap_lid_epsilon or 0.0) for d in dbs}
    dbs = sorted(dbs, key=lambda d: eps_of[id(d)])
    elevations = [d.diffraction_elevation for d in dbs]
    db0 = dbs[0]
    if db0.probe_positions is None or any(e is None for e in elevations):
        raise ValueError("the calibration databases have no wave probes")
    choice = find_gap_mode(db0.omega, db0.heading, np.asarray(elevations[0]), np.asarray(db0.probe_positions),
                           gap, n, depth=float(db0.water_depth), g=float(db0.g), near=near, window=window)
    kb, kp = choice.heading, choice.probe
    modes = [mode_damping(d.omega, np.asarray(e)[kb, :, kp], near=choice.omega, window=choice.window)
             for d, e in zip(dbs, elevations, strict=True)]
    eps = [eps_of[id(d)] for d in dbs]
    zetas = [m.zeta for m in modes]
    chosen = epsilon_for_damping(np.array(eps), np.array(zetas), target)
    return LidCalibration(epsilon=chosen, target=float(target), epsilons=tuple(eps),
                          zetas=tuple(zetas), omega_n=tuple(m.omega_n for m in modes),
                          probe=db0.probe_names[kp], heading=float(db0.heading[kb]), mode=mode_label(n))
