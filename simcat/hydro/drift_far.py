"""Far-field (Kochin) mean drift of all bodies together, its limit in depth, and the one drift
answer per body (control surface where it exists, pressure integration otherwise)."""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .drift import DriftOperator

log = logging.getLogger(__name__)

FAR_FIELD_KH = 2.0
"""Least kh [-] at which the far-field mean drift (Capytaine's, finite depth) holds: measured on
the fixed bottom-mounted cylinder (R = 5 m, h = 10 m) against MacCamy-Fuchs
(validation/drift_near_far.py, validation/out/drift_near_far.txt), -1.0 / -2.1 % off at
kh = 2.06 (two meshes), -17 % at kh = 1.22, -50 % at kh = 0.65, where the pressure integration
and the control surface stay within 5 %. Below it :func:`far_field_drift` gives NaN."""

FAR_FIELD_NAN_REASON = (f"NaN where kh < {FAR_FIELD_KH:g} in finite depth: Capytaine's far-field drift "
                        "falls short there (-17 % at kh = 1.2, -50 % at kh = 0.65 on the bottom-mounted "
                        "cylinder); compare with rao/mean_drift_control_surface instead")
"""Why the far-field drift is NaN at a frequency (stored beside the dataset)."""


def design_drift(pressure: np.ndarray, control_surface: np.ndarray | None
                 ) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """One mean drift per body and DOF, its uncertainty and the method taken.

    The control surface where it exists (a body that has one: it converges fast on any hull in
    surge, sway and yaw, the pressure integration only as h^(1/3) at a sharp bilge), the pressure
    integration otherwise (a body without a surface; heave, roll and pitch of a hull not
    wall-sided at the waterline).

    Parameters
    ----------
    pressure : ndarray (nb, nw, n)
        :func:`mean_drift` by pressure integration [N/m^2, N m/m^2].
    control_surface : ndarray (nb, nw, n) or None
        The same by control surface (NaN where there is none).

    Returns
    -------
    drift : ndarray (nb, nw, n)
        [N/m^2, N m/m^2].
    spread : ndarray (nb, nw, n)
        |control surface - pressure integration| where both exist, the drift's uncertainty
        [N/m^2, N m/m^2]; NaN where one method only gives the DOF.
    method : tuple of str (n,)
        ``"control_surface"`` or ``"pressure_integration"`` per DOF.
    """
    pressure = np.asarray(pressure, dtype=float)
    if control_surface is None:
        return pressure, np.full(pressure.shape, np.nan), ("pressure_integration",) * pressure.shape[2]
    have = np.isfinite(control_surface)
    drift = np.where(have, control_surface, pressure)
    spread = np.where(have & np.isfinite(pressure), np.abs(control_surface - pressure), np.nan)
    method = tuple("control_surface" if have[:, :, j].all() else "pressure_integration"
                   for j in range(pressure.shape[2]))
    return drift, spread, method


def far_field_valid(omega: np.ndarray, water_depth: float, *, g: float) -> np.ndarray:
    """Where the far-field drift holds: kh >= :data:`FAR_FIELD_KH` (always in deep water).

    Parameters
    ----------
    omega : ndarray (nw,)
        [rad/s].
    water_depth : float
        [m] (inf for deep water).
    g : float
        [m/s^2].

    Returns
    -------
    ndarray (nw,) of bool
    """
    omega = np.asarray(omega, dtype=float)
    if not np.isfinite(water_depth):
        return np.ones(omega.shape, dtype=bool)
    from ..conventions import wavenumber as dispersion

    return np.asarray(dispersion(omega, water_depth, g=g)) * water_depth >= FAR_FIELD_KH


def far_field_drift(operator: DriftOperator, motion: np.ndarray, *, omega: np.ndarray,
                    heading: np.ndarray, water_depth: float, rho: float, g: float,
                    kh_limit: bool = True) -> np.ndarray:
    """Capytaine's far-field (momentum) mean drift of all bodies together.

    Parameters
    ----------
    operator : DriftOperator
    motion : ndarray (nb, nw, n) complex
        RAOs [m/m, rad/m].
    omega : ndarray (nw,)
    heading : ndarray (nb,)
        [rad].
    water_depth, rho, g : float
    kh_limit : bool
        NaN below :data:`FAR_FIELD_KH` (the default); False gives Capytaine's value everywhere
        (to measure the limit).

    Returns
    -------
    ndarray (nb, nw, 3)
        Surge and sway force [N/m^2] and yaw moment about the global z axis [N m/m^2] (with a
        dissipative gap lid, the momentum flux at infinity plus the lid's force,
        :attr:`DriftOperator.lid_force`: the hulls' total); NaN at
        the frequencies where kh < :data:`FAR_FIELD_KH` in finite depth (:data:`FAR_FIELD_NAN_REASON`,
        logged once a call).
    """
    import xarray as xr
    from capytaine.post_pro.mean_drift_force import far_field_mean_drift_force

    nb, nw, n = motion.shape
    beta = np.mod(np.asarray(heading, dtype=float), 2 * np.pi)
    dofs = [f"d{j}" for j in range(n)]
    X = xr.DataArray(np.transpose(motion, (1, 0, 2)), dims=("omega", "wave_direction", "radiating_dof"),
                     coords={"omega": omega, "wave_direction": beta, "radiating_dof": dofs})
    ds = xr.Dataset(
        {"kochin_diffraction": (("omega", "wave_direction", "theta"),
                                np.transpose(operator.kochin_diffraction, (1, 0, 2))),
         "kochin_radiation": (("omega", "radiating_dof", "theta"), operator.kochin_radiation)},
        coords={"omega": omega, "wave_direction": beta, "radiating_dof": dofs, "theta": operator.theta,
                "wavenumber": ("omega", operator.wavenumber), "water_depth": water_depth,
                "rho": rho, "g": g})
    out = far_field_mean_drift_force(X, ds)
    result = np.zeros((nb, nw, 3))
    for c, key in enumerate(("drift_force_surge", "drift_force_sway", "drift_force_yaw")):
        values = out[key].values                              # (omega, k, l)
        result[:, :, c] = np.real(np.diagonal(values, axis1=1, axis2=2)).T
    if operator.lid_force is not None:   # a dissipative gap lid: + its force, the hulls' total
        x = np.concatenate([np.ones((nb, nw, 1), dtype=complex), motion], axis=2)
        result += np.einsum("bwa,bwiac,bwc->bwi", x.conj(), operator.lid_force, x).real
    valid = far_field_valid(omega, water_depth, g=g) if kh_limit else np.ones(nw, dtype=bool)
    if not valid.all():
        result[:, ~valid] = np.nan
        log.info("far-field drift NaN at omega = %s rad/s (depth %g m): %s",
                 np.array2string(np.asarray(omega)[~valid], precision=3), water_depth, FAR_FIELD_NAN_REASON)
    return result
