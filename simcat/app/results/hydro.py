"""The hydrodynamic database in the results file: ``dof_names``, ``hydro/`` (with ``hydro/drift/``)
and ``bodies/`` of the root or of a configuration's group.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from ...conventions import heading_to_deg, heading_to_rad
from ...errors import ResultsError
from ...hydro.database import BodyInfo, HydroDB
from ...hydro.drift import DriftOperator
from ...hydro.qtf import QTFOperator
from ...io.common import ImportedDB
from .h5 import read_strings, replace_group, write_dataset

_HYDRO_UNITS = {
    "added_mass": "kg, kg m, kg m^2 (by DOF pair)",
    "radiation_damping": "kg/s, kg m/s, kg m^2/s (by DOF pair)",
    "added_mass_inf": "kg, kg m, kg m^2 (by DOF pair)",
    "excitation_force": "N/m, N m/m (per unit wave amplitude)",
    "froude_krylov_force": "N/m, N m/m (per unit wave amplitude)",
    "diffraction_force": "N/m, N m/m (per unit wave amplitude)",
    "hydrostatic_stiffness": "N/m, N, N m/rad (by DOF pair)",
    "mass_matrix": "kg, kg m, kg m^2 (by DOF pair)",
    "external_damping": "kg/s, kg m/s, kg m^2/s (by DOF pair; constant, imported)",
}


def write_hydrodb(root: h5py.Group, db: HydroDB, *, key: str | None = None) -> None:
    """Write ``db`` into a results file group (``dof_names``, ``hydro/``, ``bodies/``).

    Parameters
    ----------
    root : h5py.Group
        Usually the file itself; a configuration's group for secondary configurations.
    db : HydroDB
    key : str, optional
        The hash of the BEM inputs, stored as ``hydro.attrs["input_hash"]`` for reuse.
    """
    write_dataset(root, "dof_names", list(db.dof_names), "")
    hydro = replace_group(root, "hydro")
    hydro.attrs["water_depth"] = db.water_depth
    hydro.attrs["rho"] = db.rho
    hydro.attrs["g"] = db.g
    if key is not None:
        hydro.attrs["input_hash"] = key
    if db.gap_lid_epsilon is not None:
        hydro.attrs["gap_lid_epsilon"] = db.gap_lid_epsilon
    write_dataset(hydro, "omega", db.omega, "rad/s")
    write_dataset(hydro, "heading", heading_to_deg(db.heading), "deg")
    for name, units in _HYDRO_UNITS.items():
        value = getattr(db, name)
        if value is not None:
            write_dataset(hydro, name, value, units)
    if db.probe_positions is not None:
        write_dataset(hydro, "probe_positions", db.probe_positions, "m")
        write_dataset(hydro, "probe_names", list(db.probe_names), "")
        write_dataset(hydro, "radiation_elevation", db.radiation_elevation,
                      "m/m, m/rad (per unit motion amplitude of each DOF)")
        write_dataset(hydro, "diffraction_elevation", db.diffraction_elevation,
                      "m/m (incident + diffracted, per unit wave amplitude)")
    if db.drift is not None:
        write_drift_operator(hydro, db.drift)
    if db.qtf_operator is not None:
        write_qtf_operator(hydro, db.qtf_operator)
    if db.imported_mean_drift is not None:
        write_dataset(hydro, "imported_mean_drift", db.imported_mean_drift,
                      "N/m^2, N m/m^2 (per unit wave amplitude squared; imported)")
    if db.qtf is not None and db.qtf_omega is not None and db.qtf_heading is not None:   # (HydroDB holds all three)
        write_dataset(hydro, "qtf_omega", db.qtf_omega, "rad/s")
        write_dataset(hydro, "qtf_heading", heading_to_deg(db.qtf_heading), "deg")
        # NaN (outside the strip) is stored as 0 with a mask: a stored database stays all finite
        given = np.all(np.isfinite(db.qtf), axis=3)
        write_dataset(hydro, "qtf", np.where(given[..., None], db.qtf, 0.0),
                      "N/m^2, N m/m^2 (difference-frequency QTF T(omega_i, omega_j), exp(-i omega t))")
        write_dataset(hydro, "qtf_given", given.astype(np.uint8), "1 where the pair is given (the strip)")
    bodies = replace_group(root, "bodies")
    for i, b in enumerate(db.bodies):
        g = bodies.create_group(b.name)
        g.attrs["index"] = i
        write_dataset(g, "reference_point", b.reference_point, "m")
        write_dataset(g, "center_of_gravity", b.center_of_gravity, "m")
        write_dataset(g, "center_of_buoyancy", b.center_of_buoyancy, "m")
        write_dataset(g, "volume", b.volume, "m^3")
        write_dataset(g, "mass", b.mass, "kg")
        write_dataset(g, "hulls", list(b.hulls) or [b.name], "")
        if b.modes:
            write_dataset(g, "modes", list(b.modes), "")


def read_hydrodb(source: h5py.Group | str | Path, *, group: str = "/") -> HydroDB:
    """Read a :class:`HydroDB` written by :func:`write_hydrodb`.

    Parameters
    ----------
    source : h5py.Group or path
        An open file/group, or the path of a results file.
    group : str
        Group within the file that holds ``hydro/`` (default the root).
    """
    if not isinstance(source, h5py.Group):
        path = Path(source)
        if not path.is_file():
            raise ResultsError(f"{path}: no such results file")
        with h5py.File(path, "r") as f:
            return read_hydrodb(f, group=group)
    root = source[group]
    if "hydro" not in root or "dof_names" not in root:
        raise ResultsError(f"{source.file.filename}: no hydrodynamic database at {root.name!r}")
    h = root["hydro"]

    def opt(name: str) -> np.ndarray | None:
        return h[name][()] if name in h else None

    bodies = []
    for name in sorted(root["bodies"], key=lambda k: int(root["bodies"][k].attrs["index"])):
        g = root["bodies"][name]
        bodies.append(BodyInfo(name=name, reference_point=g["reference_point"][()],
                               center_of_gravity=g["center_of_gravity"][()],
                               center_of_buoyancy=g["center_of_buoyancy"][()],
                               volume=float(g["volume"][()]), mass=float(g["mass"][()]),
                               hulls=tuple(read_strings(g["hulls"])) if "hulls" in g else (name,),
                               modes=tuple(read_strings(g["modes"])) if "modes" in g else ()))
    return HydroDB(
        dof_names=tuple(read_strings(root["dof_names"])), bodies=tuple(bodies),
        omega=h["omega"][()], heading=heading_to_rad(h["heading"][()]),
        added_mass=h["added_mass"][()], radiation_damping=h["radiation_damping"][()],
        excitation_force=h["excitation_force"][()],
        hydrostatic_stiffness=h["hydrostatic_stiffness"][()], mass_matrix=h["mass_matrix"][()],
        added_mass_inf=opt("added_mass_inf"), froude_krylov_force=opt("froude_krylov_force"),
        diffraction_force=opt("diffraction_force"), external_damping=opt("external_damping"),
        water_depth=float(h.attrs.get("water_depth", np.inf)), rho=float(h.attrs.get("rho", 1025.0)),
        g=float(h.attrs.get("g", 9.81)),
        gap_lid_epsilon=float(h.attrs["gap_lid_epsilon"]) if "gap_lid_epsilon" in h.attrs else None,
        probe_positions=opt("probe_positions"),
        probe_names=tuple(read_strings(h["probe_names"])) if "probe_names" in h else (),
        radiation_elevation=opt("radiation_elevation"), diffraction_elevation=opt("diffraction_elevation"),
        drift=read_drift_operator(h), qtf_operator=read_qtf_operator(h), imported_mean_drift=opt("imported_mean_drift"),
        qtf_omega=opt("qtf_omega"),
        qtf_heading=heading_to_rad(h["qtf_heading"][()]) if "qtf_heading" in h else None,
        qtf=None if "qtf" not in h else np.where(h["qtf_given"][()].astype(bool)[..., None], h["qtf"][()],
                                                 np.nan + 0j))


def write_drift_operator(group: h5py.Group, operator: DriftOperator) -> None:
    """Write ``operator`` as ``group/drift/`` (replacing it)."""
    g = replace_group(group, "drift")
    write_dataset(g, "quadratic", operator.quadratic, "N/m^2, N m/m^2 per (1, X)^2")
    write_dataset(g, "theta", operator.theta, "rad")
    write_dataset(g, "kochin_diffraction", operator.kochin_diffraction, "m (Capytaine's Kochin function)")
    write_dataset(g, "kochin_radiation", operator.kochin_radiation, "m^2/s per m (Capytaine's)")
    write_dataset(g, "wavenumber", operator.wavenumber, "rad/m")
    if operator.control_surface is not None:
        write_dataset(g, "control_surface", operator.control_surface, "N/m^2, N m/m^2 per (1, X)^2")
    if operator.lid_force is not None:
        write_dataset(g, "lid_force", operator.lid_force,
                      "N/m^2, N m/m^2 per (1, X)^2 (the gap lid's force on the fluid: surge, sway, yaw)")


def write_qtf_operator(group: h5py.Group, operator: QTFOperator) -> None:
    """Write ``operator`` as ``group/qtf_operator/`` (replacing it)."""
    g = replace_group(group, "qtf_operator")
    g.attrs["strip"] = operator.strip
    write_dataset(g, "omega", operator.omega, "rad/s")
    write_dataset(g, "heading", heading_to_deg(operator.heading), "deg")
    write_dataset(g, "bilinear", operator.bilinear,
                  "N/m^2, N m/m^2 per (1, X(omega_j))^H (1, X(omega_i)); pair (i, i - d), 0 outside the strip")


def read_qtf_operator(group: h5py.Group) -> QTFOperator | None:
    """The operator stored under ``group/qtf_operator/``, or None."""
    if "qtf_operator" not in group:
        return None
    g = group["qtf_operator"]
    return QTFOperator(omega=g["omega"][()], heading=heading_to_rad(g["heading"][()]),
                       strip=float(g.attrs["strip"]), bilinear=g["bilinear"][()])


def read_drift_operator(group: h5py.Group) -> DriftOperator | None:
    """The operator stored under ``group/drift/``, or None."""
    if "drift" not in group:
        return None
    g = group["drift"]
    return DriftOperator(quadratic=g["quadratic"][()], theta=g["theta"][()],
                         kochin_diffraction=g["kochin_diffraction"][()],
                         kochin_radiation=g["kochin_radiation"][()], wavenumber=g["wavenumber"][()],
                         control_surface=g["control_surface"][()] if "control_surface" in g else None,
                         lid_force=g["lid_force"][()] if "lid_force" in g else None)


def write_imported_group(root: h5py.Group, imported: ImportedDB) -> None:
    """Write an import (database, and ``hydro/added_mass_zero``, ``hydro/motion_rao``,
    ``hydro.attrs["source_format"]``, ``hydro.attrs["import_notes"]`` where the format gives
    them) into the root group of a results file."""
    write_hydrodb(root, imported.db)
    h = root["hydro"]
    h.attrs["source_format"] = imported.source_format
    h.attrs["import_notes"] = "\n".join(imported.notes)
    if imported.added_mass_zero is not None:
        write_dataset(h, "added_mass_zero", imported.added_mass_zero, "kg, kg m, kg m^2 (by DOF pair)")
    if imported.motion_rao is not None:
        write_dataset(h, "motion_rao", imported.motion_rao, "m/m, rad/m (per unit wave amplitude)")


_ERROR_UNITS = {"added_mass": _HYDRO_UNITS["added_mass"], "radiation_damping": _HYDRO_UNITS["radiation_damping"],
                "excitation_force": _HYDRO_UNITS["excitation_force"]}


def write_errors(root: h5py.Group, errors: dict[str, np.ndarray], *, key: str, ratio: float,
                 order: float, safety: float) -> None:
    """Write the BEM error estimates as ``root/hydro/<quantity>_error`` (signed: ``safety``
    times the estimate of Q(h) - Q(0); :mod:`simcat.app.bem_error`), keyed by
    ``error_input_hash`` on ``hydro``, with the refinement ratio, order and safety factor."""
    hydro = root["hydro"]
    for name, value in errors.items():
        write_dataset(hydro, f"{name}_error", value,
                      _ERROR_UNITS[name] + f"; {safety:g} x the estimated error Q(h) - Q(0)")
    hydro.attrs["error_input_hash"] = key
    hydro.attrs["error_refinement"] = ratio
    hydro.attrs["error_assumed_order"] = order
    hydro.attrs["error_safety_factor"] = safety


def error_key_of(path: str | Path, group: str) -> str | None:
    """The ``error_input_hash`` of the errors stored beside ``group``'s database, or None."""
    path = Path(path)
    if not path.is_file():
        return None
    with h5py.File(path, "r") as f:
        h = f.get(f"{group.rstrip('/')}/hydro")
        if h is None or any(f"{q}_error" not in h for q in _ERROR_UNITS):
            return None
        return str(h.attrs.get("error_input_hash", "")) or None


