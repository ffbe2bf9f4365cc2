"""Slowly varying wave drift in the time domain: Newman's approximation, built by FFT.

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
linear in the heading (:func:`simcat.waves.headings.heading_weights`: neighbours at most
45 deg apart on the circle, a heading in a wider gap refused).

With a full difference-frequency QTF (``drift_force = "qtf"``, imported from WAMIT ``.12d``,
:mod:`simcat.io.qtf`) the double sum is taken as it stands, over the strip
0 <= omega_i - omega_j <= the QTF's largest difference (T Hermitian, T_ji = conj(T_ij), so the
pairs j > i are the conjugates of i > j):

    F(t) = Re sum_m c_m exp(-i m d_omega t),
    c_0 = sum_i |A_i|^2 T_ii,   c_m = 2 sum_i A_i conj(A_{i-m}) T(omega_i, omega_{i-m}),

one harmonic sum along the difference frequency m d_omega, one FFT, after O(N M) products for
the coefficients (N components, M diagonals in the strip); on a sea that is not on an FFT grid
the pairs are summed directly (cost nt x pairs). T between the QTF's frequencies is bilinear in
(omega_i, omega_j), falls linearly to 0 towards omega = 0 below the first one, holds the last
one's value above; between headings it is linear, as Newman's; a heading the QTF neither holds
nor lies within 45 deg of two of is refused (:func:`qtf_heading_weights`).
"""

from __future__ import annotations

import numpy as np

from ..waves import WaveComponents, harmonic_sum, ramp
from ..waves.headings import HeadingError, describe, heading_weights, interpolate_heading

DRIFT_MODELS = ("none", "newman", "qtf")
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
    try:
        return interpolate_heading(heading, per_heading, waves.heading)
    except HeadingError as exc:
        raise HeadingError(f"the mean drift cannot be given at heading {exc.heading:g} deg: "
                           f"{exc.reason}", exc.heading, target=False) from None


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


def _bilinear_index(grid: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower index and weight of ``w`` on ``grid`` (grid[0] = 0 prepended by the caller),
    clamped at the top (the last value held)."""
    w = np.clip(w, 0.0, grid[-1])
    i = np.clip(np.searchsorted(grid, w, side="right") - 1, 0, len(grid) - 2)
    f = (w - grid[i]) / (grid[i + 1] - grid[i])
    return i, f


def qtf_strip_width(qtf: np.ndarray, omega: np.ndarray) -> float:
    """The strip's width [rad/s]: the largest omega_i - omega_j up to which every bilinear cell
    of the QTF is given (finite): the first difference missing less two frequency steps (a pair
    of sea frequencies inside two cells reaches corners up to its difference plus two steps)."""
    ok = np.all(np.isfinite(qtf), axis=(0, 3))
    d = np.abs(omega[:, None] - omega[None, :])
    bad = d[~ok]
    if not bad.size:
        return float(d.max())
    step = float(np.max(np.diff(omega))) if len(omega) > 1 else 0.0
    return max(0.0, float(bad.min()) - 2 * step)


def qtf_heading_weights(qtf_heading: np.ndarray, heading: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`simcat.waves.headings.heading_weights` of the sea's ``heading`` [rad] on the
    QTF's headings ``qtf_heading`` [rad].

    Raises
    ------
    HeadingError
        A heading the QTF does not hold (nor lies between two of its headings at most
        :data:`~simcat.waves.headings.HEADING_STEP_LIMIT` apart), naming it and the QTF's
        headings.
    """
    try:
        return heading_weights(qtf_heading, heading)
    except HeadingError as exc:
        raise HeadingError(f"the imported QTF does not hold heading {exc.heading:g} deg: it has "
                           f"the headings {describe(qtf_heading)} ({exc.reason}); import a QTF "
                           "of the sea's heading or drive the sea at one of these",
                           exc.heading, target=False) from None


def qtf_drift_force(qtf: np.ndarray, omega: np.ndarray, heading: np.ndarray, waves: WaveComponents,
                    timepts: np.ndarray, *, ramp_duration: float = 0.0,
                    max_difference: float | None = None) -> np.ndarray:
    """Slowly varying drift force from a full difference-frequency QTF, (nt, n) [N, N m].

    Parameters
    ----------
    qtf : ndarray (nh, nq, nq, n) complex
        T(omega_i, omega_j) [N/m^2, N m/m^2] (simcat's time convention), Hermitian in (i, j);
        NaN outside the strip it is given on.
    omega : ndarray (nq,)
        [rad/s], increasing.
    heading : ndarray (nh,)
        [rad].
    waves : WaveComponents
    timepts : ndarray (nt,)
        Uniform times [s].
    ramp_duration : float
        The excitation's ramp-in [s]; the force takes its square.
    max_difference : float, optional
        Cut-off of the strip [rad/s]: pairs with omega_i - omega_j above it are left out.
        Default: the strip the QTF is given on (:func:`qtf_strip_width`); it cannot be wider.
    """
    t = np.asarray(timepts, dtype=float)
    qtf = np.asarray(qtf)
    omega = np.asarray(omega, dtype=float)
    width = qtf_strip_width(qtf, omega)
    cut = width if max_difference is None else float(max_difference)
    if cut > width + 1e-9:
        raise ValueError(f"max_difference {cut} rad/s is wider than the strip the QTF gives ({width} rad/s)")
    n = qtf.shape[3]
    grid = np.concatenate([[0.0], omega])
    keep = waves.omega > 0
    w = np.asarray(waves.omega, dtype=float)[keep]
    order = np.argsort(w)
    w = w[order]
    ix, fx = _bilinear_index(grid, w)
    d_omega = waves.d_omega       # set: the components lie on a grid m d_omega, summed by one FFT
    force = np.zeros((len(t), n))
    lows, highs, weights = qtf_heading_weights(heading, waves.heading)
    for b in range(len(waves.heading)):
        a = waves.amplitude[b, keep][order]
        if not np.any(a):
            continue
        h0, h1, fh = lows[b], highs[b], weights[b]
        q = np.nan_to_num((1 - fh) * qtf[h0] + fh * qtf[h1])          # (nq, nq, n)
        qe = np.zeros((len(grid), len(grid), n), dtype=complex)
        qe[1:, 1:] = q                                                 # T = 0 on omega = 0
        freqs, coefs = [], []
        for s in range(len(w)):
            i = np.arange(s, len(w))
            j = i - s
            dw = w[i] - w[j]
            sel = dw <= cut + 1e-9 * max(1.0, cut)
            if not np.any(sel):
                break
            i, j, dw = i[sel], j[sel], dw[sel]
            tij = sum(((fx[i] if p else 1 - fx[i]) * (fx[j] if r else 1 - fx[j]))[:, None]
                      * qe[ix[i] + p, ix[j] + r] for p in (0, 1) for r in (0, 1))
            c = (a[i] * np.conj(a[j]))[:, None] * tij * (1.0 if s == 0 else 2.0)
            if d_omega is not None:
                m = np.rint(dw / d_omega).astype(int)
                freqs.append(m)
                coefs.append(c)
            else:
                freqs.append(dw)
                coefs.append(c)
        if d_omega is not None:
            m = np.concatenate(freqs)
            c_m = np.zeros((m.max() + 1, n), dtype=complex)
            np.add.at(c_m, m, np.concatenate(coefs))
            force += harmonic_sum(np.arange(len(c_m)) * d_omega, c_m, t, d_omega=d_omega)
        else:
            force += harmonic_sum(np.concatenate(freqs), np.concatenate(coefs), t)
    return force * (ramp(t, ramp_duration) ** 2)[:, None]
