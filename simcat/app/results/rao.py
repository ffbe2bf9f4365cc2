"""The ``rao/`` group of the results file.

Layout (every dataset has a ``units`` attribute)::

    rao/omega                  (nw,)        rad/s
    rao/heading                (nb,)        deg
    rao/dof_names              (n,)
    rao/motion                 (nb, nw, n)  complex, m/m and rad/m
    rao/extra_damping          (n, n)       kg/s, kg m/s, kg m^2/s
    rao/connector_force        (nb, nw, m)  complex, N/m and N m/m
    rao/connector_force_names  (m,)
    rao/node_motion            (nb, nw, k)  complex, m/m and rad/m
    rao/node_names             (k,)
    rao/wave_elevation         (nb, nw, p)  complex, m/m   (with wave probes)
    rao/probe_positions        (p, 3)       m
    rao/probe_names            (p,)
    rao/relative_elevation     (nb, nw, q)  complex, m/m   (probes with relative_to:
                                            eta - vertical motion of the body point)
    rao/relative_probe_names   (q,)
    rao/relative_body_names    (q,)
    rao/relative_points        (q, 3)       m, global frame at rest
    rao/mean_drift             (nb, nw, n)  N/m^2 and N m/m^2 (one answer each body and DOF:
                                            control surface where it exists, pressure
                                            integration otherwise; attribute ``method`` (n,))
    rao/mean_drift_spread      (nb, nw, n)  N/m^2 and N m/m^2 (|control surface - pressure|,
                                            its uncertainty; NaN where one method only)
    rao/mean_drift_pressure    (nb, nw, n)  N/m^2 and N m/m^2 (pressure integration, each body)
    rao/mean_drift_far_field   (nb, nw, 3)  N/m^2 and N m/m^2 (far field, all bodies; NaN where
                                            kh < 2, attribute ``nan_reason``)
    rao/mean_drift_control_surface (nb, nw, n) N/m^2 and N m/m^2 (control surface, each body;
                                            NaN where it has none, attribute ``nan_reason``)
    (all optional: with the drift operator)
    rao/motion_error           (nb, nw, n)  complex, m/m and rad/m (``[mesh] error_estimate``:
                                            the BEM's error propagated to the motion; attrs
                                            input_hash)

The same group stands under ``configurations/<name>/`` for the case's other configurations and
under ``variants/<name>/`` for its variants.
"""

from __future__ import annotations

import h5py
import numpy as np

from ...conventions import heading_to_deg, heading_to_rad
from ...errors import ResultsError
from ...freqdomain.solve import RAOResult
from ...hydro.database import HydroDB
from ...hydro.drift import FAR_FIELD_NAN_REASON
from ...hydro.drift_control import NAN_REASON
from ...hydro.drift_direct import LID_NAN_REASON
from ...hydro.drift_modes import MODE_NAN_REASON
from .h5 import read_strings, replace_group, write_dataset
from .hydro import _relative, error_summary


def write_rao(root: h5py.Group, result: RAOResult) -> h5py.Group:
    """Write ``result`` as ``root/rao`` (replacing it) and return the group."""
    g = replace_group(root, "rao")
    g.attrs["time_convention"] = "x(t) = Re{X exp(-i omega t)}"
    g.attrs["phase_reference"] = "incident wave elevation at the global origin"
    write_dataset(g, "omega", result.omega, "rad/s")
    write_dataset(g, "heading", heading_to_deg(result.heading), "deg")
    write_dataset(g, "dof_names", list(result.dof_names), "")
    write_dataset(g, "motion", result.motion, "m/m, rad/m (by DOF)")
    write_dataset(g, "extra_damping", result.extra_damping, "kg/s, kg m/s, kg m^2/s (by DOF pair)")
    write_dataset(g, "connector_force", result.connector_force, "N/m, N m/m (by force name)")
    _names(g, "connector_force_names", result.connector_force_names)
    write_dataset(g, "node_motion", result.node_motion, "m/m, rad/m (by node name)")
    _names(g, "node_names", result.node_names)
    if result.wave_elevation is not None:
        write_dataset(g, "wave_elevation", result.wave_elevation,
                      "m/m (eta / wave amplitude; by heading, omega, probe)")
        write_dataset(g, "probe_positions", result.probe_positions, "m")
        _names(g, "probe_names", result.probe_names)
    if result.relative_elevation is not None:
        ds = write_dataset(g, "relative_elevation", result.relative_elevation,
                           "m/m (eta - vertical motion of the body point; by heading, omega, probe)")
        ds.attrs["sign"] = "positive when the water rises towards the point (the air gap shrinks)"
        _names(g, "relative_probe_names", result.relative_names)
        _names(g, "relative_body_names", result.relative_bodies)
        write_dataset(g, "relative_points", result.relative_points, "m")
    _write_drift(g, result)
    return g


