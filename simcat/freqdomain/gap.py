"""Gap resonance between two side-by-side hulls: identified from the damping, and predicted.

Identification (seed Ch. 3.2, Fig. 10, Tab. 3): the natural modes of the water in the gap show
as sharp peaks of the radiation damping of a hull: B66 (yaw-yaw), B22 (sway-sway), and the
couplings the interaction creates, B23 (sway-heave), B34 (heave-roll), B56 (pitch-yaw).
:func:`damping_peaks` finds them; plotted against the gap-to-wavelength ratio d/lambda
(lambda = 2 pi / k(omega) of the incident wave) the n-th transverse mode lies near d/lambda = n/2.

Predictions, for a clear gap of width d (= b) between hulls of draft h, overall breadth B
(both hulls and the gap) in water of depth H:

(a) seed Eq. 20 (Lewandowski's deep-water estimate): omega_n^2 = g n pi / d;
(b) the finite-depth dispersion relation with k_n = n pi / d: omega_n^2 = g k_n tanh(k_n H);
(c) Molin (2001), two-dimensional single-mode approximations that account for the draft:
    piston mode  omega_0^2 = g / [h + (b / pi)(3/2 + ln(B / (2 b)))],
    sloshing     omega_n^2 = g lambda_n [1 + J_n tanh(lambda_n h)] / [J_n + tanh(lambda_n h)],
    lambda_n = n pi / b, with J_n = -(lambda_n / pi) <psi_n, ln|x - x'| psi_n> / <psi_n, psi_n>,
    psi_n = cos(n pi x / b) on the gap opening 0 < x < b at the keel: the Galerkin projection
    of the flow below the keels (infinite depth, flat hull bottoms) onto the column's mode.
    Both formulas follow from matching the gap column's eigenfunction to that flow; for the
    piston mode the potential below is referred to the outer free surface at distance B/2,
    hence the overall breadth B. :func:`molin_j` evaluates J_n (dimensionless, independent of b).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import quad
from scipy.signal import find_peaks

from ..conventions import RIGID_DOFS, omega_from_wavenumber, wavenumber
from ..errors import CaseError
from ..hydro.database import HydroDB
from .gaplid_calibration import (  # noqa: F401  (re-exported: the lid's calibration lived here)
    LidCalibration,
    ModeDamping,
    calibrate_epsilon,
    epsilon_for_damping,
    mode_damping,
)

log = logging.getLogger(__name__)

DAMPING_PAIRS: tuple[tuple[str, str], ...] = (("yaw", "yaw"), ("sway", "sway"), ("sway", "heave"),
                                              ("heave", "roll"), ("pitch", "yaw"))
"""The damping terms the seed reads the gap modes from (B66 first)."""


@dataclass(frozen=True)
class GapGeometry:
    """A clear gap between two parallel hulls.

    Attributes
    ----------
    gap_width : float
        Clear gap d (= b) [m].
    draft : float
        Hull draft h [m].
    overall_breadth : float
        Both hulls and the gap, B [m].
    length : float
        Hull length along the gap [m].
    water_depth : float
        [m]; inf for deep water.
    g : float
        [m/s^2].
    """

    gap_width: float
    draft: float
    overall_breadth: float
    length: float
    water_depth: float
    g: float


def gap_geometry(case: Any, hulls: tuple[str, str] | None = None) -> GapGeometry:
    """The gap between two box hulls of a case lying side by side along y.

    Parameters
    ----------
    case : Case
    hulls : (str, str), optional
        Default: the case's first two bodies.

    Raises
    ------
    CaseError
        Naming the case file, ``frequency_domain.gap_resonance``, the body at fault and its
        value, when the hulls are not two boxes of one draft with a gap between them.
    """
    file, key = str(case.path), "frequency_domain.gap_resonance"
    names = hulls or tuple(b.name for b in case.bodies[:2])
    if len(names) != 2:
        raise CaseError(file, key, "the gap-resonance analysis needs two hulls side by side "
                        "(the case's first two [[bodies]])", [b.name for b in case.bodies])
    a, b = (case.body(n) for n in names)
    index = {body.name: i for i, body in enumerate(case.bodies)}
    for body in (a, b):
        if body.hull.kind != "box":
            raise CaseError(file, key, "the gap-resonance analysis (Molin's and the sloshing "
                            f"formulas) is for box hulls: bodies[{index[body.name]}].hull.type of "
                            f"{body.name!r} is", body.hull.kind)
    if abs(a.hull.draft - b.hull.draft) > 1e-9:
        raise CaseError(file, key, "the gap-resonance analysis needs hulls of one draft: "
                        f"bodies[{index[a.name]}].hull.draft and bodies[{index[b.name]}].hull.draft "
                        "are", [a.hull.draft, b.hull.draft])
    lo, hi = sorted((a, b), key=lambda s: s.position[1])
    gap = (hi.position[1] - hi.hull.beam / 2) - (lo.position[1] + lo.hull.beam / 2)
    if not gap > 0:
        raise CaseError(file, key, f"the hulls {names[0]!r} and {names[1]!r} leave no gap in y "
                        f"(bodies[{index[lo.name]}].position, bodies[{index[hi.name]}].position "
                        "and beams): the clear gap [m] is", float(gap))
    overall = (hi.position[1] + hi.hull.beam / 2) - (lo.position[1] - lo.hull.beam / 2)
    return GapGeometry(gap_width=float(gap), draft=float(a.hull.draft), overall_breadth=float(overall),
                       length=float(min(a.hull.length, b.hull.length)),
                       water_depth=float(case.environment.water_depth), g=float(case.environment.g))


# -- predictions -------------------------------------------------------------------------------
def sloshing_deep_water(geometry: GapGeometry, modes: int) -> np.ndarray:
    """(a) seed Eq. 20: omega_n = sqrt(g n pi / d), n = 1..modes [rad/s]."""
    n = np.arange(1, modes + 1)
    return np.sqrt(geometry.g * n * np.pi / geometry.gap_width)


def sloshing_finite_depth(geometry: GapGeometry, modes: int) -> np.ndarray:
    """(b) omega_n^2 = g k_n tanh(k_n H), k_n = n pi / d, n = 1..modes [rad/s]."""
    k = np.arange(1, modes + 1) * np.pi / geometry.gap_width
    return omega_from_wavenumber(k, geometry.water_depth, geometry.g)


def molin_j(n: int) -> float:
    """Molin's J_n of the 2D single-mode approximation (dimensionless), n >= 1.

    J_n = -4 n int_0^1 ln(s) R_n(s) ds with R_n(s) = (1 - s) cos(n pi s) / 2 - sin(n pi s) / (2 n pi),
    the autocorrelation of cos(n pi x) on (0, 1) (see the module docstring).
    """
    if n < 1:
        raise ValueError(f"molin_j: n must be >= 1, got {n}")

    def r(s: float) -> float:
        return 0.5 * (1 - s) * np.cos(n * np.pi * s) - np.sin(n * np.pi * s) / (2 * n * np.pi)

    value, _ = quad(r, 0.0, 1.0, weight="alg-loga", wvar=(0.0, 0.0), limit=200)
    return float(-4.0 * n * value)


def molin_frequencies(geometry: GapGeometry, modes: int) -> np.ndarray:
    """(c) Molin's piston (index 0) and sloshing modes n = 1..modes [rad/s] (infinite depth)."""
    b, h, g = geometry.gap_width, geometry.draft, geometry.g
    f = (3.0 / 2.0 + np.log(geometry.overall_breadth / (2 * b))) / np.pi
    out = [np.sqrt(g / (h + b * f))]
    for n in range(1, modes + 1):
        lam = n * np.pi / b
        j = molin_j(n)
        t = np.tanh(lam * h)
        out.append(np.sqrt(g * lam * (1 + j * t) / (j + t)))
    return np.array(out)


