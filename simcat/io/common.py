"""What every reader and writer of a foreign hydrodynamic format shares.

- :class:`FormatError`: a malformed, truncated or mislabelled file, naming the file and the
  line or field.
- :class:`ImportedDB`: a :class:`HydroDB` with what some formats hold beside it (the
  zero-frequency added mass, motion RAOs, notes on what was dropped or defaulted).
- Small helpers: numeric tables read line by line, per-body index maps, a change of the
  reference point of the coefficients (for comparing codes that chose different points).
"""

from __future__ import annotations

import dataclasses
import logging
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..conventions import dof_names, point_transform
from ..errors import CaseError
from ..hydro.database import BodyInfo, HydroDB

log = logging.getLogger(__name__)


def plain(value: Any) -> Any:
    """``value`` with numpy scalars and arrays made Python numbers and lists, so that a message
    prints ``3.15``, not ``np.float64(3.15)``."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return type(value)(plain(v) for v in value)
    return value


class FormatError(CaseError):
    """A hydrodynamic database file that cannot be read as what it claims to be.

    ``key`` is ``"line N"`` for text formats, or the dataset/variable name for HDF5/netCDF.
    The value is shown as plain numbers (:func:`plain`).
    """

    def __init__(self, file: str, key: str, message: str, value: Any = CaseError._NO_VALUE) -> None:
        super().__init__(file, key, message, plain(value))


@dataclass(frozen=True)
class ImportedDB:
    """A database read from another code's files.

    Attributes
    ----------
    db : HydroDB
    added_mass_zero : ndarray (n, n) or None
        A(omega = 0) where the file gives it (WAMIT PER = -1) [kg, kg m, kg m^2].
    motion_rao : ndarray (nb, nw, n) complex or None
        Motion per unit wave amplitude [m/m, rad/m] where the file gives it (WAMIT .4).
    irf_time, irf : ndarray (nt,), (nt, n, n) or None
        Radiation impulse response K(t) [s], [N/m, N, N m] where the file gives it (BEMIO).
    source_format : str
    notes : tuple of str
        What the reader defaulted or dropped (also logged as warnings).
    """

    db: HydroDB
    added_mass_zero: np.ndarray | None = None
    motion_rao: np.ndarray | None = None
    irf_time: np.ndarray | None = None
    irf: np.ndarray | None = None
    source_format: str = ""
    notes: tuple[str, ...] = ()


_FIELD = re.compile(r"^[-+]?(\d*)(\.(\d*))?(?:[EeDd]([-+]?)(\d+))?$")


def _field_shape(token: str) -> tuple[int, int] | None:
    """(fraction digits, exponent digits or -1) of a real field as printed; None for an integer
    field (no decimal point) or what is not a number."""
    m = _FIELD.match(token)
    if m is None or m.group(2) is None:
        return None
    return len(m.group(3) or ""), len(m.group(5)) if m.group(5) is not None else -1


def half_unit(token: str) -> float:
    """Half a unit in the last printed digit of a number as written (``0.315000E+01`` ->
    5e-6, ``3.150001E+00`` -> 5e-7, ``3`` -> 0.5): the rounding a value read from it carries."""
    m = _FIELD.match(token.strip())
    if m is None:
        return 0.0
    decimals = len(m.group(3) or "")
    exponent = int((m.group(4) or "") + m.group(5)) if m.group(5) is not None else 0
    return 0.5 * 10.0 ** (exponent - decimals)


def check_cut_field(file: str, line: int, last: Sequence[str], previous: Sequence[str]) -> None:
    """Refuse a file's last line whose number was cut inside its field.

    A writer of these tables prints every real field of a column in one format (WAMIT
    ``E14.6``): a last-line field with fewer fraction or exponent digits than the same field of
    the line before (``3.359`` where ``3.359112E+04`` was written) is the end of a cut file,
    read as a smaller valid number if it were not refused.
    """
    for k, (a, b) in enumerate(zip(last, previous, strict=False)):
        ref, got = _field_shape(b), _field_shape(a)
        if ref is None:
            continue
        if got is None or got[0] < ref[0] or got[1] < ref[1]:
            raise FormatError(file, f"line {line}", f"field {k + 1} {a!r} is shorter than its column's "
                              f"format (the line before prints {b!r}): the file is cut inside a number "
                              "(truncated?)")


@dataclass(frozen=True)
class NumericTable:
    """The rows of numbers of a text table (:func:`read_numeric_table`).

    Attributes
    ----------
    rows : ndarray (m, max(ncols))
        Missing trailing columns are NaN.
    lines : ndarray (m,) int
        1-based line number of each row, for error messages.
    first_half_unit : ndarray (m,)
        Half a unit in the last printed digit of each row's first number (:func:`half_unit`),
        in that number's own unit: the tolerance to which it matches a value of another file.
    """

    rows: np.ndarray
    lines: np.ndarray
    first_half_unit: np.ndarray


def read_numeric_table(path: Path, *, ncols: Sequence[int], header: bool = True) -> NumericTable:
    """Rows of numbers of a text file, each row checked for its number of columns, the last
    row for a number cut inside its field (:func:`check_cut_field`).

    Parameters
    ----------
    path : Path
    ncols : sequence of int
        The allowed counts of numbers per line (e.g. ``(4, 5)`` for a WAMIT ``.1``).
    header : bool
        Allow non-numeric lines before the first numeric one (WAMIT ``NUMHDR=1``).
    """
    width = max(ncols)
    rows, numbers, first = [], [], []
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise FormatError(str(path), "", f"cannot be read: {exc.strerror}") from None
    seen_numbers = False
    last: tuple[int, list[str]] | None = None
    previous: list[str] = []
    halves: dict[str, float] = {}
    for i, line in enumerate(text.splitlines(), start=1):
        parts = line.split()
        if not parts:
            continue
        try:
            values = [float(p) for p in parts] if "D" not in line and "d" not in line else \
                [float(p.replace("D", "E").replace("d", "e")) for p in parts]
        except ValueError:
            if header and not seen_numbers:
                continue
            raise FormatError(str(path), f"line {i}", "is not a row of numbers", line.strip()) from None
        if len(values) not in ncols:
            raise FormatError(str(path), f"line {i}",
                              f"has {len(values)} numbers, expected {' or '.join(map(str, ncols))}",
                              line.strip())
        seen_numbers = True
        rows.append(values + [np.nan] * (width - len(values)))
        numbers.append(i)
        h = halves.get(parts[0])
        if h is None:
            h = halves[parts[0]] = half_unit(parts[0])
        first.append(h)
        previous = last[1] if last is not None else []
        last = (i, parts)
    if not rows or last is None:
        raise FormatError(str(path), "", "holds no numeric data")
    check_cut_field(str(path), last[0], last[1], previous)
    table = np.array(rows, dtype=float)
    bad = ~np.all(np.isfinite(table) | np.isnan(table) & (np.arange(width) >= min(ncols)), axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise FormatError(str(path), f"line {numbers[k]}", "holds a non-finite number",
                          text.splitlines()[numbers[k] - 1].strip())
    return NumericTable(table, np.array(numbers, dtype=int), np.array(first))


def read_numeric_lines(path: Path, *, ncols: Sequence[int], header: bool = True
                       ) -> tuple[np.ndarray, np.ndarray]:
    """(rows, line numbers) of :func:`read_numeric_table`."""
    table = read_numeric_table(path, ncols=ncols, header=header)
    return table.rows, table.lines


def rigid_dof_names(body_names: Sequence[str]) -> tuple[str, ...]:
    """``<body>.<dof>`` for six rigid DOFs per body, body-major."""
    return tuple(name for b in body_names for name in dof_names(b))


def body_dof_names(bodies: Sequence[BodyInfo]) -> tuple[str, ...]:
    """``<body>.<dof>`` for each body's six rigid DOFs and then its generalised modes."""
    return tuple(name for b in bodies for name in (*dof_names(b.name), *(f"{b.name}.{m}" for m in b.modes)))