def read_errors(root: h5py.Group) -> dict[str, np.ndarray] | None:
    """The error estimates stored beside ``root``'s database, or None."""
    h = root.get("hydro")
    if h is None or any(f"{q}_error" not in h for q in _ERROR_UNITS):
        return None
    return {q: h[f"{q}_error"][()] for q in _ERROR_UNITS}


def _relative(value: np.ndarray, error: np.ndarray, axis: tuple[int, ...], scale: np.ndarray) -> np.ndarray:
    """max |error| / max |value| over ``axis`` per entry; entries whose peak, made comparable
    by ``scale`` (1 for a translation, L^k for a rotation), is below 1 % of the largest are
    left out (NaN): a coefficient that is nearly zero (the roll damping of a vertical
    cylinder) has a large relative error that does not matter."""
    peak = np.max(np.abs(value), axis=axis)
    out = np.max(np.abs(error), axis=axis) / np.where(peak > 0, peak, 1.0)
    return np.where(peak * scale >= 1e-2 * np.max(peak * scale), out, np.nan)


def error_summary(root: h5py.Group) -> list[str]:
    """Lines for ``simcat info``: the largest relative error of A, B (diagonal entries) and F
    (each DOF) relative to the entry's peak over frequency, the DOF that has it, and the
    reciprocity asymmetry max |A - A^T| / max |A| (likewise B) as a cheap indicator."""
    errors = read_errors(root)
    if errors is None:
        return []
    h, names = root["hydro"], read_strings(root["dof_names"])
    # a rotation's coefficient compares with a translation's times L^2 (A, B) or L (F),
    # L = the cube root of the displaced volume
    volume = sum(float(b["volume"][()]) for b in root["bodies"].values()) if "bodies" in root else 1.0
    length = max(volume, 1e-9) ** (1 / 3)
    rotation = np.array([n.rsplit(".", 1)[-1] not in ("surge", "sway", "heave") for n in names])
    lines = []
    for q, sym in (("added_mass", "A"), ("radiation_damping", "B")):
        value = h[q][()]
        rel = _relative(np.diagonal(value, axis1=1, axis2=2), np.diagonal(errors[q], axis1=1, axis2=2), (0,),
                        np.where(rotation, length**-2, 1.0))
        i = int(np.nanargmax(rel))
        asym = np.max(np.abs(value - np.swapaxes(value, 1, 2))) / max(np.max(np.abs(value)), 1e-300)
        lines.append(f"    {q}_error: largest {100 * rel[i]:.2g} % of the peak ({names[i]}); "
                     f"reciprocity |{sym} - {sym}^T| {100 * asym:.2g} % of the peak")
    rel = _relative(h["excitation_force"][()], errors["excitation_force"], (0, 1),
                    np.where(rotation, 1 / length, 1.0))
    i = int(np.nanargmax(rel))
    lines.append(f"    excitation_force_error: largest {100 * rel[i]:.2g} % of the peak ({names[i]})")
    return lines