# -- identification ----------------------------------------------------------------------------
def damping_peaks(db: HydroDB, body: str, *, pairs: tuple[tuple[str, str], ...] = DAMPING_PAIRS,
                  prominence: float = 0.05) -> dict[str, np.ndarray]:
    """Frequencies [rad/s] of the peaks of |B_ij(omega)| of ``body``, by term (``"yaw-yaw"``).

    A peak counts when its prominence exceeds ``prominence`` times the term's largest value;
    its frequency is refined by a parabola through the three grid points around it.
    """
    s = db.body_slice(body).start
    out: dict[str, np.ndarray] = {}
    for a, b in pairs:
        i, j = s + RIGID_DOFS.index(a), s + RIGID_DOFS.index(b)
        curve = np.abs(db.radiation_damping[:, i, j])
        top = curve.max()
        if not top > 0:
            out[f"{a}-{b}"] = np.zeros(0)
            continue
        idx, _ = find_peaks(curve, prominence=prominence * top)
        out[f"{a}-{b}"] = np.array([_parabola_peak(db.omega, curve, k) for k in idx])
    return out


def peak_height(db: HydroDB, body: str, term: str, omega: float, *, half_width: float = 0.03) -> float:
    """The largest |B| of ``term`` (``"sway-sway"``) of ``body`` within ``omega`` +- ``half_width``
    [rad/s] (the grid point nearest ``omega`` when none lies inside)."""
    s = db.body_slice(body).start
    a, b = term.split("-")
    curve = np.abs(db.radiation_damping[:, s + RIGID_DOFS.index(a), s + RIGID_DOFS.index(b)])
    inside = np.abs(db.omega - omega) <= half_width
    if not inside.any():
        inside = np.abs(db.omega - omega) == np.abs(db.omega - omega).min()
    return float(curve[inside].max())


