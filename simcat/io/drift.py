"""Mean drift in and out: WAMIT ``.7``/``.8``/``.9`` and BEMIO ``mean_drift`` datasets.

WAMIT (ULEN = 1 here, IPEROUT = 1): one line per period, heading pair and mode,
``PER BETA1 BETA2 I Mod Pha Re Im`` with the drift per unit amplitude squared made
nondimensional as Fbar = F / (rho g L^m), m = 1 for forces and 2 for moments (the mean drift is
real: Pha 0 or 180 deg, Im 0, the time convention does not touch it); BETA1 = BETA2 (one
heading; bidirectional lines are left out with a note, as are lines with a negative mode index,
WAMIT's components in the body's moving frame, which OpenFAST's ``WAMIT2.f90`` also skips).
``.9`` is pressure integration (all 6N modes), ``.7`` control surface (6N modes),
``.8`` momentum conservation: modes 1, 2, 6 of all bodies together (simcat's far field, yaw
about the global z axis).

BEMIO (WEC-Sim's ``readBEMIOH5``): ``bodyK/hydro_coeffs/mean_drift/<method>/val`` per body, h5py
shape (6, nb, nw) (MATLAB's (nw, nb, 6) reversed on disk, as ``excitation/re``), normalised by
rho g like the excitation (WEC-Sim's ``normalizeBEM``), ``<method>`` one of
``pressure_integration``, ``control_surface``, ``momentum_conservation`` (the last for a single
body only: its rows surge, sway, yaw; heave, roll, pitch zero).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from ..conventions import heading_to_deg, heading_to_rad
from .common import FormatError, check_cut_field, half_unit

WAMIT_EXTENSIONS = {"control_surface": ".7", "far_field": ".8", "pressure": ".9"}
BEMIO_METHODS = {"pressure": "pressure_integration", "control_surface": "control_surface",
                 "far_field": "momentum_conservation"}


def _exponent(modes: np.ndarray) -> np.ndarray:
    """m of rho g L^m for 1-based WAMIT mode numbers."""
    return np.where((modes - 1) % 6 < 3, 1, 2)


def write_wamit_drift(folder: str | Path, stem: str, *, omega: np.ndarray, heading: np.ndarray,
                      drift: dict[str, np.ndarray], rho: float, g: float) -> list[Path]:
    """Write mean drift as WAMIT ``.7``/``.8``/``.9`` files.

    Parameters
    ----------
    folder : path
    stem : str
        File stem (``stem.9``).
    omega : ndarray (nw,)
        [rad/s].
    heading : ndarray (nb,)
        [rad].
    drift : dict
        ``"pressure"`` and ``"control_surface"``: (nb, nw, n) [N/m^2, N m/m^2];
        ``"far_field"``: (nb, nw, 3) surge, sway, yaw of all bodies. Missing keys are skipped;
        NaN entries (a body without a control surface) are left out of the file.
    rho, g : float
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    per = 2 * np.pi / np.asarray(omega, dtype=float)
    beta = heading_to_deg(np.asarray(heading, dtype=float))
    out = []
    for kind, ext in WAMIT_EXTENSIONS.items():
        values = drift.get(kind)
        if values is None:
            continue
        values = np.asarray(values, dtype=float)
        modes = np.array([1, 2, 6]) if kind == "far_field" else np.arange(1, values.shape[2] + 1)
        scale = rho * g * 1.0 ** _exponent(modes)
        lines = []
        for w in np.argsort(per):
            for b in range(len(beta)):
                for c, mode in enumerate(modes):
                    f = values[b, w, c]
                    if not np.isfinite(f):
                        continue
                    fbar = f / scale[c]
                    lines.append(f"{per[w]:14.6E}{beta[b]:14.6E}{beta[b]:14.6E}{mode:6d}"
                                 f"{abs(fbar):14.6E}{0.0 if fbar >= 0 else 180.0:14.6E}"
                                 f"{fbar:14.6E}{0.0:14.6E}")
        path = folder / f"{stem}{ext}"
        path.write_text("\n".join(lines) + "\n")
        out.append(path)
    return out


