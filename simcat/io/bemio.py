"""WEC-Sim BEMIO ``.h5`` files in and out.

BEMIO stores WAMIT's normalisation and time convention (Re{X exp(+i omega t)}):
A/rho, B/(rho omega), excitation/(rho g), C/(rho g), A(inf)/rho, the radiation impulse response
K(t)/rho; headings ``wave_dir`` in degrees, frequencies ``w`` in rad/s. Each body ``bodyK`` holds
its own rows: ``added_mass/all`` is seen by h5py as (6, 6N, nw) (MATLAB writes its (nw, 6N, 6)
array, dimensions reversed on disk), ``excitation/re`` as (6, nb, nw), ``inf_freq`` and
``linear_restoring_stiffness`` in natural (row, column) order.

BEMIO has no mass matrix and no reference point: the writer adds a ``simcat/`` group (ignored
by WEC-Sim) with them so that a round trip is whole; a foreign file without it gets the centre
of gravity as the reference point (WEC-Sim's own assumption) and a zero mass matrix.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
from numpy.typing import ArrayLike

from ..hydro.database import HydroDB
from .common import FormatError, ImportedDB, check_body_names, default_bodies, rigid_dof_names, warn


def _get(f: h5py.Group, key: str, file: str, *, shape: tuple | None = None) -> np.ndarray:
    if key not in f:
        raise FormatError(file, key, "is missing (not a BEMIO file, or truncated)")
    value = f[key][()]
    if isinstance(value, bytes):
        return np.array(value.decode())
    value = np.asarray(value)
    if shape is not None and value.shape != shape:
        raise FormatError(file, key, f"has shape {value.shape}, expected {shape}")
    if value.dtype.kind == "f" and not np.all(np.isfinite(value)):
        raise FormatError(file, key, "holds non-finite values")
    return value


def _text(f: h5py.Group, key: str, file: str) -> str:
    v = _get(f, key, file)
    v = v.ravel()[0] if v.shape else v[()]
    return v.decode() if isinstance(v, bytes) else str(v)


def _simulation_parameters(f: h5py.File, file: str) -> tuple[float, float, np.ndarray, np.ndarray, float]:
    """BEMIO's ``simulation_parameters``: rho [kg/m^3], g [m/s^2], omega [rad/s], the headings
    [deg] and the water depth [m] (inf for the text "infinite"); a Froude-scaled file is refused."""
    sp = "simulation_parameters"
    rho = float(_get(f, f"{sp}/rho", file).ravel()[0])
    g = float(_get(f, f"{sp}/g", file).ravel()[0])
    omega = _get(f, f"{sp}/w", file).ravel().astype(float)
    heading_deg = _get(f, f"{sp}/wave_dir", file).ravel().astype(float)
    scaled = _get(f, f"{sp}/scaled", file).ravel()[0] if f"{sp}/scaled" in f else 0
    if scaled:
        raise FormatError(file, f"{sp}/scaled", "scaled (Froude-scaled) files are not read", scaled)
    wd = f[f"{sp}/water_depth"][()] if f"{sp}/water_depth" in f else b"infinite"
    if isinstance(wd, bytes | str) or (isinstance(wd, np.ndarray) and wd.dtype.kind in "SOU"):
        depth = np.inf
    else:
        depth = float(np.asarray(wd).ravel()[0])
    return rho, g, omega, heading_deg, depth


def read_bemio(path: str | Path) -> ImportedDB:
    """Read a BEMIO ``.h5`` (as written by WEC-Sim's ``writeBEMIOH5`` or :func:`write_bemio`)."""
    path = Path(path)
    file = str(path)
    notes: list[str] = []
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise FormatError(file, "", f"is not an HDF5 file ({exc})") from None
    with f:
        rho, g, omega, heading_deg, depth = _simulation_parameters(f, file)
        keys = sorted((k for k in f if k.startswith("body") and k[4:].isdigit()), key=lambda k: int(k[4:]))
        if not keys:
            raise FormatError(file, "body1", "is missing: no bodies in the file")
        nbody, nw, nb = len(keys), len(omega), len(heading_deg)
        n = 6 * nbody
        names, cg, cb, vol = [], [], [], []
        A = np.zeros((nw, n, n))
        B = np.zeros((nw, n, n))
        Ainf = np.zeros((n, n))
        C = np.zeros((n, n))
        F = np.zeros((nb, nw, n), complex)
        parts: dict[str, np.ndarray | None] = {"froude-krylov": np.zeros((nb, nw, n), complex),
                                               "scattering": np.zeros((nb, nw, n), complex)}
        irf = None
        for k, key in enumerate(keys):
            p = f"{key}/properties"
            names.append(_text(f, f"{p}/name", file))
            dof = int(_get(f, f"{p}/dof", file).ravel()[0]) if f"{p}/dof" in f else 6
            if dof != 6:
                raise FormatError(file, f"{p}/dof", "only rigid bodies (6 DOFs) are read; generalised "
                                  "modes are not", dof)
            cg.append(_get(f, f"{p}/cg", file).ravel()[:3])
            cb.append(_get(f, f"{p}/cb", file).ravel()[:3])
            vol.append(float(_get(f, f"{p}/disp_vol", file).ravel()[0]))
            h = f"{key}/hydro_coeffs"
            rows = slice(6 * k, 6 * k + 6)
            A[:, rows, :] = np.moveaxis(_get(f, f"{h}/added_mass/all", file, shape=(6, n, nw)), 2, 0)
            B[:, rows, :] = np.moveaxis(_get(f, f"{h}/radiation_damping/all", file, shape=(6, n, nw)), 2, 0)
            Ainf[rows, :] = _get(f, f"{h}/added_mass/inf_freq", file, shape=(6, n))
            C[rows, rows] = _get(f, f"{h}/linear_restoring_stiffness", file, shape=(6, 6))
            re = _get(f, f"{h}/excitation/re", file, shape=(6, nb, nw))
            im = _get(f, f"{h}/excitation/im", file, shape=(6, nb, nw))
            F[:, :, rows] = np.transpose(re - 1j * im, (1, 2, 0))
            for part, part_force in parts.items():
                if part_force is None:
                    continue
                if f"{h}/excitation/{part}/re" in f:
                    pre = _get(f, f"{h}/excitation/{part}/re", file, shape=(6, nb, nw))
                    pim = _get(f, f"{h}/excitation/{part}/im", file, shape=(6, nb, nw))
                    part_force[:, :, rows] = np.transpose(pre - 1j * pim, (1, 2, 0))
                else:
                    parts[part] = None
            kkey = f"{h}/radiation_damping/impulse_response_fun/K"
            if kkey in f:
                kt = np.asarray(f[kkey][()])
                t = np.asarray(f[f"{h}/radiation_damping/impulse_response_fun/t"][()]).ravel()
                if kt.shape != (6, n, len(t)):
                    raise FormatError(file, kkey, f"has shape {kt.shape}, expected {(6, n, len(t))}")
                if irf is None:
                    irf = (t, np.zeros((len(t), n, n)))
                irf[1][:, rows, :] = np.moveaxis(kt, 2, 0) * rho
        extra = f["simcat"] if "simcat" in f else None
        names = check_body_names(names, file=file, key="bodyK/properties/name")
        if extra is not None:
            ref = np.asarray(extra["reference_point"][()], dtype=float)
            mass = np.asarray(extra["mass_matrix"][()], dtype=float)
            masses = np.asarray(extra["mass"][()], dtype=float)
            a0 = extra["added_mass_zero"][()] if "added_mass_zero" in extra else None
        else:
            ref = np.array(cg)
            mass = np.zeros((n, n))
            masses = None
            a0 = None
            warn(notes, f"{file}: BEMIO has no mass matrix or reference point; reference point = "
                 "centre of gravity, mass matrix zero (give a case)")
    bodies = default_bodies(names, reference_points=ref, centers_of_gravity=np.array(cg),
                            centers_of_buoyancy=np.array(cb), volumes=vol, masses=masses)
    scale = rho * omega[:, None, None]
    db = HydroDB(dof_names=rigid_dof_names(names), bodies=bodies, omega=omega,
                 heading=np.deg2rad(heading_deg), added_mass=A * rho, radiation_damping=B * scale,
                 excitation_force=F * rho * g, hydrostatic_stiffness=C * rho * g, mass_matrix=mass,
                 added_mass_inf=Ainf * rho,
                 froude_krylov_force=(None if parts["froude-krylov"] is None
                                      else parts["froude-krylov"] * rho * g),
                 diffraction_force=None if parts["scattering"] is None else parts["scattering"] * rho * g,
                 water_depth=depth, rho=rho, g=g)
    return ImportedDB(db=db, added_mass_zero=a0, source_format="bemio", notes=tuple(notes),
                      irf_time=None if irf is None else irf[0], irf=None if irf is None else irf[1])


def _ds(group: h5py.Group, name: str, data: ArrayLike, description: str, units: str) -> None:
    ds = group.create_dataset(name, data=np.asarray(data, dtype=float))
    ds.attrs["description"] = description
    ds.attrs["units"] = units


def _text_ds(group: h5py.Group, name: str, text: str) -> None:
    group.create_dataset(name, data=np.bytes_(text))


IRF_TIME = np.linspace(0.0, 100.0, 1001)   # BEMIO's radiationIRF defaults: tEnd = 100 s, nDt = 1001


def radiation_irf(db: HydroDB, timepts: np.ndarray = IRF_TIME) -> tuple[np.ndarray, np.ndarray]:
    """(t, K(t)) of the BEM: K(t) = (2/pi) int_0^inf B(omega) cos(omega t) d omega [s], [SI]
    (:func:`simcat.radiation.kernel.retardation_function`: B piecewise linear from B(0) = 0, a
    beta / omega^2 tail beyond the band)."""
    from ..radiation.kernel import retardation_function

    order = np.argsort(db.omega)
    t = np.asarray(timepts, float)
    return t, retardation_function(db.omega[order], db.radiation_damping[order], t)


def excitation_irf(db: HydroDB, *, t_end: float = 100.0, n_t: int = 1001, n_w: int = 1001
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """BEMIO's excitation impulse response (``excitationIRF``), normalised by rho g.

    f(t) = (1/pi) int_wmin^wmax (Re X cos(omega t) - Im X sin(omega t)) d omega, X = conj(F)/(rho g)
    (BEMIO's exp(+i omega t) coefficients) interpolated linearly onto ``n_w`` frequencies across
    the band, trapezoidal rule, t on [-t_end, t_end] (``n_t`` points): WEC-Sim's
    ``elevationImport`` convolves the wave elevation with f rho g.

    Returns
    -------
    (t, w, f)
        [s] (n_t,), [rad/s] (n_w,), f (n, nb, n_t) [N/(m s), ...]/(rho g).
    """
    order = np.argsort(db.omega)
    omega = db.omega[order]
    t = np.linspace(-t_end, t_end, n_t)
    w = np.linspace(omega[0], omega[-1], n_w)
    x = np.conj(db.excitation_force[:, order, :]) / (db.rho * db.g)           # (nb, nw, n)
    q = np.zeros(n_w)
    q[1:] += np.diff(w) / 2
    q[:-1] += np.diff(w) / 2
    cos, sin = np.cos(np.outer(w, t)), np.sin(np.outer(w, t))
    f = np.zeros((x.shape[2], x.shape[0], n_t))
    for b in range(x.shape[0]):
        re = np.array([np.interp(w, omega, x[b, :, i].real) for i in range(x.shape[2])]) * q
        im = np.array([np.interp(w, omega, x[b, :, i].imag) for i in range(x.shape[2])]) * q
        f[:, b, :] = (re @ cos - im @ sin) / np.pi
    return t, w, f


def write_bemio(db: HydroDB, path: str | Path, *, irf_time: np.ndarray | None = None,
                irf: np.ndarray | None = None, added_mass_zero: np.ndarray | None = None) -> Path:
    """Write ``db`` as a BEMIO ``.h5`` that WEC-Sim's ``readBEMIOH5`` reads.

    Parameters
    ----------
    db : HydroDB
    path : path
        The ``.h5`` file (overwritten).
    irf_time, irf : ndarray (nt,), (nt, n, n), optional
        Radiation impulse response K(t) [s], [N/m, ...] (the radiation stage's ``radiation/irf``);
        without, :func:`radiation_irf` of the BEM (WEC-Sim reads K(t) for every wave type with
        radiation memory, the state space too). The excitation IRF (``excitation/
        impulse_response_fun/f``, :func:`excitation_irf`) is always written.
    added_mass_zero : ndarray (n, n), optional
        Kept in the ``simcat/`` group only.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rho, g = db.rho, db.g
    if db.has_modes:
        raise ValueError("simcat writes BEMIO files of rigid bodies only (six DOFs a body); this database "
                         "has generalised modes: export it as WAMIT or Capytaine")
    if db.added_mass_inf is None:
        raise ValueError("BEMIO needs the infinite-frequency added mass (added_mass/inf_freq); "
                         "this database has none")
    if irf is None or irf_time is None:
        irf_time, irf = radiation_irf(db)
    ex_t, ex_w, ex_f = excitation_irf(db)
    with h5py.File(path, "w") as f:
        bem = f.create_group("bem_data")
        _text_ds(bem, "code", "simcat")
        sp = f.create_group("simulation_parameters")
        _ds(sp, "scaled", [[0.0]], "", "")
        _ds(sp, "g", [[g]], "Gravitational acceleration", "m/s^2")
        _ds(sp, "rho", [[rho]], "Water density", "kg/m^3")
        _ds(sp, "w", db.omega[:, None], "Wave frequencies", "rad/s")
        _ds(sp, "T", (2 * np.pi / db.omega)[:, None], "Wave periods", "s")
        _ds(sp, "wave_dir", np.rad2deg(db.heading)[:, None], "Wave direction", "deg")
        if np.isfinite(db.water_depth):
            _ds(sp, "water_depth", [[db.water_depth]], "Water depth", "m")
        else:
            _text_ds(sp, "water_depth", "infinite")
        for k, b in enumerate(db.bodies):
            rows = slice(6 * k, 6 * k + 6)
            p = f.create_group(f"body{k + 1}/properties")
            _text_ds(p, "name", b.name)
            _ds(p, "body_number", [[k + 1]], "Number of rigid body from the BEM simulation", "")
            _ds(p, "cb", b.center_of_buoyancy[:, None], "Center of buoyancy", "m")
            _ds(p, "cg", b.center_of_gravity[:, None], "Center of gravity", "m")
            _ds(p, "disp_vol", [[b.volume]], "Displaced volume", "m^3")
            _ds(p, "dof", [[6]], "Degrees of freedom", "")
            _ds(p, "dof_start", [[6 * k + 1]], "Degrees of freedom", "")
            _ds(p, "dof_end", [[6 * k + 6]], "Degrees of freedom", "")
            h = f.create_group(f"body{k + 1}/hydro_coeffs")
            _ds(h, "linear_restoring_stiffness", db.hydrostatic_stiffness[rows, rows] / (rho * g),
                "Hydrostatic stiffness matrix (normalized by rho*g)", "N/m")
            _ds(h, "added_mass/inf_freq", db.added_mass_inf[rows, :] / rho,
                "Infinite frequency added mass (normalized by rho)", "kg")
            _ds(h, "added_mass/all", np.moveaxis(db.added_mass[:, rows, :], 0, 2) / rho,
                "Added mass (normalized by rho)", "kg")
            _ds(h, "radiation_damping/all",
                np.moveaxis(db.radiation_damping[:, rows, :] / db.omega[:, None, None], 0, 2) / rho,
                "Radiation damping (normalized by rho*w)", "N-s/m")
            for sub, force in (("", db.excitation_force), ("froude-krylov/", db.froude_krylov_force),
                               ("scattering/", db.diffraction_force)):
                if force is None:
                    continue
                fw = np.transpose(np.conj(force[:, :, rows]), (2, 0, 1)) / (rho * g)
                what = {"": "excitation", "froude-krylov/": "Froude-Krylov", "scattering/": "scattering"}[sub]
                _ds(h, f"excitation/{sub}re", fw.real,
                    f"Real component of {what} force (normalized by rho*g)", "N")
                _ds(h, f"excitation/{sub}im", fw.imag, f"Imaginary component of {what} force "
                    "(normalized by rho*g)", "N")
                _ds(h, f"excitation/{sub}mag", np.abs(fw),
                    f"Magnitude of {what} force (normalized by rho*g)", "N")
                _ds(h, f"excitation/{sub}phase", np.angle(fw), f"Phase angle of {what} force", "rad")
            _ds(h, "radiation_damping/impulse_response_fun/K", np.moveaxis(irf[:, rows, :], 0, 2) / rho,
                "Impulse response function", "")
            _ds(h, "radiation_damping/impulse_response_fun/t", np.asarray(irf_time)[:, None],
                "Time vector for the impulse resonse function", "s")
            _ds(h, "radiation_damping/impulse_response_fun/w", db.omega[:, None],
                "Frequencies the impulse response function is computed from", "rad/s")
            _ds(h, "excitation/impulse_response_fun/f", ex_f[rows], "Impulse response function", "")
            _ds(h, "excitation/impulse_response_fun/t", ex_t[:, None],
                "Time vector for the impulse resonse function", "s")
            _ds(h, "excitation/impulse_response_fun/w", ex_w[:, None],
                "Interpolated frequencies used to compute the impulse response function", "rad/s")
        extra = f.create_group("simcat")
        extra.attrs["note"] = "simcat's body metadata; WEC-Sim ignores this group"
        extra.create_dataset("reference_point", data=np.array([b.reference_point for b in db.bodies]))
        extra.create_dataset("mass_matrix", data=db.mass_matrix)
        extra.create_dataset("mass", data=np.array([b.mass for b in db.bodies]))
        if added_mass_zero is not None:
            extra.create_dataset("added_mass_zero", data=added_mass_zero)
    return path