def _parabola_peak(x: np.ndarray, y: np.ndarray, k: int) -> float:
    if k == 0 or k == len(x) - 1:
        return float(x[k])
    x0, x1, x2 = x[k - 1:k + 2]
    y0, y1, y2 = y[k - 1:k + 2]
    denom = (x0 - x1) * (x0 - x2) * (x1 - x2)
    a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / denom
    b = (x2**2 * (y0 - y1) + x1**2 * (y2 - y0) + x0**2 * (y1 - y2)) / denom
    return float(-b / (2 * a)) if a < 0 else float(x1)


@dataclass(frozen=True)
class GapResonanceTable:
    """Tab. 3: identified and predicted gap modes.

    Attributes
    ----------
    mode : ndarray (r,) int
        0 for the piston mode, n >= 1 for the n-th sloshing mode.
    identified : ndarray (r,)
        The identified mode [rad/s] (see :func:`gap_resonance_table`); NaN when none is found.
    predicted : dict
        Formula name -> ndarray (r,) [rad/s] (NaN where a formula has no such mode).
    peaks : dict
        Every damping peak found, by term [rad/s].
    reference_term : str
    omega_range : (float, float)
        The database's frequency range [rad/s]: modes outside it are not identified.
    """

    mode: np.ndarray
    identified: np.ndarray
    predicted: dict[str, np.ndarray]
    peaks: dict[str, np.ndarray]
    reference_term: str
    omega_range: tuple[float, float]


def gap_resonance_table(db: HydroDB, geometry: GapGeometry, body: str, *, modes: int = 7,
                        reference_term: str = "yaw-yaw") -> GapResonanceTable:
    """Identify the gap modes from the damping of ``body`` and set the predictions beside them.

    Mode n >= 1 is the largest peak of ``reference_term`` whose d/lambda lies within
    [n/2 - 1/4, n/2 + 1/4); the piston mode (n = 0) is the lowest peak of any term. The formulas
    are not used to pick them.
    """
    peaks = damping_peaks(db, body)
    d = geometry.gap_width
    mode = np.arange(0, modes + 1)
    identified = np.full(mode.shape, np.nan)
    s = db.body_slice(body).start
    every = np.concatenate([v for v in peaks.values()] or [np.zeros(0)])
    if every.size:
        # The piston mode is the gap's lowest mode: the lowest peak of any term.
        identified[0] = every.min()
    a, b = reference_term.split("-")
    curve = np.abs(db.radiation_damping[:, s + RIGID_DOFS.index(a), s + RIGID_DOFS.index(b)])
    cand = peaks.get(reference_term, np.zeros(0))
    ratio = d * wavenumber(cand, geometry.water_depth, geometry.g) / (2 * np.pi)
    for n in mode[1:]:
        inside = cand[(ratio >= n / 2 - 0.25) & (ratio < n / 2 + 0.25)]
        if inside.size:
            # The largest peak of the band stands for the mode.
            identified[n] = inside[np.argmax(np.interp(inside, db.omega, curve))]
    nan = np.array([np.nan])
    predicted = {
        "deep water (seed Eq. 20)": np.concatenate([nan, sloshing_deep_water(geometry, modes)]),
        "finite depth, k_n = n pi/d": np.concatenate([nan, sloshing_finite_depth(geometry, modes)]),
        "Molin (2001), 2D": molin_frequencies(geometry, modes),
    }
    return GapResonanceTable(mode=mode, identified=identified, predicted=predicted, peaks=peaks,
                             reference_term=reference_term,
                             omega_range=(float(db.omega.min()), float(db.omega.max())))


