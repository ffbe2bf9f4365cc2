"""Reading a WAMIT run into a :class:`HydroDB` (:func:`read_wamit`; the formats: :mod:`simcat.io.wamit`).

"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import overload

import numpy as np

from ..hydro.database import HydroDB
from .common import (
    FormatError,
    ImportedDB,
    block_diag_transform,
    body_dof_names,
    check_body_names,
    default_bodies,
    mode_names,
    read_numeric_lines,
    warn,
)
from .wamit_inputs import find_file, gdf_header, read_cfg, read_out_like, read_pot, read_rho_frc
from .wamit_numeric import Dot1, read_dot1, read_dot3, read_hst

log = logging.getLogger(__name__)


def k_exponent(i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """k of rho L^k for radiation coefficients between local DOF indices i, j (0..5)."""
    return 3 + (i >= 3).astype(int) + (j >= 3).astype(int)


@dataclass
class _Run:
    """What the input-side files of a run give (or the defaults, with notes)."""

    folder: Path
    stem: str
    dot1: Path
    cfg: dict
    info: dict
    rho: float
    g: float
    ulen: float
    names: list[str]
    xbody: np.ndarray
    depth: float


def _locate(path: Path) -> tuple[Path, str, Path]:
    folder, stem = (path, None) if path.is_dir() else (path.parent, path.stem)
    if stem is None:
        ones = sorted(folder.glob("*.1"))
        if len(ones) != 1:
            raise FormatError(str(folder), "", f"holds {len(ones)} .1 files; name the one to read")
        stem = ones[0].stem
    dot1 = find_file(folder, stem, ".1")
    if dot1 is None:
        raise FormatError(str(folder / f"{stem}.1"), "", "no such file: a WAMIT import needs the .1")
    return folder, stem, dot1


def _run_inputs(path: Path, rho: float | None, g: float | None, ulen: float | None,
                notes: list[str]) -> _Run:
    """rho, g, ULEN, bodies and depth from ``.cfg``, ``.pot``, ``.frc``, ``.mmx``/``.out``, ``.gdf``."""
    folder, stem, dot1 = _locate(path)
    cfg_path = find_file(folder, stem, ".cfg")
    cfg = read_cfg(cfg_path) if cfg_path else {}
    pot_path = find_file(folder, stem, ".pot")
    pot = read_pot(pot_path) if pot_path else None
    info: dict = {}
    for ext in (".mmx", ".out"):  # the .mmx first; either has g, ULEN, volumes, mass matrices
        p = find_file(folder, stem, ext)
        if p is not None:
            for key, value in read_out_like(p).items():
                if value is not None and not (isinstance(value, list) and not value) and key not in info:
                    info[key] = value
                    info[f"{key}_file"] = p
    g = info.get("g") if g is None else g
    ulen = info.get("ulen") if ulen is None else ulen
    if (g is None or ulen is None) and pot is not None:
        for name in pot["gdf"]:
            stem_g = Path(name.replace("\\", "/")).stem
            hdr = next((h for h in (gdf_header(folder / f"{stem_g}{e}") for e in (".gdf", ".GDF")) if h), None)
            if hdr:
                ulen = hdr[0] if ulen is None else ulen
                g = hdr[1] if g is None else g
                break
    if g is None:
        g = 9.80665
        warn(notes, f"{dot1}: no .out/.mmx/.gdf gives gravity; using g = {g}")
    if ulen is None:
        ulen = 1.0
        warn(notes, f"{dot1}: no .out/.mmx/.gdf gives ULEN; using 1 m")
    frc = find_file(folder, stem, ".frc")
    rho = (read_rho_frc(frc, cfg) if frc else None) if rho is None else rho
    if rho is None:
        raise FormatError(str(dot1), "rho", "WAMIT outputs are divided by rho and no .frc (IALTFRC=2) "
                          "gives it: give rho (the case's environment.rho)")
    if pot is not None:
        names = check_body_names(pot["names"], file=str(pot_path), key="body file names")
        xbody, depth = pot["xbody"], pot["depth"]
    else:
        nbody = int(cfg.get("NBODY", 1))
        names = [f"body{k + 1}" for k in range(nbody)]
        xbody, depth = np.zeros((nbody, 4)), np.inf
        warn(notes, f"{dot1}: no .pot; bodies at the origin, infinite depth")
    return _Run(folder=folder, stem=stem, dot1=dot1, cfg=cfg, info=info, rho=float(rho), g=float(g),
                ulen=float(ulen), names=names, xbody=xbody, depth=depth)


def _modes(run: _Run, drop_modes: bool, notes: list[str]) -> tuple[list[int], int, np.ndarray]:
    """(NEWMDS per body kept, number of modes in the files, indices of the kept modes)."""
    nbody = len(run.names)
    cfg = run.cfg
    newmds = [int(cfg.get(f"NEWMDS({k + 1})", cfg.get("NEWMDS", 0) if nbody == 1 else 0))
              for k in range(nbody)]
    nmode = sum(6 + m for m in newmds)
    rows, _ = read_numeric_lines(run.dot1, ncols=(4, 5))
    nfile = int(rows[:, 1:3].max())
    if nfile != nmode:
        if nbody == 1 and nfile > 6:
            newmds = [nfile - 6]
            nmode = nfile
        else:
            raise FormatError(str(run.dot1), "mode indices", f"go up to {nfile} but {nbody} bodies with "
                              f"NEWMDS {newmds} make {nmode} modes")
    kept = np.concatenate([np.arange(6) + sum(6 + m for m in newmds[:k]) for k in range(nbody)])
    if sum(newmds) and drop_modes:
        warn(notes, f"{run.dot1}: dropped {sum(newmds)} generalised mode(s) (NEWMDS {newmds}) as asked "
             "(drop_modes): the rigid problem with those modes clamped")
        newmds = [0] * nbody
    elif sum(newmds):
        kept = np.arange(nmode)
        if run.ulen != 1.0:
            raise FormatError(str(run.dot1), "ULEN", "generalised modes with ULEN != 1: the length-scale "
                              "exponent of a mode depends on how its shape is normalised; give the run "
                              "with ULEN = 1", run.ulen)
    return newmds, nmode, kept


def _excitation(run: _Run, nmode: int, dot1: Dot1, kept: np.ndarray, scale_f: np.ndarray,
                notes: list[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None]:
    """(heading [deg], excitation, Froude-Krylov or None, diffraction or None), dimensional, simcat's
    time convention."""
    def read(ext: str) -> tuple[np.ndarray, np.ndarray] | None:
        p = find_file(run.folder, run.stem, ext)
        if p is None:
            return None
        beta, fbar = read_dot3(p, nmode, dot1.periods)
        return beta, np.conj(fbar[:, :, kept]) * scale_f

    exc = read(".3") or read(".2")
    fk, sc = read(".3fk"), read(".3sc")
    if exc is None:
        if fk is not None and sc is not None:
            exc = (fk[0], fk[1] + sc[1])
        else:
            warn(notes, f"{run.dot1}: no .3/.2 excitation file; excitation set to zero at heading 0")
            exc = (np.zeros(1), np.zeros((1, len(dot1.omega), len(kept)), complex))
    for ext, part in ((".3fk", fk), (".3sc", sc)):
        if part is not None and not np.array_equal(part[0], exc[0]):
            raise FormatError(str(run.folder / f"{run.stem}{ext}"), "BETA",
                              "headings differ from the .3 file's", part[0])
    return exc[0], exc[1], None if fk is None else fk[1], None if sc is None else sc[1]


def _body_matrices(run: _Run, newmds: list[int], k: np.ndarray, dropped: bool, notes: list[str]
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(mass matrix, external stiffness, external damping or None) of every body, dimensional, in
    the body frames: from the ``.mmx``/``.out`` external matrices (IALTFRC = 2, dimensional) or
    the ``.mmx``'s MASS/RHO (IALTFRC = 1, times rho L^k)."""
    nbody = len(run.names)
    ndof = sum(6 + m for m in newmds)
    mats = {key: np.zeros((ndof, ndof)) for key in ("mass", "stiffness", "damping")}
    starts = np.cumsum([0] + [6 + m for m in newmds])
    external = run.info.get("external", [])
    normalised = run.info.get("mass", [])
    if external and len(external) != nbody:
        raise FormatError(str(run.info["external_file"]), "External force matrices",
                          f"{len(external)} blocks for {nbody} bodies")
    source = "external" if external else "mass" if len(normalised) == nbody else None
    if source is None:
        warn(notes, f"{run.dot1}: no .mmx/.out mass matrices; mass matrix set to zero (give a case)")
        return mats["mass"], mats["stiffness"], None
    for b in range(nbody):
        size = 6 + newmds[b]
        sl = slice(starts[b], starts[b] + size)
        blocks = external[b] if source == "external" else {"mass": normalised[b]}
        for key, m in blocks.items():
            if len(m) > size and not dropped:
                raise FormatError(str(run.info[f"{source}_file"]), f"body {b + 1} {key} matrix",
                                  f"is {len(m)} x {len(m)}; the body has {size} modes (6 + NEWMDS)")
            m = m[:size, :size]
            if source == "mass":
                m = m * run.rho * run.ulen ** k[sl, sl][:len(m), :len(m)]
            mats[key][sl, sl][:len(m), :len(m)] = m
            if newmds[b] and len(m) < size and key == "mass":
                warn(notes, f"{run.dot1}: the .mmx/.out gives no mass of body {b + 1}'s generalised "
                     "modes; set to zero (give them in the case: bodies.modes)")
    return mats["mass"], mats["stiffness"], mats["damping"] if np.any(mats["damping"]) else None