def _write_drift(g: h5py.Group, result: RAOResult) -> None:
    per = "N/m^2, N m/m^2 per unit wave amplitude squared (by DOF"
    if result.mean_drift is not None:
        ds = write_dataset(g, "mean_drift", result.mean_drift, per + "; control surface where it exists)")
        ds.attrs["method"] = list(result.mean_drift_method)
        if np.isnan(result.mean_drift).any():
            ds.attrs["nan_reason"] = MODE_NAN_REASON
    if result.mean_drift_spread is not None:
        ds = write_dataset(g, "mean_drift_spread", result.mean_drift_spread,
                           per + "; |control surface - pressure integration|, the uncertainty)")
        ds.attrs["nan_reason"] = "NaN where one method only gives the DOF"
    if result.mean_drift_pressure is not None:
        ds = write_dataset(g, "mean_drift_pressure", result.mean_drift_pressure, per + "; pressure integration)")
        if np.isnan(result.mean_drift_pressure).any():
            ds.attrs["nan_reason"] = MODE_NAN_REASON
    if result.mean_drift_control_surface is not None:
        ds = write_dataset(g, "mean_drift_control_surface", result.mean_drift_control_surface,
                           per + "; control surface)")
        ds.attrs["nan_reason"] = (NAN_REASON + "; a body whose surface would reach another body has none; "
                                  + LID_NAN_REASON + "; " + MODE_NAN_REASON)
    if result.mean_drift_far_field is not None:
        ds = write_dataset(g, "mean_drift_far_field", result.mean_drift_far_field,
                           "N/m^2, N/m^2, N m/m^2 (surge, sway, yaw about global z; far field, all bodies)")
        ds.attrs["nan_reason"] = FAR_FIELD_NAN_REASON


def _names(g: h5py.Group, key: str, names: tuple[str, ...]) -> None:
    if names:
        write_dataset(g, key, list(names), "")
    else:
        ds = g.create_dataset(key, shape=(0,), dtype=h5py.string_dtype())
        ds.attrs["units"] = ""


def read_rao(root: h5py.Group) -> RAOResult:
    """Read the ``rao`` group under ``root`` (the file, a configuration or a variant group)."""
    if "rao" not in root:
        raise ResultsError(f"{root.file.filename}: no 'rao' group at {root.name!r}; run `simcat rao`")
    g = root["rao"]
    return RAOResult(dof_names=tuple(read_strings(g["dof_names"])), omega=g["omega"][()],
                     heading=heading_to_rad(g["heading"][()]), motion=g["motion"][()],
                     extra_damping=g["extra_damping"][()], connector_force=g["connector_force"][()],
                     connector_force_names=tuple(read_strings(g["connector_force_names"])),
                     node_motion=g["node_motion"][()], node_names=tuple(read_strings(g["node_names"])),
                     wave_elevation=g["wave_elevation"][()] if "wave_elevation" in g else None,
                     probe_positions=g["probe_positions"][()] if "probe_positions" in g else None,
                     probe_names=tuple(read_strings(g["probe_names"])) if "probe_names" in g else (),
                     relative_elevation=g["relative_elevation"][()] if "relative_elevation" in g else None,
                     relative_names=_strings(g, "relative_probe_names"),
                     relative_bodies=_strings(g, "relative_body_names"),
                     relative_points=g["relative_points"][()] if "relative_points" in g else None,
                     mean_drift=g["mean_drift"][()] if "mean_drift" in g else None,
                     mean_drift_far_field=g["mean_drift_far_field"][()] if "mean_drift_far_field" in g else None,
                     mean_drift_control_surface=(g["mean_drift_control_surface"][()]
                                                 if "mean_drift_control_surface" in g else None),
                     mean_drift_pressure=g["mean_drift_pressure"][()] if "mean_drift_pressure" in g else None,
                     mean_drift_spread=g["mean_drift_spread"][()] if "mean_drift_spread" in g else None,
                     mean_drift_method=(tuple(str(m) for m in g["mean_drift"].attrs["method"])
                                        if "mean_drift" in g and "method" in g["mean_drift"].attrs else ()))


def _strings(g: h5py.Group, key: str) -> tuple[str, ...]:
    return tuple(read_strings(g[key])) if key in g else ()