def mode_names(count: int) -> tuple[str, ...]:
    """Default names of ``count`` generalised modes: ``mode7``, ``mode8``, ... (WAMIT's indices)."""
    return tuple(f"mode{7 + k}" for k in range(count))


def default_bodies(names: Sequence[str], *, reference_points: ArrayLike | None = None,
                   centers_of_gravity: ArrayLike | None = None,
                   centers_of_buoyancy: ArrayLike | None = None,
                   volumes: ArrayLike | None = None,
                   masses: ArrayLike | None = None,
                   modes: Sequence[Sequence[str]] | None = None) -> tuple[BodyInfo, ...]:
    """:class:`BodyInfo` of each body, zeros where the format gives nothing."""
    nbody = len(names)
    z3 = np.zeros((nbody, 3))
    ref = z3 if reference_points is None else np.asarray(reference_points, dtype=float)
    cog = ref if centers_of_gravity is None else np.asarray(centers_of_gravity, dtype=float)
    cob = ref if centers_of_buoyancy is None else np.asarray(centers_of_buoyancy, dtype=float)
    vol = np.zeros(nbody) if volumes is None else np.asarray(volumes, dtype=float)
    mass = np.zeros(nbody) if masses is None else np.asarray(masses, dtype=float)
    return tuple(BodyInfo(name=str(n), reference_point=ref[k].copy(), center_of_gravity=cog[k].copy(),
                          center_of_buoyancy=cob[k].copy(), volume=float(vol[k]), mass=float(mass[k]),
                          hulls=(str(n),), modes=tuple(modes[k]) if modes is not None else ())
                 for k, n in enumerate(names))


def check_body_names(names: Sequence[str], *, file: str, key: str) -> list[str]:
    """Body names usable in DOF names (no '.', '/', spaces; unique)."""
    out = []
    for n in names:
        clean = str(n).strip().replace(" ", "_").replace(".", "_").replace("/", "_")
        if not clean:
            raise FormatError(file, key, "an empty body name", n)
        out.append(clean)
    if len(set(out)) != len(out):
        raise FormatError(file, key, "body names are not unique", out)
    return out


