"""WAMIT numeric output files in: ``.1``, ``.2``/``.3``/``.3fk``/``.3sc``/``.4``, ``.hst``.

Nondimensional values as printed, WAMIT's time convention; :mod:`simcat.io.wamit_read`
scales and conjugates. WAMIT writes only the entries it finds non-zero (an entry not written is
zero); what sparsity cannot explain is refused, naming the file and the line (module
:mod:`simcat.io.wamit`). The periods of the ``.3``-like files are matched to the ``.1``'s to
the precision both files print (:func:`match_periods`): ``3.150001E+00`` in the ``.1`` and
``0.315000E+01`` in the ``.3`` are one period.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .common import FormatError, read_numeric_table


@dataclass(frozen=True)
class Periods:
    """The finite periods of a ``.1`` as printed, in increasing omega.

    Attributes
    ----------
    file : str
    printed : ndarray (nw,)
        PER as written (s, rad/s or Hz by IPEROUT).
    half_unit : ndarray (nw,)
        Half a unit in its last printed digit, same unit.
    lines : ndarray (nw,) int
        The line of each period's first row.
    """

    file: str
    printed: np.ndarray
    half_unit: np.ndarray
    lines: np.ndarray


def match_periods(values: np.ndarray, half_unit: np.ndarray, lines: np.ndarray, file: str,
                  ref: Periods) -> np.ndarray:
    """For each printed period of ``file``, the index of the same period in ``ref``.

    Two printings of one period differ by at most the sum of their half units in the last
    printed digit: that is the tolerance. A period matching none is refused naming the file, the
    line, its value and the nearest period of the ``.1`` (its line); one matching two (printed
    too coarsely to tell them apart) is refused too.
    """
    unique, first, inverse = np.unique(values, return_index=True, return_inverse=True)
    half = np.zeros(len(unique))
    np.maximum.at(half, inverse, half_unit)
    d = np.abs(unique[:, None] - ref.printed[None, :])
    tol = (half[:, None] + ref.half_unit[None, :]) * (1 + 1e-9) + 1e-12 * np.abs(ref.printed)[None, :]
    within = d <= tol
    count = within.sum(axis=1)
    if (count == 0).any():
        u = int(np.argmax(count == 0))
        j = int(np.argmin(d[u]))
        raise FormatError(file, f"line {lines[first[u]]}", f"period {unique[u]:.7g} is not one of the .1's "
                          f"to the printed precision (nearest: {ref.printed[j]:.7g} at {ref.file} line "
                          f"{ref.lines[j]}, differing by {d[u, j]:.3g}, tolerance {tol[u, j]:.3g})")
    if (count > 1).any():
        u = int(np.argmax(count > 1))
        both = np.flatnonzero(within[u])[:2]
        raise FormatError(file, f"line {lines[first[u]]}", f"period {unique[u]:.7g} matches both "
                          f"{ref.printed[both[0]]:.7g} and {ref.printed[both[1]]:.7g} of {ref.file} "
                          "to its printed precision: printed too coarsely to tell")
    return np.argmax(within, axis=1)[inverse.ravel()]


def per_to_omega(per: np.ndarray, iperout: int, file: str) -> np.ndarray:
    """omega [rad/s] of printed PER values by IPEROUT (1 period [s], 2 omega, 3 Hz); NaN for PER <= 0."""
    if iperout == 1:
        with np.errstate(divide="ignore"):
            return np.where(per > 0, 2 * np.pi / np.where(per > 0, per, 1.0), np.nan)
    if iperout == 2:
        return per.copy()
    if iperout == 3:
        return 2 * np.pi * per
    raise FormatError(file, "IPEROUT", "(the run's .cfg) only 1 (period [s]), 2 (omega [rad/s]) "
                      "and 3 (frequency [Hz]) are read", iperout)


def _group_rows(rows: np.ndarray, lines: np.ndarray, file: str, key_cols: int
                ) -> tuple[np.ndarray, list[np.ndarray], list[np.ndarray]]:
    """Split rows into blocks of equal first column, in file order."""
    per = rows[:, 0]
    change = np.flatnonzero(np.diff(per) != 0) + 1
    starts = np.concatenate([[0], change])
    stops = np.concatenate([change, [len(per)]])
    values = per[starts]
    if len(np.unique(values)) != len(values):
        dup = next(v for v in values if np.count_nonzero(values == v) > 1)
        raise FormatError(file, f"line {lines[starts[list(values).index(dup)]]}",
                          "the rows of one period are not contiguous (period repeated)", dup)
    return values, [rows[a:b] for a, b in zip(starts, stops, strict=True)], \
        [lines[a:b] for a, b in zip(starts, stops, strict=True)]


# WAMIT writes only the entries it finds non-negligible: a missing (I, J) or (BETA, I) is zero.
# What sparsity cannot explain is damage: an entry given twice, a radiation entry (I, J) of size
# with no (J, I) (A and B are symmetric), an entry that every other period has but one period
# lacks (the tail of a truncated file), periods or headings that differ between the files.
_SYMMETRY_SIZE = 1e-3  # |X_IJ| / sqrt(|X_II X_JJ|) above which the missing (J, I) is damage


def _duplicates(keys: np.ndarray, lines: np.ndarray, file: str, what: str) -> None:
    _, first, counts = np.unique(keys, return_index=True, return_counts=True)
    if (counts > 1).any():
        k = first[np.argmax(counts > 1)]
        again = np.flatnonzero(keys == keys[k])[1]
        raise FormatError(file, f"line {lines[again]}", f"repeats the {what} of line {lines[k]}")


def _missing_everywhere_else(masks: list[np.ndarray], line_ranges: list[str], labels: list[str],
                             file: str, what: Callable[[tuple[int, ...]], str], *,
                             sizes: list[np.ndarray], last: int) -> None:
    """Refuse an entry absent from one block (in period order) that every other block (at
    least two) holds, where sparsity cannot explain it: the block is the file's last (its tail
    cut off), or the entry is of size (``sizes`` > _SYMMETRY_SIZE) at the neighbouring periods,
    where a WAMIT threshold could not have dropped it in between. A small entry missing at one
    period inside the file is a value that crossed zero there, and is read as zero."""
    if len(masks) < 3:
        return
    stack = np.array(masks)
    count = stack.sum(axis=0)
    for k, m in enumerate(stack):
        lost = ~m & (count == len(masks) - 1)
        if not lost.any():
            continue
        near = [sizes[j] for j in (k - 1, k + 1) if 0 <= j < len(sizes)]
        big = lost & (np.min(near, axis=0) > _SYMMETRY_SIZE) if k != last else lost
        if big.any():
            idx = tuple(int(x) for x in np.argwhere(big)[0])
            why = "the file's last period: its tail is cut off" if k == last else \
                "and is of size at the neighbouring periods"
            raise FormatError(file, line_ranges[k], f"{labels[k]} lacks {what(idx)}, which every other "
                              f"period has ({why}): a file WAMIT wrote sparse would not (truncated or "
                              "damaged?)")


def _relative(values: np.ndarray) -> np.ndarray:
    """|X_IJ| / sqrt(|X_II X_JJ|) (inf where the diagonal is zero and X_IJ is not)."""
    diag = np.abs(np.diagonal(values))
    scale = np.sqrt(np.outer(diag, diag))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(scale > 0, np.abs(values) / np.where(scale > 0, scale, 1), np.where(values != 0, np.inf, 0))


def _check_symmetric_set(mask: np.ndarray, values: np.ndarray, bl: np.ndarray, where: np.ndarray,
                         file: str, label: str) -> None:
    """A radiation entry (I, J) of size whose (J, I) is missing cannot come from sparsity."""
    lonely = mask & ~mask.T
    if not lonely.any():
        return
    diag = np.abs(np.diagonal(values))
    scale = np.sqrt(np.outer(diag, diag))
    big = lonely & (np.abs(values) > _SYMMETRY_SIZE * scale)
    if big.any():
        i, j = np.argwhere(big)[0]
        raise FormatError(file, f"line {bl[where[i, j]]}", f"{label}: I={i + 1}, J={j + 1} is given "
                          f"({values[i, j]:.6g}) but I={j + 1}, J={i + 1} is not; A and B are symmetric, "
                          "so this is not a sparse file's omission (truncated or damaged?)")


@dataclass(frozen=True)
class Dot1:
    """A ``.1`` read: nondimensional A, B per finite period (increasing omega), A(0), A(inf)."""

    omega: np.ndarray
    added_mass: np.ndarray
    damping: np.ndarray
    added_mass_zero: np.ndarray | None
    added_mass_inf: np.ndarray | None
    periods: Periods


def read_dot1(path: Path, nmode: int, iperout: int) -> Dot1:
    """A, B (nondimensional) per period; entries WAMIT did not write are zero."""
    file = str(path)
    per_to_omega(np.ones(1), iperout, file)     # an IPEROUT not read is named before any row
    table = read_numeric_table(path, ncols=(4, 5))
    rows, lines = table.rows, table.lines
    values, blocks, blines = _group_rows(rows, lines, file, 3)
    half = dict(zip(lines.tolist(), table.first_half_unit.tolist(), strict=True))
    omega, A, B, A0, Ainf = [], [], [], None, None
    masks, ranges, labels, sizes, first_line, printed = [], [], [], [], [], []
    for value, blk, bl in zip(values, blocks, blines, strict=True):
        i = blk[:, 1].astype(int) - 1
        j = blk[:, 2].astype(int) - 1
        bad = (i < 0) | (i >= nmode) | (j < 0) | (j >= nmode) | (blk[:, 1] != np.round(blk[:, 1])) \
            | (blk[:, 2] != np.round(blk[:, 2]))
        if bad.any():
            raise FormatError(file, f"line {bl[np.argmax(bad)]}", f"mode index outside 1..{nmode}",
                              blk[np.argmax(bad), 1:3].tolist())
        _duplicates(i * nmode + j, bl, file, f"entry (period {value:g}, I, J)")
        mask = np.zeros((nmode, nmode), bool)
        mask[i, j] = True
        where = np.zeros((nmode, nmode), int)
        where[i, j] = np.arange(len(blk))
        a = np.zeros((nmode, nmode))
        a[i, j] = blk[:, 3]
        label = f"period {value:g}"
        _check_symmetric_set(mask, a, bl, where, file, label)
        special = value in (-1.0, 0.0) if iperout == 1 else False
        if special:
            if value == -1.0:
                A0 = a
            else:
                Ainf = a
            continue
        if np.isnan(blk[:, 4]).any():
            line = f"line {bl[np.argmax(np.isnan(blk[:, 4]))]}"
            if iperout in (2, 3) and value in (-1.0, 0.0):   # the limits' rows as frequencies
                unit = "rad/s" if iperout == 2 else "Hz"
                raise FormatError(file, line, f"a row without Bbar at {value:g}: WAMIT writes those "
                                  "for the zero- and infinite-period limits (PER = -1, 0), which "
                                  f"are read as such with IPEROUT = 1, but the run's IPEROUT = "
                                  f"{iperout} (its .cfg) reads {value:g} as {unit}: check IPEROUT "
                                  "in the .cfg", value)
            raise FormatError(file, line, "a finite period needs both Abar and Bbar")
        b = np.zeros((nmode, nmode))
        b[i, j] = blk[:, 4]
        _check_symmetric_set(mask, b, bl, where, file, label)
        omega.append(per_to_omega(np.array([value]), iperout, file)[0])
        A.append(a)
        B.append(b)
        masks.append(mask)
        ranges.append(f"lines {bl[0]}-{bl[-1]}")
        labels.append(label)
        sizes.append(np.maximum(_relative(a), _relative(b)))
        first_line.append(bl[0])
        printed.append(value)
    if not omega:
        raise FormatError(file, "", "holds no finite period")
    order = np.argsort(omega)  # neighbours in frequency
    _missing_everywhere_else([masks[i] for i in order], [ranges[i] for i in order], [labels[i] for i in order],
                             file, lambda ij: f"the entry I={ij[0] + 1}, J={ij[1] + 1}",
                             sizes=[sizes[i] for i in order],
                             last=int(np.flatnonzero(order == int(np.argmax(first_line)))[0]))
    first = np.array(first_line)[order]
    periods = Periods(file=file, printed=np.array(printed)[order], lines=first,
                      half_unit=np.array([half[int(n)] for n in first]))
    return Dot1(omega=np.array(omega)[order], added_mass=np.array(A)[order], damping=np.array(B)[order],
                added_mass_zero=A0, added_mass_inf=Ainf, periods=periods)


def read_dot3(path: Path, nmode: int, ref: Periods) -> tuple[np.ndarray, np.ndarray]:
    """(heading [deg], Fbar (nb, nw, nmode) complex in WAMIT's convention) on the ``.1``'s periods.

    A (period, heading, mode) WAMIT did not write is zero; every period of ``ref`` (the
    ``.1``'s) must be there with the same headings, matched to the printed precision.
    """
    file = str(path)
    table = read_numeric_table(path, ncols=(7,))
    rows, lines = table.rows, table.lines
    beta = np.unique(rows[:, 1])
    nw = len(ref.printed)
    out = np.zeros((len(beta), nw, nmode), complex)
    iw = match_periods(rows[:, 0], table.first_half_unit, lines, file, ref)
    mode = rows[:, 2].astype(int) - 1
    if ((mode < 0) | (mode >= nmode) | (rows[:, 2] != np.round(rows[:, 2]))).any():
        k = int(np.argmax((mode < 0) | (mode >= nmode) | (rows[:, 2] != np.round(rows[:, 2]))))
        raise FormatError(file, f"line {lines[k]}", f"mode index outside 1..{nmode}", rows[k, 2])
    mod = np.hypot(rows[:, 5], rows[:, 6])
    # Mod is printed beside Re, Im: a mislabelled column order shows here.
    bad = np.abs(mod - rows[:, 3]) > 2e-5 * np.maximum(rows[:, 3], 1e-30) + 1e-12 * mod.max()
    if bad.any():
        k = int(np.argmax(bad))
        raise FormatError(file, f"line {lines[k]}", "Mod differs from |Re + i Im|: not a WAMIT "
                          "PER BETA I Mod Pha Re Im row", rows[k].tolist())
    ib = np.searchsorted(beta, rows[:, 1])
    _duplicates((ib * nw + iw) * nmode + mode, lines, file, "entry (period, heading, mode)")
    out[ib, iw, mode] = rows[:, 5] + 1j * rows[:, 6]
    given = np.zeros((len(beta), nw), bool)
    given[ib, iw] = True
    per_of = {int(f): rows[np.argmax(iw == f), 0] for f in np.unique(iw)}
    absent = np.flatnonzero(~given.any(axis=0))
    if absent.size:
        f = absent[0]
        k = int(np.argmin(np.abs(rows[:, 0] - ref.printed[f])))
        raise FormatError(file, "", f"has no rows at period {ref.printed[f]:.7g} ({ref.file} line "
                          f"{ref.lines[f]}): the periods of the two files differ (nearest here: "
                          f"{rows[k, 0]:.7g} at line {lines[k]})")
    if not given.all():
        b, f = np.argwhere(~given)[0]
        raise FormatError(file, "", f"lacks heading {beta[b]:g} deg at period {per_of[int(f)]:g} "
                          "(the other periods have it): truncated or damaged")
    # Per heading, a mode that every other period has but one period lacks is damage.
    has = np.zeros((len(beta), nw, nmode), bool)
    has[ib, iw, mode] = True
    lo = np.full((len(beta), nw), np.iinfo(np.int64).max)
    hi = np.zeros((len(beta), nw), np.int64)
    np.minimum.at(lo, (ib, iw), lines)
    np.maximum.at(hi, (ib, iw), lines)
    for b in range(len(beta)):
        peak = np.abs(out[b]).max(axis=0)  # per mode over the periods
        sizes = list(np.abs(out[b]) / np.where(peak > 0, peak, 1.0))
        _missing_everywhere_else(list(has[b]), [f"lines {lo[b, f]}-{hi[b, f]}" for f in range(nw)],
                                 [f"period {per_of[f]:g}, heading {beta[b]:g} deg," for f in range(nw)],
                                 file, lambda m: f"mode {m[0] + 1}", sizes=sizes, last=int(np.argmax(lo[b])))
    return beta, out


def read_hst(path: Path, nmode: int) -> np.ndarray:
    """Cbar; entries WAMIT did not write are zero (C need not be symmetric: the gravity terms)."""
    table = read_numeric_table(path, ncols=(3,))
    rows, lines = table.rows, table.lines
    c = np.zeros((nmode, nmode))
    i = rows[:, 0].astype(int) - 1
    j = rows[:, 1].astype(int) - 1
    bad = (i < 0) | (i >= nmode) | (j < 0) | (j >= nmode)
    if bad.any():
        raise FormatError(str(path), f"line {lines[np.argmax(bad)]}", f"mode index outside 1..{nmode}")
    _duplicates(i * nmode + j, lines, str(path), "entry (I, J)")
    c[i, j] = rows[:, 2]
    return c