def drift_of_results(results: h5py.Group) -> dict[str, np.ndarray]:
    """The mean drift datasets of a results file's ``rao/`` group, by kind (empty without)."""
    out: dict[str, np.ndarray] = {}
    if "rao" not in results:
        return out
    g = results["rao"]
    for kind, key in (("pressure", "mean_drift_pressure"), ("control_surface", "mean_drift_control_surface"),
                      ("far_field", "mean_drift_far_field")):
        if key in g:
            out[kind] = g[key][()]
    return out


def qtf_of_results(results: h5py.Group, db: HydroDB) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The difference-frequency QTF to export (T (nh, nq, nq, n), omega [rad/s], heading [rad]):
    the imported one, else simcat's own operator (``hydro/qtf_operator``) with the RAO stage's
    motions (``rao/motion``), its diagonal ``rao/mean_drift`` where the file has it
    (:func:`simcat.hydro.qtf.qtf_matrix`); None without either."""
    if db.qtf is not None and db.qtf_omega is not None and db.qtf_heading is not None:
        return db.qtf, db.qtf_omega, db.qtf_heading
    if db.qtf_operator is None or "rao" not in results or "motion" not in results["rao"]:
        return None
    from ...hydro.qtf import qtf_matrix

    op = db.qtf_operator
    diagonal = results["rao/mean_drift"][()] if "mean_drift" in results["rao"] else None
    return qtf_matrix(op, results["rao/motion"][()], diagonal=diagonal), op.omega, op.heading



def write_motion_error(root: h5py.Group, error: np.ndarray, *, key: str) -> None:
    """Write ``root/rao/motion_error`` (nb, nw, n) complex [m/m, rad/m], the RAOs' error
    propagated from the BEM's (:func:`simcat.app.bem_error.motion_error`), keyed by ``key``
    (``input_hash``); ``root/rao`` must hold the RAOs it belongs to."""
    g = root["rao"]
    if error.shape != g["motion"].shape:
        raise ValueError(f"motion error of shape {error.shape} for RAOs of shape {g['motion'].shape}")
    ds = write_dataset(g, "motion_error", error, "m/m, rad/m (by DOF; estimated error of motion from the BEM's)")
    ds.attrs["input_hash"] = key


def motion_error_key_of(f: h5py.File, group: str) -> str | None:
    """The ``input_hash`` of ``group``'s stored ``rao/motion_error`` (``"/"``: the main
    configuration's, ``variants/<v>``: a variant's), or None."""
    ds = f.get(f"{group.rstrip('/')}/rao/motion_error")
    return None if ds is None else str(ds.attrs.get("input_hash", "")) or None


def _length(bodies: h5py.Group | None) -> float:
    """L [m], the cube root of the displaced volume of a database's bodies (1 m without)."""
    volume = sum(float(b["volume"][()]) for b in bodies.values()) if bodies is not None else 1.0
    return float(max(volume, 1e-9) ** (1 / 3))


def motion_error_summary(root: h5py.Group, length: float) -> list[str]:
    """The ``simcat info`` line of ``root/rao/motion_error``: its largest |dX| relative to the
    peak |X| of the same DOF over headings and frequencies, and the DOF that has it (a
    rotation's peak weighed by the arm ``length`` [m] when leaving out DOFs below 1 % of the
    largest, as in :func:`simcat.app.results.hydro.error_summary`); none without it."""
    g = root.get("rao")
    if g is None or "motion_error" not in g:
        return []
    names = read_strings(g["dof_names"])
    rotation = np.array([n.rsplit(".", 1)[-1] not in ("surge", "sway", "heave") for n in names])
    rel = _relative(g["motion"][()], g["motion_error"][()], (0, 1), np.where(rotation, length, 1.0))
    if not np.any(np.isfinite(rel)):
        return []
    i = int(np.nanargmax(rel))
    return [f"    motion_error: largest {100 * rel[i]:.2g} % of the peak ({names[i]})"]


def bem_error_lines(root: h5py.Group) -> list[str]:
    """``simcat info``'s BEM error lines of one database group: the coefficients'
    (:func:`~simcat.app.results.hydro.error_summary`) and its RAOs' (:func:`motion_error_summary`)."""
    return error_summary(root) + motion_error_summary(root, _length(root.get("bodies")))


def variant_error_lines(f: h5py.File) -> list[str]:
    """``simcat info``'s lines of each variant's ``variants/<v>/rao/motion_error`` (the arm L of
    the main configuration's bodies, whose database the variants share)."""
    lines = []
    for name, g in f.get("variants", {}).items():
        found = motion_error_summary(g, _length(f.get("bodies")))
        if found:
            lines += [f"  variant {name!r} (variants/{name}):", *found]
    return lines
