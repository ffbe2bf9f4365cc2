"""Steps 2 to 5 of the radiation fit (:func:`simcat.radiation.fit.fit_radiation`), numbered as there.

1. (:mod:`simcat.radiation.fitband`: the BEM data, K(t), A_inf, the rows to fit);
2. :func:`full_order_fit`, the common poles by vector fitting;
3. :func:`reduce_order`, balanced truncation to the fewest modes meeting the goal;
4. :func:`enforce_passivity`;
5. :func:`realise`, the state space and the report.

Every step keeps the floating-point operations of the former single function in their order.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, cast

import numpy as np

from ..errors import FitError
from ..hydro.database import HydroDB
from .fitband import FitBand, FitTargets
from .metric import response_metric
from .model import PoleResidueKernel, drop_unused, refit
from .passive import make_passive
from .passivity import CUT_AGE
from .reduce import Balancing
from .report import RadiationReport, actionable
from .statespace import RadiationStateSpace
from .vectfit import coefficients_to_residues, fit_residues, n_real, vector_fit

if TYPE_CHECKING:
    from .fit import FitMethod, RadiationSpec

log = logging.getLogger(__name__)

RESIDUAL_VIOLATION = 1e-4
"""Largest passivity violation left by the enforcement (relative to the DOF scales) that is
closed by a constant damping D instead of failing the fit: D <= 1e-4 of each DOF's peak
radiation damping, far below any viscous damping (seen: 4e-8 on the mating case's 4 m mesh,
1.1e-6 on its 6 m mesh)."""

def full_order_fit(spec: RadiationSpec, band: FitBand, tg: FitTargets) -> PoleResidueKernel:
    """Step 2: the smallest number of common poles whose full-rank fit meets the target.

    Parameters
    ----------
    spec : RadiationSpec
    band : FitBand
    tg : FitTargets

    Returns
    -------
    PoleResidueKernel
        The full-rank fit of the order with the least worst frequency error met first.
    """
    omega, n, iu, ju = band.omega, band.n, tg.iu, tg.ju
    max_order = min(spec.max_order, 2 * len(omega))  # VF needs more rows than unknowns
    best = None
    for order in range(2, max_order + 1, 2):
        poles = vector_fit(tg.s0, tg.resp0, tg.w0, order, iterations=10,
                           omega_range=(omega[0], omega[-1]))
        coef = fit_residues(tg.s0, tg.resp0, tg.w0, poles, zero_dc=True)
        res = coefficients_to_residues(poles, coef)
        full = np.zeros((len(poles), n, n), complex)
        full[:, iu, ju] = res
        full[:, ju, iu] = res
        bases = tuple(np.eye(n) for _ in poles)
        model = PoleResidueKernel(poles=poles, bases=bases, cores=tuple(
            full[k].real if abs(p.imag) == 0 else full[k] for k, p in enumerate(poles)))
        fe, te = tg.errors(model)
        err = float(fe[tg.significant].max())   # the order is set by the frequency fit
        log.debug("order %d: worst frequency error %.4f (time %.4f)", order, err,
                  te[tg.significant].max())
        if best is None or err < best[0]:
            best = (err, order, model)
        if err <= 0.5 * spec.accuracy or order - best[1] >= 8:
            break   # met, or no gain for four orders: more poles only fit noise
    if best is None:   # the case reader requires max_order >= 2, so one order is always fitted
        raise ValueError(f"radiation.max_order: no order fitted (max_order = {spec.max_order})")
    return best[2]


@dataclass(frozen=True)
class _Reduction:
    """What every trial order of step 3 shares: the Gramians, the extra poles, the method."""

    tg: FitTargets
    balancing: Balancing
    extra: np.ndarray
    n: int
    method: FitMethod

    def fit(self, r: int) -> tuple[PoleResidueKernel, float, float]:
        """The balanced truncation to ``r`` modes refitted: model, frequency (or motion) error
        and time error (NaN when the motions decide directly)."""
        tg, method, extra, n = self.tg, self.method, self.extra, self.n
        p_r, b_r = self.balancing.modes(r)
        p_r = np.concatenate([p_r, extra.astype(complex)])
        b_r = b_r + tuple(np.eye(n) for _ in extra)
        if tg.metric is not None and method.direct_response_refit:
            # the motions decide, cores fitted for them (no tail poles: tail_weight is refused
            # with this weighting)
            m, _ = refit(tg.s, tg.resp, cast(np.ndarray, tg.objective), p_r, b_r, tg.entries,
                         factored=method.factored_rows)
            f_err = tg.motion_error(m)
            log.debug("balanced order %d: %d states, motion error %.4f", r, m.n_states, f_err)
            return m, f_err, float("nan")
        m, _ = refit(tg.s_fit, tg.resp_fit, tg.w_fit, p_r, b_r, tg.entries,
                     factored=method.factored_rows)
        m = drop_unused(m, len(p_r) - len(extra), tg.dof_scale)
        fe, te = tg.errors(m)
        f_err, t_err = float(fe[tg.significant].max()), float(te[tg.significant].max())
        if tg.metric is not None:   # the former method: the per-entry cores, then the motions'
            m, _ = refit(tg.s, tg.resp, cast(np.ndarray, tg.objective), m.poles, m.bases, tg.entries,
                         factored=method.factored_rows)
            f_err = tg.motion_error(m)
        log.debug("balanced order %d: %d states, errors %.4f (frequency) %.4f (time)", r,
                  m.n_states, f_err, t_err)
        return m, f_err, t_err


def reduce_order(spec: RadiationSpec, band: FitBand, tg: FitTargets,
                 full_model: PoleResidueKernel, method: FitMethod) -> PoleResidueKernel:
    """Step 3: balanced truncation of the full fit to rank-one modes, refit with K(0) = 0.

    The fewest states meeting the frequency target (or, with the response weighting, the
    motion target); the time error is reported only (K(t) of the BEM carries the quadrature
    of unresolved peaks, it is not a sharper reference). When no order meets the goal, the
    fewest modes within 10% of the best error tried.

    Parameters
    ----------
    spec : RadiationSpec
    band : FitBand
    tg : FitTargets
    full_model : PoleResidueKernel
        Step 2's fit.
    method : FitMethod

    Returns
    -------
    PoleResidueKernel
    """
    omega, n = band.omega, band.n
    balancing = Balancing(full_model, tg.dof_scale)      # the Gramians once, for every order
    hsv = balancing.sig
    r = min(n, len(hsv))
    # real poles above the band with full residues: they carry the extrapolation (the tail
    # target and, later, the passivity repair) so that the band modes need not
    extra = -omega[-1] * np.asarray(spec.passivity_poles, float) if spec.tail_weight > 0 \
        else np.zeros(0)
    reduced = _Reduction(tg=tg, balancing=balancing, extra=extra, n=n, method=method).fit

    goal = 0.8 * (spec.accuracy if tg.metric is None else spec.motion_accuracy)
    tried: list[tuple[int, PoleResidueKernel, float]] = []
    top = len(hsv)
    lo = 0                       # largest order known to miss the goal
    hi, model_hi = top, None     # smallest order known to meet it (model_hi: its fit)
    while True:
        if r >= top and lo > 0 and method.bisect_before_top:
            break                # the top only if nothing below it meets the goal (below)
        model, f_err, t_err = reduced(r)
        tried.append((r, model, f_err))
        if f_err <= goal:
            hi, model_hi = r, model
            break
        if r >= top:
            break
        lo = r
        r = min(top, r + max(2, r // 5))
    if model_hi is not None or (r >= top and lo > 0 and method.bisect_before_top):
        # bisect down to the fewest states that meet the goal; the full order (the costliest
        # refit: its poles carry full-rank residues) is fitted only if no order below it does
        while hi - lo > 2:
            mid = (lo + hi) // 2
            m, f_mid, _ = reduced(mid)
            if f_mid <= goal:
                hi, model_hi = mid, m
            else:
                lo = mid
        if model_hi is None:     # (the orders tried below it are not candidates then: the
            m, f_top, _ = reduced(top)   # choice below is among those the search stepped on)
            tried.append((top, m, f_top))
            if f_top <= goal:
                model_hi = m
    if model_hi is not None:
        return model_hi
    # goal missed: the fewest modes within 10% of the best error (more modes than that
    # only fit noise, and cost states and a harder passivity repair)
    best_err = min(e for _, _, e in tried)
    r, model, err = min((t for t in tried if t[2] <= 1.1 * best_err), key=lambda t: t[0])
    log.info("radiation reduction: goal %.3g not met; %d modes, error %.3g (best %.3g)",
             goal, r, err, best_err)
    return model


def enforce_passivity(spec: RadiationSpec, band: FitBand, tg: FitTargets,
                      model: PoleResidueKernel, method: FitMethod
                      ) -> tuple[PoleResidueKernel, float, float, int, float, np.ndarray]:
    """Step 4: passivity on the dense grid, enforced; a small residual closed by a constant D.

    Parameters
    ----------
    spec : RadiationSpec
    band : FitBand
    tg : FitTargets
    model : PoleResidueKernel
        Step 3's model.
    method : FitMethod

    Returns
    -------
    model, margin_raw, margin, iterations, change, d_floor
        The passive model, the margins before and after (relative to the DOF scales), the
        repair's rounds and relative change, and the constant damping D's diagonal [kg/s...].

    Raises
    ------
    FitError
        When the model is still not passive after enforcement.
    """
    omega = band.omega
    omega_dense = _dense_grid(omega, spec)
    # with tail_weight > 0 the same poles are in the model already: the tail
    repair_poles = -omega[-1] * np.asarray(spec.passivity_poles, float) \
        if spec.tail_weight == 0 else np.zeros(0)
    if tg.metric is not None:
        log.debug("response refit: motion error %.4f (before passivity)", tg.motion_error(model))
    model, margin_raw, margin, iterations, change = make_passive(
        model, rows=(tg.s_fit, tg.w_fit) if tg.objective is None else (tg.s, tg.objective),
        omega=omega, weights=tg.weights, entries=tg.entries, grid=omega_dense,
        dof_scale=tg.dof_scale, repair_poles=repair_poles,
        cut_age=CUT_AGE if method.prune_cuts else None, factored=method.factored_rows)
    # a small residual violation left by the enforcement (its target is a 1e-7 margin) is closed
    # by a constant damping D = |margin| x the DOF scales (S (K + D) S = S K S + |margin| I)
    d_floor = np.zeros(band.n)
    if -RESIDUAL_VIOLATION < margin < -1e-9:
        d_floor = (-margin + 1e-9) * tg.dof_scale
        log.info("passivity: residual margin %.3g closed by a constant damping of %.3g of each "
                 "DOF's scale", margin, -margin + 1e-9)
        margin = 1e-9
    if margin < -1e-9:
        raise FitError(f"the radiation model is not passive after enforcement (margin {margin:.3g})")
    return model, margin_raw, margin, iterations, change, d_floor


def realise(db: HydroDB, spec: RadiationSpec, band: FitBand, tg: FitTargets,
            system: tuple[np.ndarray, np.ndarray, np.ndarray] | None,
            passive: tuple[PoleResidueKernel, float, float, int, float, np.ndarray],
            warnings: list[str], start: float
            ) -> tuple[RadiationStateSpace, PoleResidueKernel, RadiationReport]:
    """Step 5: the real block-diagonal realisation, its checks and the fit's report.

    Parameters
    ----------
    db : HydroDB
    spec : RadiationSpec
    band : FitBand
    tg : FitTargets
    system : (mass, damping, stiffness) or None
        As :func:`simcat.radiation.fit.fit_radiation`.
    passive : tuple
        What :func:`enforce_passivity` returns.
    warnings : list of str
        The notes of the steps before (reported, logged).
    start : float
        ``time.perf_counter()`` at the start of the fit [s].

    Returns
    -------
    state_space, model, report
        The realisation (with A_inf and the constant D), the passive pole-residue kernel and
        the fit's report.

    Raises
    ------
    FitError
        When the realisation is not stable.
    """
    model, margin_raw, margin, iterations, change, d_floor = passive
    iu, ju, significant = tg.iu, tg.ju, tg.significant
    A, B, C = model.state_space()
    eig = np.linalg.eigvals(A)
    if np.any(eig.real >= 0):
        raise FitError(f"unstable radiation model: max Re(pole) = {eig.real.max():.3g}")
    fe, te = tg.errors(model)
    if tg.metric is None:
        # a peak-weighted fit's figure only (its fit never used it): loads floored by the
        # loads significant motions cause (response_metric's load_floor)
        tg = replace(tg, metric=response_metric(band.omega, db, band.am, band.bd, system, load_floor=True))
    # the criterion is the frequency error (the BEM's K(t) carries the quadrature of unresolved
    # peaks: it is reported, no sharper reference); with the response weighting the motions decide
    failing = tuple(nm for nm, f, sg in zip(tg.entry_names, fe, significant, strict=True)
                    if sg and f > spec.accuracy) if spec.weighting == "peak" else ()
    if failing:
        warnings.append(f"{len(failing)} significant entries above the {100 * spec.accuracy:.1f}% "
                        f"target: {', '.join(failing[:12])}{' ...' if len(failing) > 12 else ''}. "
                        "What to do: raise [radiation] max_order, refine [hydrodynamics] where "
                        "the peaks are (see the coarse-peak note), or accept it knowingly by a "
                        "larger accuracy")
    if spec.weighting == "response" and tg.motion_error(model) > spec.motion_accuracy:
        warnings.append(f"motion error {100 * tg.motion_error(model):.2f}% above motion_accuracy "
                        f"{100 * spec.motion_accuracy:.2f}%. What to do: raise [radiation] "
                        "max_order or refine [hydrodynamics] across the gap resonances")
    static = model.frequency_response(np.zeros(1, complex))[0][iu, ju]
    static_ratio = float((np.abs(static) / np.maximum(tg.scale, tg.ref)).max())
    reported, notes = actionable(warnings)
    report = RadiationReport(
        order=n_real(model.poles), n_states=model.n_states, entry_names=tg.entry_names,
        significant=significant, frequency_error=fe, time_error=te, accuracy=spec.accuracy,
        accuracy_met=not failing and not (spec.weighting == "response"
                                          and tg.motion_error(model) > spec.motion_accuracy),
        failing=failing, passivity_margin_raw=float(margin_raw),
        passivity_margin=float(margin), passivity_change=change, passivity_iterations=iterations,
        added_mass_inf_source=band.source, added_mass_inf_spread=band.spread,
        spread_dofs=band.spread_dofs, peaks=band.peaks, t_trusted=band.t_trusted,
        fit_time=time.perf_counter() - start,
        warnings=tuple(reported), damping_asymmetry=band.asymmetry,
        damping_psd_change=band.psd_change,
        weighting=spec.weighting, motion_error=tg.motion_error(model),
        motion_error_max=tg.motion_error(model, worst=True), motion_accuracy=spec.motion_accuracy,
        max_pole_real=float(eig.real.max()), static_ratio=static_ratio, notes=notes)
    for w in reported:
        log.warning(w)
    for w in notes:
        log.info(w)
    ss = RadiationStateSpace(A=A, B=B, C=C, D=np.diag(d_floor), added_mass_inf=band.a_inf,
                             dof_names=band.names)
    return ss, model, report


def _dense_grid(omega: np.ndarray, spec: RadiationSpec) -> np.ndarray:
    """Passivity grid: log-spaced from omega_min / 20 to passivity_factor * omega_max, plus the band."""
    top = spec.passivity_factor * omega[-1]
    grid = np.geomspace(omega[0] / 20, top, spec.passivity_points)
    return np.unique(np.concatenate([grid, omega]))