@dataclass(frozen=True)
class WamitDrift:
    """A WAMIT ``.7``/``.8``/``.9`` file read (:func:`read_wamit_drift_table`).

    Attributes
    ----------
    omega : ndarray (nw,)
        [rad/s], increasing.
    heading : ndarray (nb,)
        [rad], in the file's order.
    modes : ndarray (m,)
        1-based WAMIT mode numbers present.
    drift : ndarray (nb, nw, m)
        [N/m^2, N m/m^2].
    period, period_half_unit : ndarray (nw,)
        PER as printed [s] and half a unit in its last printed digit, per omega.
    period_line : ndarray (nw,) int
        The first line of each period.
    """

    omega: np.ndarray
    heading: np.ndarray
    modes: np.ndarray
    drift: np.ndarray
    period: np.ndarray
    period_half_unit: np.ndarray
    period_line: np.ndarray


def read_wamit_drift(path: str | Path, *, rho: float, g: float, ulen: float = 1.0,
                     notes: list[str] | None = None
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(omega, heading, modes, drift) of :func:`read_wamit_drift_table`."""
    t = read_wamit_drift_table(path, rho=rho, g=g, ulen=ulen, notes=notes)
    return t.omega, t.heading, t.modes, t.drift


def read_wamit_drift_table(path: str | Path, *, rho: float, g: float, ulen: float = 1.0,
                           notes: list[str] | None = None) -> WamitDrift:
    """Read a WAMIT ``.7``/``.8``/``.9`` file.

    Read as OpenFAST HydroDyn's ``WAMIT2.f90`` reads them, but never with a traceback: lines
    with a negative mode index (WAMIT's components in the body's moving frame) are left out, as
    are bidirectional lines (BETA1 != BETA2: simcat keeps unidirectional seas), each with a
    note in ``notes`` naming how many lines and the first. A last line cut inside a number is
    refused (:func:`simcat.io.common.check_cut_field`).

    Parameters
    ----------
    path : path
    rho, g : float
        [kg/m^3], [m/s^2].
    ulen : float
        WAMIT's ULEN [m].
    notes : list of str, optional
        Receives what was left out.

    Returns
    -------
    WamitDrift
        The drift is 0 where a mode is absent for a (period, heading) (WAMIT lists only
        non-negligible entries).
    """
    path = Path(path)
    file = str(path)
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
                raise FormatError(file, f"line {k + 1}", "is not a row of numbers", line.strip()) from None
            continue  # a header line
        if len(vals) != 8:
            raise FormatError(file, f"line {k + 1}", "expected PER BETA1 BETA2 I Mod Pha Re Im",
                              line.strip())
        if not all(np.isfinite(vals)):
            raise FormatError(file, f"line {k + 1}", "holds a non-finite number", line.strip())
        rows.append(vals + [k + 1, half_unit(parts[0])])
        tokens.append(parts)
    if not rows:
        raise FormatError(file, "", "holds no drift lines")
    check_cut_field(file, int(rows[-1][8]), tokens[-1], tokens[-2] if len(tokens) > 1 else [])
    data = np.array(rows)
    keep = _left_out(data, data[:, 3] < 0, file, "with a negative mode index (components in the body's "
                     "moving frame, which simcat does not model)", notes)
    keep &= _left_out(data, np.abs(data[:, 1] - data[:, 2]) > 1e-6, file, "bidirectional (BETA1 != BETA2; "
                      "simcat reads unidirectional seas)", notes)
    data = data[keep]
    if not len(data):
        raise FormatError(file, "", "holds no unidirectional lines with positive mode indices")
    if np.any(data[:, 3] == 0) or np.any(data[:, 3] != np.round(data[:, 3])):
        k = int(np.argmax((data[:, 3] == 0) | (data[:, 3] != np.round(data[:, 3]))))
        raise FormatError(file, f"line {int(data[k, 8])}", "mode index I must be a non-zero integer",
                          data[k, 3])
    # headings in the file's order (the run's), periods and modes sorted
    per, modes = np.unique(data[:, 0]), np.unique(data[:, 3]).astype(int)
    beta = np.array(list(dict.fromkeys(np.round(data[:, 1], 6).tolist())))
    if np.any(per <= 0):
        raise FormatError(file, "PER", "must be positive periods (IPEROUT = 1)", per.min())
    omega = np.sort(2 * np.pi / per)
    out = np.zeros((len(beta), len(omega), len(modes)))
    half, line_no = np.zeros(len(omega)), np.zeros(len(omega), int)
    for p, b1, _, mode, _, _, re, _, n, h in data[::-1]:
        w = int(np.argmin(np.abs(omega - 2 * np.pi / p)))
        b = int(np.argmin(np.abs(beta - b1)))
        c = int(np.searchsorted(modes, int(mode)))
        out[b, w, c] = re * rho * g * ulen ** _exponent(np.array([int(mode)]))[0]
        half[w], line_no[w] = max(half[w], h), int(n)
    return WamitDrift(omega=omega, heading=heading_to_rad(beta), modes=modes, drift=out,
                      period=per[::-1], period_half_unit=half, period_line=line_no)


def _left_out(data: np.ndarray, drop: np.ndarray, file: str, what: str, notes: list[str] | None
              ) -> np.ndarray:
    """~drop, with a note naming how many lines were left out and the first."""
    if drop.any():
        message = (f"{file}: {int(drop.sum())} line(s) {what} left out (the first: line "
                   f"{int(data[np.argmax(drop), 8])})")
        if notes is not None:
            notes.append(message)
    return ~drop


def write_bemio_drift(path: str | Path, drift: dict[str, np.ndarray], *, rho: float, g: float) -> None:
    """Add ``mean_drift`` datasets to an existing BEMIO file (written by :func:`simcat.hydro.
    io_bemio.write_bemio` for the same database: same bodies, frequencies, headings)."""
    with h5py.File(path, "a") as f:
        nbody = sum(1 for k in f if k.startswith("body"))
        for kind, method in BEMIO_METHODS.items():
            values = drift.get(kind)
            if values is None:
                continue
            values = np.asarray(values, dtype=float)
            if kind == "far_field":
                if nbody != 1:
                    continue    # BEMIO's momentum conservation is per body: one body only
                full = np.zeros(values.shape[:2] + (6,))
                full[..., [0, 1, 5]] = values
                values = full
            for i in range(nbody):
                key = f"body{i + 1}/hydro_coeffs/mean_drift/{method}/val"
                if key in f:
                    del f[key]
                block = np.transpose(values[:, :, 6 * i:6 * i + 6], (2, 0, 1)) / (rho * g)
                ds = f.create_dataset(key, data=block)
                ds.attrs["description"] = f"Mean drift force ({method.replace('_', ' ')}), normalized by rho*g"
                ds.attrs["units"] = "m, m^2 (per unit wave amplitude squared, / rho g)"


def read_bemio_drift(path: str | Path) -> dict[str, np.ndarray]:
    """The ``mean_drift`` datasets of a BEMIO file: method -> (nb, nw, 6N) [N/m^2, N m/m^2]
    (keys ``"pressure"``, ``"control_surface"``, ``"far_field"``; absent ones left out)."""
    out: dict[str, np.ndarray] = {}
    with h5py.File(path, "r") as f:
        rho = float(np.ravel(f["simulation_parameters/rho"][()])[0])
        g = float(np.ravel(f["simulation_parameters/g"][()])[0])
        bodies = sorted((k for k in f if k.startswith("body")), key=lambda k: int(k[4:]))
        for kind, method in BEMIO_METHODS.items():
            blocks = []
            for b in bodies:
                key = f"{b}/hydro_coeffs/mean_drift/{method}/val"
                if key not in f:
                    break
                blocks.append(np.transpose(f[key][()], (1, 2, 0)) * rho * g)
            if blocks and len(blocks) == len(bodies):
                out[kind] = np.concatenate(blocks, axis=2)
    return out