def _frames(run: _Run, newmds: list[int]) -> tuple[list[np.ndarray], np.ndarray]:
    """Per body the 6x6 turn by PHIBODY, and the block-diagonal transform to the global axes."""
    blocks = []
    for b in range(len(run.names)):
        c, s = np.cos(np.deg2rad(run.xbody[b, 3])), np.sin(np.deg2rad(run.xbody[b, 3]))
        r = np.eye(6)
        r[:2, :2] = r[3:5, 3:5] = [[c, -s], [s, c]]
        blocks.append(r)
    return blocks, block_diag_transform(blocks, default_bodies(run.names, modes=[mode_names(m) for m in newmds]))


def _bodies(run: _Run, blocks: list[np.ndarray], newmds: list[int], mass: np.ndarray) -> tuple:
    """The :class:`BodyInfo` of each body: XBODY the reference point, the ``.mmx``/``.out``'s
    centres (body frame) turned to the global axes and moved, volumes, masses."""
    nbody = len(run.names)
    ref = run.xbody[:, :3] * 1.0
    info = run.info

    def centres(key: str) -> list[np.ndarray] | None:
        if len(info.get(key, [])) != nbody:
            return None
        return [ref[b] + blocks[b][:3, :3] @ np.asarray(info[key][b], dtype=float) for b in range(nbody)]

    vol = info.get("volume") if len(info.get("volume", [])) == nbody else None
    starts = np.cumsum([0] + [6 + m for m in newmds])
    return default_bodies(run.names, reference_points=ref, centers_of_gravity=centres("cog"),
                          centers_of_buoyancy=centres("cob"), volumes=vol,
                          masses=[mass[starts[b], starts[b]] for b in range(nbody)],
                          modes=[mode_names(m) for m in newmds])


