"""Slowly varying wave drift in the time domain: Newman's approximation, built by FFT.

Depends on: :mod:`simcat.waves`.

With the sea at the origin eta(t) = Re sum_j A_j exp(-i omega_j t) (one heading; several
headings add, their cross terms left out) the second-order difference-frequency force is

    F(t) = Re sum_i sum_j A_i conj(A_j) T_ij exp(-i (omega_i - omega_j) t)

with T_ij the difference-frequency QTF, T_ii the mean drift per unit amplitude squared
[N/m^2, N m/m^2] (``rao/mean_drift``). Newman (1974) replaces the off-diagonal by the
diagonal; simcat takes the arithmetic mean T_ij = (T_ii + T_jj) / 2, which keeps the sign of T
wherever it changes (the geometric mean sign(T) sqrt(|T_ii T_jj|) needs T of one sign across
the spectrum and is undefined where it changes sign). Then, exactly,

    F(t) = Re[z_T(t) conj(z(t))],   z(t) = sum_j A_j exp(-i omega_j t),
                                     z_T(t) = sum_j T_jj A_j exp(-i omega_j t),

two complex harmonic sums, each one FFT on the sea's grid (:func:`simcat.waves.harmonic_sum`):
the cost of the first-order excitation, nothing per step. z conj(z) holds no sum frequencies,
so F is the mean plus the slowly varying part only. Its mean is sum_j |A_j|^2 T_jj
= 2 int S(omega) T(omega) d omega over the record. A regular wave gives F = |A|^2 T exactly.

The ramp-in multiplies the wave by r(t), so the drift force (quadratic) by r(t)^2.
T between the database's frequencies is linear in omega, falls linearly to 0 at omega = 0
below the first one (the drift of infinitely long waves is zero) and keeps its last value
above the last one (the short-wave limit of the drift is a constant); between headings it is
linear in the heading (periodic).
"""

from __future__ import annotations

import numpy as np

from ..waves import WaveComponents, harmonic_sum, ramp

DRIFT_MODELS = ("none", "newman")
"""``[[simulations]] drift_force`` choices."""


def drift_at_components(drift: np.ndarray, omega: np.ndarray, heading: np.ndarray,
                        waves: WaveComponents) -> np.ndarray:
    """T_jj at the sea's components, (nb_sea, nw_sea, n) [N/m^2, N m/m^2].

    Parameters
    ----------
    drift : ndarray (nb, nw, n)
        Mean drift of the database's grid (``RAOResult.mean_drift``).
    omega : ndarray (nw,)
        [rad/s], increasing.
    heading : ndarray (nb,)
        [rad].
    waves : WaveComponents
    """
    drift = np.asarray(drift, dtype=float)
    w_grid = np.concatenate([[0.0], np.asarray(omega, dtype=float)])
    t_grid = np.concatenate([np.zeros((drift.shape[0], 1, drift.shape[2])), drift], axis=1)
    w = np.asarray(waves.omega, dtype=float)
    # in omega: linear, 0 at omega = 0, constant beyond the last frequency (np.interp holds it)
    per_heading = np.stack([np.stack([np.interp(w, w_grid, t_grid[b, :, i]) for i in range(drift.shape[2])],
                                     axis=-1) for b in range(drift.shape[0])])     # (nb, nw_sea, n)
    if len(heading) == 1:
        return np.broadcast_to(per_heading[0], (len(waves.heading),) + per_heading.shape[1:]).copy()
    order = np.argsort(np.mod(heading, 2 * np.pi))
    h_sorted = np.mod(np.asarray(heading, dtype=float)[order], 2 * np.pi)
    h_ext = np.concatenate([h_sorted, [h_sorted[0] + 2 * np.pi]])
    v_ext = np.concatenate([per_heading[order], per_heading[order[:1]]], axis=0)
    out = np.empty((len(waves.heading), len(w), drift.shape[2]))
    for k, beta in enumerate(np.mod(waves.heading, 2 * np.pi)):
        b = beta if beta >= h_ext[0] else beta + 2 * np.pi
        i = int(np.clip(np.searchsorted(h_ext, b) - 1, 0, len(h_ext) - 2))
        f = (b - h_ext[i]) / (h_ext[i + 1] - h_ext[i])
        out[k] = (1 - f) * v_ext[i] + f * v_ext[i + 1]
    return out


def mean_drift_force(transfer: np.ndarray, waves: WaveComponents) -> np.ndarray:
    """The mean of Newman's drift force, sum_b sum_j |A_bj|^2 T_bjj, (n,) [N, N m].

    Parameters
    ----------
    transfer : ndarray (nb_sea, nw_sea, n)
        From :func:`drift_at_components`.
    waves : WaveComponents
    """
    keep = waves.omega > 0
    return np.einsum("bw,bwn->n", np.abs(waves.amplitude[:, keep]) ** 2, transfer[:, keep])


def _analytic(omega: np.ndarray, coefficient: np.ndarray, timepts: np.ndarray,
              d_omega: float | None) -> np.ndarray:
    """sum_j c_j exp(-i omega_j t) (complex), by two real harmonic sums."""
    re = harmonic_sum(omega, coefficient, timepts, d_omega=d_omega)
    im = harmonic_sum(omega, -1j * coefficient, timepts, d_omega=d_omega)
    return re + 1j * im


def slow_drift_force(transfer: np.ndarray, waves: WaveComponents, timepts: np.ndarray, *,
                     ramp_duration: float = 0.0) -> np.ndarray:
    """Newman's slowly varying drift force (arithmetic mean of the diagonal), (nt, n) [N, N m].

    Parameters
    ----------
    transfer : ndarray (nb_sea, nw_sea, n)
        T_jj at the sea's components (:func:`drift_at_components`).
    waves : WaveComponents
    timepts : ndarray (nt,)
        Uniform times [s].
    ramp_duration : float
        The excitation's ramp-in [s]; the drift force takes its square.
    """
    t = np.asarray(timepts, dtype=float)
    keep = waves.omega > 0
    w = waves.omega[keep]
    force = np.zeros((len(t), transfer.shape[2]))
    for b in range(len(waves.heading)):
        a = waves.amplitude[b, keep]
        if not np.any(a):
            continue
        z = _analytic(w, a, t, waves.d_omega)                                   # (nt,)
        z_t = _analytic(w, transfer[b, keep] * a[:, None], t, waves.d_omega)    # (nt, n)
        force += np.real(z_t * np.conj(z)[:, None])
    return force * (ramp(t, ramp_duration) ** 2)[:, None]