def block_diag_transform(blocks: Sequence[np.ndarray], bodies: Sequence[BodyInfo] | None = None
                         ) -> np.ndarray:
    """Block-diagonal matrix of per-body 6x6 blocks; with ``bodies``, an identity block for
    each body's generalised modes after its six (a rigid change of point or axes leaves a
    mode's amplitude as it is)."""
    parts = []
    for k, b in enumerate(blocks):
        parts.append(np.asarray(b, dtype=float))
        if bodies is not None and bodies[k].modes:
            parts.append(np.eye(len(bodies[k].modes)))
    n = sum(len(p) for p in parts)
    t = np.zeros((n, n))
    start = 0
    for p in parts:
        t[start:start + len(p), start:start + len(p)] = p
        start += len(p)
    return t


def change_reference_points(db: HydroDB, reference_points: np.ndarray) -> HydroDB:
    """The same coefficients about other reference points (global frame [m]).

    With X_old = P X_new, P the per-body :func:`~simcat.conventions.point_transform` of
    (r_old - r_new), forces transform as F_new = P^T F_old and the added mass, damping and mass
    matrix (and an external damping) as P^T M P. The hydrostatic stiffness is left as it is (it is not a tensor under a
    change of point: the gravity moment adds terms); say so where it matters.
    """
    new = np.asarray(reference_points, dtype=float).reshape(len(db.bodies), 3)
    p = block_diag_transform([point_transform(b.reference_point - new[k])
                              for k, b in enumerate(db.bodies)], db.bodies)

    def mat(a: np.ndarray | None) -> np.ndarray | None:
        return None if a is None else p.T @ a @ p

    def force(f: np.ndarray | None) -> np.ndarray | None:
        return None if f is None else f @ p

    bodies = tuple(dataclasses.replace(b, reference_point=new[k].copy()) for k, b in enumerate(db.bodies))
    return db.replace(bodies=bodies, added_mass=p.T @ db.added_mass @ p,
                      radiation_damping=p.T @ db.radiation_damping @ p,
                      excitation_force=force(db.excitation_force),
                      froude_krylov_force=force(db.froude_krylov_force),
                      diffraction_force=force(db.diffraction_force),
                      added_mass_inf=mat(db.added_mass_inf), mass_matrix=p.T @ db.mass_matrix @ p,
                      external_damping=mat(db.external_damping))


def rotate_frame(db: HydroDB, angle: float) -> HydroDB:
    """The same database seen from a global frame turned by ``-angle`` [rad] about z.

    A point at (x, y) in the old frame sits at R(-angle) (x, y) in the new one, vectors and DOFs
    turn alike, and a heading beta becomes beta - angle. Used to compare runs that placed the
    same bodies along different axes.
    """
    c, s = np.cos(-angle), np.sin(-angle)
    r3 = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    r6 = np.zeros((6, 6))
    r6[:3, :3] = r3
    r6[3:, 3:] = r3
    t = block_diag_transform([r6] * len(db.bodies), db.bodies)

    def mat(a: np.ndarray | None) -> np.ndarray | None:
        return None if a is None else t @ a @ t.T

    def force(f: np.ndarray | None) -> np.ndarray | None:
        return None if f is None else f @ t.T

    bodies = tuple(dataclasses.replace(b, reference_point=r3 @ b.reference_point,
                                       center_of_gravity=r3 @ b.center_of_gravity,
                                       center_of_buoyancy=r3 @ b.center_of_buoyancy) for b in db.bodies)
    return db.replace(bodies=bodies, heading=db.heading - angle, added_mass=t @ db.added_mass @ t.T,
                      radiation_damping=t @ db.radiation_damping @ t.T,
                      excitation_force=force(db.excitation_force),
                      froude_krylov_force=force(db.froude_krylov_force),
                      diffraction_force=force(db.diffraction_force),
                      added_mass_inf=mat(db.added_mass_inf),
                      hydrostatic_stiffness=t @ db.hydrostatic_stiffness @ t.T,
                      mass_matrix=t @ db.mass_matrix @ t.T, external_damping=mat(db.external_damping))


def sort_by_omega(omega: np.ndarray, *arrays_w_first: np.ndarray | None,
                  heading_major: Sequence[np.ndarray | None] = ()) -> tuple:
    """Sort frequency-dependent arrays by increasing omega; refuse repeated frequencies."""
    order = np.argsort(omega, kind="stable")
    if np.any(np.diff(omega[order]) <= 0):
        raise ValueError("repeated frequency")
    out_w = [None if a is None else a[order] for a in arrays_w_first]
    out_b = [None if a is None else a[:, order] for a in heading_major]
    return (omega[order], *out_w, *out_b)


def warn(notes: list[str], message: str) -> None:
    """Log a warning and keep it as a note of the import."""
    log.warning(message)
    notes.append(message)