def read_wamit(path: str | Path, *, rho: float | None = None, g: float | None = None,
               ulen: float | None = None, drop_modes: bool = False) -> ImportedDB:
    """Read a WAMIT run from any of its files (``.1``, ``.out``, ``.pot``) or its folder.

    Parameters
    ----------
    path : path
        A file of the run; its stem names the others (``cubes.1`` -> ``cubes.3``, ``cubes.pot``).
    rho : float, optional
        Water density [kg/m^3]; required unless the ``.frc`` gives RHO.
    g, ulen : float, optional
        Gravity [m/s^2] and WAMIT's length scale [m], when no ``.out``/``.mmx``/``.gdf`` gives them.
    drop_modes : bool
        Leave the generalised modes (NEWMDS) out: their rows and columns removed, the rigid
        bodies' problem with those modes clamped. By default they are kept, after each body's
        six, as ``<body>.mode7``, ``<body>.mode8``, ... (WAMIT's indices).

    Returns
    -------
    ImportedDB
        The database (external stiffness added to C, external damping in
        :attr:`HydroDB.external_damping`), A(0), the ``.4`` motions and the notes.
    """
    notes: list[str] = []
    run = _run_inputs(Path(path), rho, g, ulen, notes)
    rho, g, ulen = run.rho, run.g, run.ulen
    nbody = len(run.names)
    newmds, nmode, kept = _modes(run, drop_modes, notes)
    dot1 = read_dot1(run.dot1, nmode, int(run.cfg.get("IPEROUT", 1)))
    sel = np.ix_(kept, kept)
    # a generalised mode scales as a translation (ULEN = 1 is required for them above)
    local = np.concatenate([np.r_[np.arange(6), np.zeros(m, int)] for m in newmds])
    k = k_exponent(local[:, None], local[None, :])
    scale_a = rho * ulen ** k
    omega = dot1.omega
    A = dot1.added_mass[:, sel[0], sel[1]] * scale_a
    B = dot1.damping[:, sel[0], sel[1]] * scale_a * omega[:, None, None]
    A0 = None if dot1.added_mass_zero is None else dot1.added_mass_zero[sel] * scale_a
    Ainf = None if dot1.added_mass_inf is None else dot1.added_mass_inf[sel] * scale_a
    scale_f = rho * g * ulen ** np.where(local < 3, 2, 3)
    heading_deg, exc, fk, sc = _excitation(run, nmode, dot1, kept, scale_f, notes)
    hst = find_file(run.folder, run.stem, ".hst")
    if hst is not None:
        C = read_hst(hst, nmode)[sel] * rho * g * ulen ** (k - 1)
    else:
        C = np.zeros((len(local), len(local)))
        warn(notes, f"{run.dot1}: no .hst; hydrostatic stiffness set to zero")
    mass, c_ext, b_ext = _body_matrices(run, newmds, k, bool(drop_modes and len(kept) < nmode), notes)
    C = C + c_ext
    if np.any(c_ext) or b_ext is not None:
        notes.append(f"{run.info['external_file']}: external stiffness added to the hydrostatic C; "
                     "external damping kept as hydro/external_damping (added to B_v once)")
    blocks, t = _frames(run, newmds)
    turned = not np.allclose(t, np.eye(len(local)))

    @overload
    def glob_m(a: np.ndarray) -> np.ndarray: ...
    @overload
    def glob_m(a: None) -> None: ...
    def glob_m(a: np.ndarray | None) -> np.ndarray | None:
        return a if a is None or not turned else t @ a @ t.T

    @overload
    def glob_f(f: np.ndarray) -> np.ndarray: ...
    @overload
    def glob_f(f: None) -> None: ...
    def glob_f(f: np.ndarray | None) -> np.ndarray | None:
        return f if f is None or not turned else f @ t.T

    bodies = _bodies(run, blocks, newmds, mass)
    db = HydroDB(dof_names=body_dof_names(bodies), bodies=bodies, omega=omega,
                 heading=np.deg2rad(heading_deg), added_mass=glob_m(A), radiation_damping=glob_m(B),
                 excitation_force=glob_f(exc), hydrostatic_stiffness=glob_m(C), mass_matrix=glob_m(mass),
                 added_mass_inf=glob_m(Ainf), froude_krylov_force=glob_f(fk), diffraction_force=glob_f(sc),
                 external_damping=glob_m(b_ext), water_depth=run.depth, rho=rho, g=g)
    rao = None
    dot4 = find_file(run.folder, run.stem, ".4")
    if dot4 is not None:
        beta4, xibar = read_dot3(dot4, nmode, dot1.periods)
        if not np.array_equal(beta4, heading_deg):
            raise FormatError(str(dot4), "BETA", "headings differ from the excitation's", beta4)
        rao = glob_f(np.conj(xibar[:, :, kept]) / ulen ** np.where(local < 3, 0, 1))
    from .qtf import wamit_second_order  # .7/.8/.9 mean drift and .12d QTF, where present

    mean, qtf, second = wamit_second_order(run.folder, run.stem, omega=omega, heading=db.heading,
                                           rigid_index=db.rigid_index, n_dof=db.n_dof, rho=rho, g=g,
                                           ulen=ulen, nbody=nbody,
                                           periods=dot1.periods if run.cfg.get("IPEROUT", "1") == "1" else None)
    notes += second
    if mean is not None:
        db = db.replace(imported_mean_drift=glob_f(mean))
    if qtf is not None:
        db = db.replace(qtf_omega=qtf[0], qtf_heading=qtf[1], qtf=glob_f(qtf[2]))
    return ImportedDB(db=db, added_mass_zero=glob_m(A0), motion_rao=rao, source_format="wamit",
                      notes=tuple(notes))