def table_markdown(table: GapResonanceTable) -> str:
    """The table as markdown: omega [rad/s] and each formula's relative error."""
    names = list(table.predicted)
    head = "| mode | identified [rad/s] | " + " | ".join(f"{k} [rad/s] (error)" for k in names) + " |"
    rule = "|" + "---|" * (2 + len(names))
    rows = [head, rule]
    for i, n in enumerate(table.mode):
        ident = table.identified[i]
        label = "piston (0)" if n == 0 else str(n)
        cells = [label, "—" if np.isnan(ident) else f"{ident:.3f}"]
        for k in names:
            w = table.predicted[k][i]
            if np.isnan(w):
                cells.append("—")
            elif np.isnan(ident):
                cells.append(f"{w:.3f}")
            else:
                cells.append(f"{w:.3f} ({100 * (w - ident) / ident:+.1f}%)")
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


def mean_abs_error(table: GapResonanceTable, *, piston: bool = False) -> dict[str, float]:
    """Mean |relative error| of each formula over the identified sloshing modes (n >= 1), and the
    piston mode too when ``piston`` (only Molin's formula predicts it)."""
    out = {}
    for k, w in table.predicted.items():
        ok = ~np.isnan(w) & ~np.isnan(table.identified) & ((table.mode > 0) | piston)
        out[k] = float(np.mean(np.abs(w[ok] - table.identified[ok]) / table.identified[ok])) \
            if ok.any() else float("nan")
    return out


def plot_gap_resonance(dbs: dict[str, HydroDB], body: str, geometry: GapGeometry, path: Path, *,
                       tables: dict[str, GapResonanceTable] | None = None) -> Path:
    """Seed Fig. 10: A66, B66, A22 and B22 of ``body`` against d/lambda, modes marked.

    ``tables`` maps a damping term (``"yaw-yaw"``, ``"sway-sway"``) to the modes identified from
    it (:func:`gap_resonance_table`); each panel marks the modes of its own DOF's term, so the
    yaw panels show the modes read from B66 and the sway panels those read from B22.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 8))
    axes = fig.subplots(2, 2).ravel()
    terms = (("added_mass", "yaw"), ("radiation_damping", "yaw"), ("added_mass", "sway"),
             ("radiation_damping", "sway"))
    units = {("added_mass", "yaw"): "kg m^2", ("radiation_damping", "yaw"): "kg m^2/s",
             ("added_mass", "sway"): "kg", ("radiation_damping", "sway"): "kg/s"}
    for ax, (quantity, dof) in zip(axes, terms, strict=True):
        for label, db in dbs.items():
            if body not in db.body_names:
                continue
            i = db.body_slice(body).start + RIGID_DOFS.index(dof)
            ratio = geometry.gap_width * wavenumber(db.omega, geometry.water_depth, geometry.g) / (2 * np.pi)
            ax.plot(ratio, getattr(db, quantity)[:, i, i], ".-", ms=3, label=label)
        for n in range(1, 8):
            ax.axvline(n / 2, color="0.7", lw=0.8, ls="--")
        table = (tables or {}).get(f"{dof}-{dof}")
        if table is not None:
            for w in table.identified[~np.isnan(table.identified)]:
                ax.axvline(geometry.gap_width * wavenumber(w, geometry.water_depth, geometry.g) / (2 * np.pi),
                           color="r", lw=0.6)
        sym = "A" if quantity == "added_mass" else "B"
        k = RIGID_DOFS.index(dof) + 1
        ax.set_title(f"{sym}{k}{k} of {body}" + (f" (red: modes from B{k}{k})" if table is not None else ""))
        ax.set_xlabel("d / lambda [-]")
        ax.set_ylabel(f"{sym}{k}{k} [{units[quantity, dof]}]")
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    fig.suptitle(f"gap resonance: d = {geometry.gap_width:g} m (dashed: d/lambda = n/2; red: identified)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path
