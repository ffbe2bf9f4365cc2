"""WAMIT second-order drift in: the difference-frequency QTF (``.12d``) and the mean drift
(``.7``/``.8``/``.9``) of a run, onto the imported :class:`HydroDB`.

``.12d`` (WAMIT's total difference-frequency QTF by the direct method; ``.10d``/``.11d`` have
the same layout) holds one line per period pair, heading pair and mode::

    PER_i  PER_j  BETA_i  BETA_j  I  Mod  Pha  Re  Im

nine columns (the layout OpenFAST HydroDyn's ``WAMIT2.f90`` ``Read_DataFile4D`` reads), with
the QTF made nondimensional as Tbar = T / (rho g L^m), m = 1 for forces and 2 for moments
(I = 1..6 per body). WAMIT's difference-frequency force is Re sum_i sum_j A_i conj(A_j)
T^W_ij exp(+i (omega_i - omega_j) t) in its time convention exp(+i omega t); simcat's sea is
Re sum a_j exp(-i omega_j t) with a = conj(A), so T_ij = conj(T^W_ij), as for the first-order
excitation (:mod:`simcat.io.wamit`). T is Hermitian, T_ji = conj(T_ij): a file that
gives one triangle has the other filled so (OpenFAST does the same); a pair given both ways
must agree. Only unidirectional lines (BETA_i = BETA_j) are read; bidirectional ones are left
out with a note, as are lines with a negative mode index (components in the body's moving
frame, skipped by OpenFAST too). Pairs the file does not give (outside WAMIT's strip) are NaN; lines with
PER <= 0 (omega = 0 or infinity) are left out. As in the other WAMIT files an entry not written
is zero: a mode missing at a pair that other modes have is 0 (WAMIT leaves out negligible
entries); a pair no line gives is NaN.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..conventions import heading_to_rad
from .common import FormatError, check_cut_field
from .drift import WamitDrift, read_wamit_drift_table
from .wamit_numeric import Periods, match_periods


@dataclass(frozen=True)
class DifferenceQTF:
    """A difference-frequency QTF read from a file.

    Attributes
    ----------
    omega : ndarray (nq,)
        [rad/s], increasing.
    heading : ndarray (nh,)
        [rad], in the file's order.
    modes : ndarray (m,)
        1-based WAMIT mode numbers present.
    values : ndarray (nh, nq, nq, m) complex
        T(omega_i, omega_j) per unit amplitude squared [N/m^2, N m/m^2], simcat's time
        convention; NaN where the file gives the pair in neither order.
    bidirectional_lines : int
        Lines with BETA_i != BETA_j left out.
    moving_frame_lines : int
        Lines with a negative mode index (components in the body's moving frame) left out.
    """

    omega: np.ndarray
    heading: np.ndarray
    modes: np.ndarray
    values: np.ndarray
    bidirectional_lines: int = 0
    moving_frame_lines: int = 0


def _exponent(modes: np.ndarray) -> np.ndarray:
    return np.where((np.asarray(modes) - 1) % 6 < 3, 1, 2)


def read_wamit_qtf(path: str | Path, *, rho: float, g: float, ulen: float = 1.0) -> DifferenceQTF:
    """Read a WAMIT ``.12d`` (or ``.10d``/``.11d``) difference-frequency QTF file.

    Parameters
    ----------
    path : path
    rho, g : float
        [kg/m^3], [m/s^2].
    ulen : float
        WAMIT's ULEN [m].
    """
    path = Path(path)
    rows: list[list[float]] = []
    tokens: list[list[str]] = []
    for k, line in enumerate(path.read_text().splitlines()):
        parts = line.split()
        if not parts:
            continue
        try:
            vals = [float(p.replace("D", "E").replace("d", "e")) for p in parts]
        except ValueError:
            if rows:
                raise FormatError(str(path), f"line {k + 1}", "is not a row of numbers", line.strip()) from None
            continue  # a header line
        if len(vals) != 9:
            raise FormatError(str(path), f"line {k + 1}",
                              "expected PER_i PER_j BETA_i BETA_j I Mod Pha Re Im (9 columns)", line.strip())
        if not all(np.isfinite(vals)):
            raise FormatError(str(path), f"line {k + 1}", "holds a non-finite number", line.strip())
        rows.append(vals + [k + 1])
        tokens.append(parts)
    if not rows:
        raise FormatError(str(path), "", "holds no QTF lines")
    check_cut_field(str(path), int(rows[-1][-1]), tokens[-1], tokens[-2] if len(tokens) > 1 else [])
    data = np.array(rows)
    data = data[(data[:, 0] > 0) & (data[:, 1] > 0)]
    moving = data[:, 4] < 0  # the body's moving frame (OpenFAST's WAMIT2.f90 skips them too)
    n_moving = int(np.count_nonzero(moving))
    data = data[~moving]
    uni = np.abs(data[:, 2] - data[:, 3]) <= 1e-6
    n_bi = int(np.count_nonzero(~uni))
    data = data[uni]
    if not len(data):
        raise FormatError(str(path), "BETA_j", "holds no unidirectional lines (BETA_i = BETA_j) with "
                          "positive mode indices")
    per = np.unique(np.concatenate([data[:, 0], data[:, 1]]))
    omega = np.sort(2 * np.pi / per)
    beta = np.array(list(dict.fromkeys(np.round(data[:, 2], 6).tolist())))
    modes = np.unique(data[:, 4]).astype(int)
    if np.any(modes < 1):
        raise FormatError(str(path), "I", "mode numbers must be >= 1", int(modes.min()))
    nq = len(omega)
    out = np.full((len(beta), nq, nq, len(modes)), np.nan + 0j)
    given = np.zeros(out.shape, dtype=bool)
    scale = rho * g * ulen ** _exponent(modes)

    def index(p: float) -> int:
        return int(np.argmin(np.abs(omega - 2 * np.pi / p)))

    for p1, p2, b1, _, mode, _, _, re, im, line in data:
        i, j = index(p1), index(p2)
        b = int(np.argmin(np.abs(beta - b1)))
        c = int(np.searchsorted(modes, int(mode)))
        t = np.conj(complex(re, im)) * scale[c]
        if i == j and abs(im) > 1e-6 * max(abs(re), 1e-12):
            raise FormatError(str(path), f"line {int(line)}", "the diagonal (mean drift) must be real", im)
        for (u, v, val) in ((i, j, t),) if i == j else ((i, j, t), (j, i, np.conj(t))):
            if given[b, u, v, c]:
                old = out[b, u, v, c]
                if abs(old - val) > 1e-4 * max(abs(old), abs(val), 1e-12 * scale[c]):
                    raise FormatError(str(path), f"line {int(line)}", "gives a pair that an earlier line "
                                      "gave with another value (T_ji must be conj(T_ij))", f"{re} {im}")
            out[b, u, v, c] = val
            given[b, u, v, c] = True
    pair = given.any(axis=3, keepdims=True)      # WAMIT leaves out negligible modes of a pair: 0
    out[np.broadcast_to(pair, out.shape) & ~given] = 0.0
    return DifferenceQTF(omega=omega, heading=heading_to_rad(beta), modes=modes, values=out,
                         bidirectional_lines=n_bi, moving_frame_lines=n_moving)


def _heading_map(file_heading: np.ndarray, db_heading: np.ndarray) -> np.ndarray | None:
    """For each database heading, the file's index (None if one is missing)."""
    fh = np.mod(np.rad2deg(file_heading), 360.0)
    out = []
    for h in np.mod(np.rad2deg(db_heading), 360.0):
        d = np.abs((fh - h + 180.0) % 360.0 - 180.0)
        if d.min() > 1e-4:
            return None
        out.append(int(np.argmin(d)))
    return np.array(out, dtype=int)


def _same_periods(t: WamitDrift, omega: np.ndarray, periods: Periods | None, file: str) -> str | None:
    """None if the drift file's periods are the run's (to the precision both files print, with
    the ``.1``'s printed ``periods``; else at 1e-5 relative), or why not."""
    if len(t.omega) != len(omega):
        return f"{len(t.omega)} periods for the run's {len(omega)}"
    if periods is None:
        return None if np.allclose(t.omega, omega, rtol=1e-5) else "its periods are not the run's"
    try:
        index = match_periods(t.period, t.period_half_unit, t.period_line, file, periods)
    except FormatError as exc:
        return str(exc).removeprefix(f"{file}: ")
    return None if np.array_equal(index, np.arange(len(omega))) else "its periods are not the run's"


def wamit_second_order(folder: Path, stem: str, *, omega: np.ndarray, heading: np.ndarray,
                       rigid_index: np.ndarray, n_dof: int, rho: float, g: float, ulen: float,
                       nbody: int, periods: Periods | None = None
                       ) -> tuple[np.ndarray | None, tuple | None, list[str]]:
    """The mean drift and the difference-frequency QTF of a WAMIT run, in the database's DOFs.

    Looks for ``stem.7`` (control surface), ``stem.9`` (pressure), ``stem.8`` (momentum, one
    body only) in that order for the mean drift, and ``stem.12d`` for the QTF; without a mean
    drift file the QTF's diagonal serves when its frequencies are the run's. ``periods``, the
    ``.1``'s periods as printed (IPEROUT = 1), match the drift files' to the printed precision.

    Returns
    -------
    mean_drift : ndarray (nb, nw, n) or None
        On the database's frequencies and headings [N/m^2, N m/m^2].
    qtf : (omega (nq,), heading (nh,), values (nh, nq, nq, n) complex) or None
    notes : list of str
        What was read or left out, and why.
    """
    notes: list[str] = []
    nrigid = len(rigid_index)

    def place(modes: np.ndarray, values: np.ndarray, what: str) -> np.ndarray | None:
        if np.any(modes > nrigid):
            notes.append(f"{what}: modes {modes[modes > nrigid].tolist()} beyond the six of each body; "
                         "left out")
            return None
        full = np.zeros(values.shape[:-1] + (n_dof,), dtype=values.dtype)
        full[..., rigid_index[modes - 1]] = values
        return full

    mean = None
    for ext, kind in ((".7", "control surface"), (".9", "pressure integration"), (".8", "momentum")):
        p = folder / f"{stem}{ext}"
        if not p.is_file():
            continue
        if ext == ".8" and nbody != 1:
            notes.append(f"{p}: momentum-conservation drift is of all bodies together; not split "
                         "between bodies, left out")
            continue
        t = read_wamit_drift_table(p, rho=rho, g=g, ulen=ulen, notes=notes)
        hm = _heading_map(t.heading, heading)
        why = _same_periods(t, omega, periods, str(p)) or (None if hm is not None else
                                                             "its headings are not the run's")
        if why is not None:
            notes.append(f"{p}: left out: {why}")
            continue
        mean = place(t.modes, t.drift[hm], str(p))
        if mean is not None:
            notes.append(f"mean drift from {p} ({kind})")
            break
    qtf = None
    p = folder / f"{stem}.12d"
    if p.is_file():
        q = read_wamit_qtf(p, rho=rho, g=g, ulen=ulen)
        vals = place(q.modes, q.values, str(p))
        if vals is not None:
            missing = ~np.isin(np.arange(n_dof), rigid_index[q.modes - 1])
            vals[..., missing] = 0.0
            qtf = (q.omega, q.heading, vals)
            notes.append(f"difference-frequency QTF from {p}: {len(q.omega)} frequencies, "
                         f"{len(q.heading)} headings")
            if q.bidirectional_lines:
                notes.append(f"{p}: {q.bidirectional_lines} bidirectional lines (BETA_i != BETA_j) left out")
            if q.moving_frame_lines:
                notes.append(f"{p}: {q.moving_frame_lines} lines with a negative mode index (the body's "
                             "moving frame) left out")
            if mean is None:
                hm = _heading_map(q.heading, heading)
                if len(q.omega) == len(omega) and np.allclose(q.omega, omega, rtol=1e-5) and hm is not None:
                    diag = np.real(np.einsum("biin->bin", vals[hm]))
                    if np.all(np.isfinite(diag)):
                        mean = diag
                        notes.append(f"mean drift from the diagonal of {p}")
    return mean, qtf, notes


def write_wamit_qtf(path: str | Path, qtf: np.ndarray, *, omega: np.ndarray, heading: np.ndarray,
                    rho: float, g: float) -> Path:
    """Write a difference-frequency QTF as a WAMIT ``.12d`` file (what :func:`read_wamit_qtf`
    reads): one line per pair omega_i >= omega_j given (finite), heading and mode,
    ``PER_i PER_j BETA BETA I Mod Pha Re Im``, T conjugated to WAMIT's exp(+i omega t) and over
    rho g L^m (ULEN = 1; m = 1 forces, 2 moments); the other triangle is T_ji = conj(T_ij).

    Parameters
    ----------
    path : path
    qtf : ndarray (nh, nq, nq, n) complex
        T(omega_i, omega_j) [N/m^2, N m/m^2], simcat's time convention; NaN outside the strip.
    omega : ndarray (nq,)
        [rad/s].
    heading : ndarray (nh,)
        [rad].
    rho, g : float
        [kg/m^3], [m/s^2].
    """
    from ..conventions import heading_to_deg

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    qtf = np.asarray(qtf)
    per = 2 * np.pi / np.asarray(omega, dtype=float)
    beta = heading_to_deg(np.asarray(heading, dtype=float))
    modes = np.arange(1, qtf.shape[3] + 1)
    scale = rho * g * np.ones(len(modes))       # ULEN = 1: L^m = 1
    lines = []
    order = np.argsort(per)                     # short periods (high omega) first
    for a, i in enumerate(order):
        for j in order[a:]:                     # omega_j <= omega_i
            for b in range(len(beta)):
                values = qtf[b, i, j]
                if not np.all(np.isfinite(values)):
                    continue
                for c, mode in enumerate(modes):
                    t = np.conj(values[c]) / scale[c]
                    if i == j:
                        t = complex(t.real, 0.0)
                    lines.append(f"{per[i]:14.6E}{per[j]:14.6E}{beta[b]:14.6E}{beta[b]:14.6E}{mode:6d}"
                                 f"{abs(t):14.6E}{np.rad2deg(np.angle(t)):14.6E}{t.real:14.6E}{t.imag:14.6E}")
    path.write_text("\n".join(lines) + "\n")
    return path


BEMIO_QTF_FIELDS = ("PER_i", "PER_j", "BETA_i", "BETA_j", "MOD_F_ij", "PHS_F_ij", "Re_F_ij", "Im_F_ij")
"""The datasets of one mode in WEC-Sim's BEMIO QTF groups (``readBEMIOH5`` reads all but
``PER_j`` and ``MOD_F_ij``; ``bodyClass`` uses ``PER_i``, ``BETA_i``, ``Re_F_ij``, ``Im_F_ij``)."""


def write_bemio_qtf(path: str | Path, qtf: np.ndarray, *, omega: np.ndarray, heading: np.ndarray) -> str:
    """Add a difference-frequency QTF to an existing BEMIO file, in WEC-Sim's layout.

    ``bodyK/hydro_coeffs/excitation/QTFK/Diff<dof>/`` (dof 1..6 of body K) holds ``PER_i``,
    ``PER_j`` (nq,) [s], in increasing omega, ``BETA_i``, ``BETA_j`` (nq,) [deg], and the full
    nq x nq matrix F(omega_row, omega_col) flattened column-major (MATLAB's ``F(:)``) as
    ``Re_F_ij``, ``Im_F_ij``, ``MOD_F_ij``, dimensional [N/m^2, N m/m^2], with ``PHS_F_ij``
    [deg]. This is what BEMIO's ``readWAMIT`` makes of a ``.12d`` (F = conj of WAMIT's value =
    simcat's T, so WEC-Sim's a_(l+nu) conj(a_l) F(l+nu, l) is simcat's sum). The pairs outside the
    strip are 0. ``readBEMIOH5`` reads ``Sum<dof>`` before ``Diff<dof>`` and without it reads
    no QTF, so ``Sum<dof>`` is written with zeros: simcat computes no sum-frequency QTF. WEC-Sim
    takes one heading: the QTF's first.

    Parameters
    ----------
    path : path
        A BEMIO file of the same database (:func:`simcat.io.bemio.write_bemio`).
    qtf : ndarray (nh, nq, nq, n) complex
        T [N/m^2, N m/m^2] about the points of the file (each body's centre of gravity), NaN
        outside the strip.
    omega : ndarray (nq,)
        [rad/s].
    heading : ndarray (nh,)
        [rad].

    Returns
    -------
    str
        A note naming the heading written (and those left out).
    """
    import h5py

    from ..conventions import heading_to_deg

    order = np.argsort(np.asarray(omega, dtype=float))
    per = 2 * np.pi / np.asarray(omega, dtype=float)[order]
    beta = heading_to_deg(np.asarray(heading, dtype=float))
    T = np.nan_to_num(np.asarray(qtf)[0][np.ix_(order, order)])                # (nq, nq, n)
    nq = len(per)
    with h5py.File(path, "a") as f:
        nbody = sum(1 for k in f if k.startswith("body"))
        for i in range(nbody):
            base = f"body{i + 1}/hydro_coeffs/excitation/QTF{i + 1}"
            if base in f:
                del f[base]
            for k in range(6):
                F = T[:, :, 6 * i + k].flatten(order="F")
                for kind, values in (("Diff", F), ("Sum", np.zeros_like(F))):
                    g = f.create_group(f"{base}/{kind}{k + 1}")
                    data = {"PER_i": per, "PER_j": per, "BETA_i": np.full(nq, beta[0]),
                            "BETA_j": np.full(nq, beta[0]), "MOD_F_ij": np.abs(values),
                            "PHS_F_ij": np.rad2deg(np.angle(values)), "Re_F_ij": values.real,
                            "Im_F_ij": values.imag}
                    for name in BEMIO_QTF_FIELDS:
                        g.create_dataset(name, data=data[name])
                    g.attrs["description"] = ("difference-frequency QTF, quadratic part (simcat)" if kind == "Diff"
                                              else "sum-frequency QTF: not computed by simcat, zeros")
    left = ", ".join(f"{b:g}" for b in beta[1:])
    return f"BEMIO QTF: heading {beta[0]:g} deg" + (f" (WEC-Sim takes one; left out: {left} deg)" if left else "")
