"""The figures of the frequency-domain stage (PNG, matplotlib's object API, no pyplot state).

What a reader of the seed expects (Ch. 3-4):

- ``added_mass_<hull>.png``, ``radiation_damping_<hull>.png``: diagonal terms and the
  sway-heave, heave-roll, pitch-yaw couplings of a hull in every configuration where it is a
  body of its own (single vs twin; seed Fig. 8-9), against omega [rad/s];
- ``excitation_<hull>_<heading>deg.png``: |F| per unit wave amplitude on the hull (Fig. 11);
- ``rao_<hull>_<heading>deg.png``: the hull's RAOs in every configuration (Fig. 12-14); in a
  configuration where the hull is part of a rigid group its motion is the group's moved to the
  hull's reference point;
- ``variants_<heading>deg.png``: RAOs of the plotted hulls for the free-floating bodies, the base
  case and every variant (Fig. 16-17);
- ``wave_elevation_<heading>deg.png``: |eta/a| at the wave probes against omega, for every
  configuration that has probes (each eps of a gap-lid sweep): the largest over the probes and
  the probe nearest the gap's centre (:mod:`simcat.hydro.gaplid`);
- ``relative_elevation_<heading>deg.png``: for each probe with ``relative_to`` (air gap), the
  relative elevation |r/a| = |eta - u_z|/a (solid) beside the elevation |eta/a| (dashed) and
  the body point's vertical motion |u_z/a| (dotted), a line colour per configuration.

With ``[mesh] error_estimate = true`` the coefficient, excitation, RAO and variant figures draw each curve
with its BEM error band, value +- the estimated error (``hydro/<quantity>_error``, ``rao/motion_error``,
``variants/<v>/rao/motion_error``; none for the free-floating line; :mod:`simcat.app.bem_error`),
shaded in the curve's colour; for a hull inside a rigid or hinged group the motion error is moved
to the hull like the motion (the map is linear).

Each eps of a gap-lid sweep is a configuration of its own (``twin_eps0p02``), so the
coefficient and RAO figures draw one line per eps beside the other configurations.

RAOs and excitation are drawn against the wave period [s], rotations in deg/m, as the seed does.
Every axis names its quantity and unit. A curve at most :data:`ZERO_BY_SYMMETRY` of the scale of
its kind (a coupling against sqrt(|X_ii| |X_jj|), a moment or rotation against the forces or
translations times the body's radius of gyration) is zero by symmetry, and is drawn as zero
rather than as its round-off noise blown up by the autoscale.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..case import Case
from ..conventions import RIGID_DOFS, heading_to_deg
from ..hydro.database import HydroDB
from ..hydro.modes import hull_shape
from .case import FrequencyDomainSpec
from .solve import RAOResult, move_motion

log = logging.getLogger(__name__)

_COUPLINGS = ((1, 2), (2, 3), (4, 5))   # sway-heave, heave-roll, pitch-yaw
_RAO_UNITS = ("m/m", "m/m", "m/m", "deg/m", "deg/m", "deg/m")
_FORCE_LABELS = ("|F| [N/m]", "|F| [N/m]", "|F| [N/m]", "|M| [N m/m]", "|M| [N m/m]", "|M| [N m/m]")

ZERO_BY_SYMMETRY = 1e-6
"""A curve whose largest value is at most this fraction of the scale of its kind is drawn as
zero (the BEM's round-off in a term the geometry makes zero is ~1e-12-1e-8 of it; a physical
coupling is >= 1e-3)."""


def _coefficient_unit(quantity: str, i: int, j: int) -> str:
    """Unit of entry (i, j) of a 6x6 block of added mass or radiation damping."""
    unit = ("kg", "kg m", "kg m^2")[(i >= 3) + (j >= 3)]
    return unit + ("/s" if quantity == "radiation_damping" else "")


def _arm(db: HydroDB, body: str) -> float:
    """The body's radius of gyration about its reference point [m] (>= 1 m): the arm that
    makes rotations (moments) comparable with translations (forces)."""
    s = db.body_slice(body)
    m = np.asarray(db.mass_matrix)[s, s]
    mass = float(m[0, 0])
    if not mass > 0:
        return 1.0
    return max(1.0, float(np.sqrt(np.max(np.diag(m)[3:]) / mass)))


def _hull_arm(dbs: dict[str, HydroDB], hull: str) -> float:
    """:func:`_arm` of ``hull`` in the first database where it is a body of its own (1 m if none)."""
    for db in dbs.values():
        if hull in db.body_names:
            return _arm(db, hull)
    return 1.0


def zero_by_symmetry(curves: np.ndarray, scale: np.ndarray | float) -> np.ndarray:
    """``curves`` (..., k) with each curve (last axis: the k terms) set to 0 where its largest
    |value| over the other axes is at most :data:`ZERO_BY_SYMMETRY` times ``scale`` (per term)."""
    out = np.array(curves, dtype=float, copy=True)
    peak = np.abs(out).reshape(-1, out.shape[-1]).max(axis=0)
    zero = peak <= ZERO_BY_SYMMETRY * np.broadcast_to(np.asarray(scale, dtype=float), peak.shape)
    out[..., zero] = 0.0
    return out


def _kind_scale(amplitude: np.ndarray, arm: float) -> np.ndarray:
    """Per term of six (translations/forces first): the largest of all six, rotations
    (moments) as translations (forces) at ``arm``, in each term's own unit."""
    peak = np.abs(amplitude).reshape(-1, 6).max(axis=0)
    common = max(peak[:3].max(), peak[3:].max() / arm)
    return np.array([common] * 3 + [common * arm] * 3)


def hull_motion(result: RAOResult, db: HydroDB, case: Case, hull: str) -> np.ndarray | None:
    """Motion (nb, nw, 6) of ``hull``'s reference point [m/m, rad/m], or None if absent.

    A hull that is a body of ``db`` gives its own six DOFs; a hull inside a rigid group gives
    the group's motion moved from the group's reference point to the hull's, and in a group
    with hinge modes its own rigid motion (:func:`simcat.hydro.modes.hull_shape`).
    """
    if hull in db.body_names:
        return result.motion[..., db.body_slice(hull)]
    for body in db.bodies:
        if hull in body.hulls and body.modes:     # a hinged group: the hull's own rigid motion
            group = case.group(body.name)
            if tuple(m.name for m in group.modes) == body.modes:
                phi = hull_shape(body.reference_point, group.modes, case.body(hull))
                return result.motion[..., db.body_dofs(body.name)] @ phi.T
        if hull in body.hulls:
            return move_motion(result.motion[..., db.body_slice(body.name)], body.reference_point,
                               case.body(hull).reference_point_global)
    return None


def hull_motion_error(result: RAOResult, error: np.ndarray, db: HydroDB, case: Case, hull: str) -> np.ndarray:
    """The estimated error (nb, nw, 6) of :func:`hull_motion`: the configuration's motion error
    ``error`` (nb, nw, n) through the same linear map."""
    import dataclasses

    moved = hull_motion(dataclasses.replace(result, motion=np.asarray(error)), db, case, hull)
    if moved is None:
        raise ValueError(f"hull {hull!r} is not in the configuration whose motion error is drawn")
    return moved


def _degrees(motion: np.ndarray, arm: float = 1.0) -> np.ndarray:
    out = np.abs(motion).astype(float)
    # A DOF the heading does not excite (surge in beam seas) is round-off: draw it as zero.
    out = zero_by_symmetry(out, _kind_scale(out, arm))
    out[..., 3:] = np.rad2deg(out[..., 3:])
    out[out < 1e-9] = 0.0
    return out


def _heading_label(heading_rad: float) -> str:
    return f"{heading_to_deg(heading_rad):g}"


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    log.info("wrote %s", path)
    return path


def _band(ax: Any, x: np.ndarray, curve: np.ndarray, error: np.ndarray | None, line: Any) -> None:
    """Shade curve +- |error| in the colour of ``line`` (nothing when ``error`` is None)."""
    if error is None:
        return
    e = np.abs(error)
    ax.fill_between(x, curve - e, curve + e, color=line.get_color(), alpha=0.25, lw=0)


def plot_coefficients(dbs: dict[str, HydroDB], hull: str, quantity: str, path: Path, *,
                      errors: dict[str, np.ndarray] | None = None) -> Path | None:
    """Diagonal and coupling terms of ``added_mass`` or ``radiation_damping`` of ``hull``;
    ``errors[configuration]`` (nw, n, n), in the quantity's unit, draws each term's error
    band."""
    own = {k: db for k, db in dbs.items() if hull in db.body_names}
    if not own:
        return None
    fig = Figure(figsize=(12, 9))
    axes = fig.subplots(3, 3).ravel()
    pairs = [(i, i) for i in range(6)] + list(_COUPLINGS)
    sym = "A" if quantity == "added_mass" else "B"
    for ax, (i, j) in zip(axes, pairs, strict=True):
        for label, db in own.items():
            s = db.body_slice(hull).start
            values = getattr(db, quantity)
            diag = np.abs(values[:, s:s + 6, s:s + 6].diagonal(axis1=1, axis2=2)).max(axis=0)
            curve = zero_by_symmetry(values[:, s + i, s + j][:, None], np.sqrt(diag[i] * diag[j]))[:, 0]
            (line,) = ax.plot(db.omega, curve, label=label)
            err = (errors or {}).get(label)
            _band(ax, db.omega, curve, None if err is None else err[:, s + i, s + j], line)
        ax.set_title(f"{RIGID_DOFS[i]}-{RIGID_DOFS[j]}")
        ax.set_xlabel("omega [rad/s]")
        ax.set_ylabel(f"{sym}{i + 1}{j + 1} [{_coefficient_unit(quantity, i, j)}]")
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    name = "added mass" if quantity == "added_mass" else "radiation damping"
    fig.suptitle(f"{name} of {hull}")
    return _save(fig, path)


def plot_excitation(dbs: dict[str, HydroDB], hull: str, heading_index: int, path: Path, *,
                    errors: dict[str, np.ndarray] | None = None) -> Path | None:
    """|F| per unit wave amplitude on ``hull`` against the wave period; ``errors[configuration]``
    (nb, nw, n) complex, in the force's unit, draws each curve's band +- |error|."""
    own = {k: db for k, db in dbs.items() if hull in db.body_names}
    if not own:
        return None
    fig = Figure(figsize=(12, 6.5))
    axes = fig.subplots(2, 3).ravel()
    for label, db in own.items():
        f = np.abs(db.excitation_force[heading_index][:, db.body_slice(hull)])
        f = zero_by_symmetry(f, _kind_scale(f, _arm(db, hull)))
        err = (errors or {}).get(label)
        for k, ax in enumerate(axes):
            (line,) = ax.plot(2 * np.pi / db.omega, f[:, k], label=label)
            _band(ax, 2 * np.pi / db.omega, f[:, k],
                  None if err is None else err[heading_index][:, db.body_slice(hull)][:, k], line)
    for k, ax in enumerate(axes):
        ax.set_title(RIGID_DOFS[k])
        ax.set_xlabel("T [s]")
        ax.set_ylabel(_FORCE_LABELS[k])
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    db0 = next(iter(own.values()))
    fig.suptitle(f"excitation on {hull}, heading {_heading_label(db0.heading[heading_index])} deg")
    return _save(fig, path)


def band_amplitude(error: np.ndarray) -> np.ndarray:
    """|error| of a motion (..., 6) in the RAO figures' units: m/m, rotations in deg/m."""
    out = np.abs(error).astype(float)
    out[..., 3:] = np.rad2deg(out[..., 3:])
    return out


def plot_raos(curves: dict[str, tuple[np.ndarray, np.ndarray]], title: str, path: Path, *,
              arm: float = 1.0, bands: dict[str, np.ndarray] | None = None) -> Path:
    """RAOs of one hull, one line per label: ``curves[label] = (omega (nw,), motion (nw, 6))``;
    ``arm`` [m] weighs rotations against translations in the zero-by-symmetry test;
    ``bands[label]`` (nw, 6), the motion's estimated error [m/m, rad/m], is drawn as a band."""
    fig = Figure(figsize=(12, 6.5))
    axes = fig.subplots(2, 3).ravel()
    for label, (omega, motion) in curves.items():
        amp = _degrees(motion, arm)
        band = None if bands is None or label not in bands else band_amplitude(bands[label])
        for k, ax in enumerate(axes):
            (line,) = ax.plot(2 * np.pi / omega, amp[:, k], label=label)
            _band(ax, 2 * np.pi / omega, amp[:, k], None if band is None else band[:, k], line)
    for k, ax in enumerate(axes):
        ax.set_title(RIGID_DOFS[k])
        ax.set_xlabel("T [s]")
        ax.set_ylabel(f"|RAO| [{_RAO_UNITS[k]}]")
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    fig.suptitle(title)
    return _save(fig, path)


def plot_variants(curves: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]], title: str,
                  path: Path, *, arms: dict[str, float] | None = None,
                  bands: dict[str, dict[str, np.ndarray]] | None = None) -> Path:
    """RAOs, a column per hull, a line per case variant: ``curves[hull][label] = (omega, motion)``;
    ``arms[hull]`` [m] as for :func:`plot_raos`; ``bands[hull][label]`` (nw, 6), the motion's
    estimated error [m/m, rad/m], is drawn as a band."""
    hulls = list(curves)
    fig = Figure(figsize=(5.5 * len(hulls), 15))
    axes = np.atleast_2d(fig.subplots(6, len(hulls), squeeze=False))
    for c, hull in enumerate(hulls):
        for label, (omega, motion) in curves[hull].items():
            amp = _degrees(motion, (arms or {}).get(hull, 1.0))
            error = ((bands or {}).get(hull) or {}).get(label)
            band = None if error is None else band_amplitude(error)
            for k in range(6):
                (line,) = axes[k, c].plot(2 * np.pi / omega, amp[:, k], label=label)
                _band(axes[k, c], 2 * np.pi / omega, amp[:, k], None if band is None else band[:, k], line)
        for k in range(6):
            axes[k, c].set_title(f"{hull} {RIGID_DOFS[k]}")
            axes[k, c].set_ylabel(f"|RAO| [{_RAO_UNITS[k]}]")
            axes[k, c].set_xlabel("T [s]")
            axes[k, c].grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    return _save(fig, path)


def write_figures(case: Case, run: Any, folder: Path, *, spec: FrequencyDomainSpec | None = None,
                  errors: dict[str, dict[str, np.ndarray]] | None = None) -> list[Path]:
    """Every figure of the module docstring for one stage run; returns the files written.

    ``errors[configuration]`` holds that configuration's error estimates, any of
    ``added_mass``, ``radiation_damping`` (nw, n, n) and ``motion`` (nb, nw, n), drawn as bands
    (module docstring)."""
    errors = errors or {}

    def of(quantity: str) -> dict[str, np.ndarray]:
        return {name: e[quantity] for name, e in errors.items() if quantity in e}
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    main = case.configurations[0].name
    db_main = run.databases[main]
    hulls = list(spec.plot_hulls) if spec and spec.plot_hulls else \
        [h for b in db_main.bodies for h in (b.hulls or (b.name,))]
    written: list[Path | None] = []
    for hull in hulls:
        written.append(plot_coefficients(run.databases, hull, "added_mass",
                                         folder / f"added_mass_{hull}.png", errors=of("added_mass")))
        written.append(plot_coefficients(run.databases, hull, "radiation_damping",
                                         folder / f"radiation_damping_{hull}.png",
                                         errors=of("radiation_damping")))
        for ib, beta in enumerate(db_main.heading):
            tag = _heading_label(beta)
            written.append(plot_excitation(run.databases, hull, ib, folder / f"excitation_{hull}_{tag}deg.png",
                                           errors=of("excitation_force")))
            curves, bands = {}, {}
            for name, result in run.raos.items():
                db = run.databases[name]
                jb = int(np.argmin(np.abs(np.angle(np.exp(1j * (db.heading - beta))))))
                motion = hull_motion(result, db, case, hull)
                if motion is not None:
                    curves[name] = (result.omega, motion[jb])
                    if "motion" in errors.get(name, {}):
                        bands[name] = hull_motion_error(result, errors[name]["motion"], db, case, hull)[jb]
            written.append(plot_raos(curves, f"RAOs of {hull}, heading {tag} deg",
                                     folder / f"rao_{hull}_{tag}deg.png",
                                     arm=_hull_arm(run.databases, hull), bands=bands))
    if run.variants:
        for ib, beta in enumerate(db_main.heading):
            tag = _heading_label(beta)
            curves_v: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
            bands_v: dict[str, dict[str, np.ndarray]] = {}
            # the base case's error is the main configuration's, each variant's its own
            tags = {"base": main, **{v: f"variant:{v}" for v in run.variants}}
            for hull in hulls:
                if hull_motion(run.raos[main], db_main, case, hull) is None:
                    continue
                lines: dict[str, tuple[np.ndarray, np.ndarray]] = {}
                results = {"base": run.raos[main], **run.variants}
                if run.free_floating is not None:
                    results = {"free floating": run.free_floating, **results}
                bands_v[hull] = {}
                for name, result in results.items():
                    motion = hull_motion(result, db_main, case, hull)   # None for none or all
                    if motion is not None:
                        lines[name] = (db_main.omega, motion[ib])
                        error = errors.get(tags.get(name, ""), {}).get("motion")
                        if error is not None:
                            bands_v[hull][name] = hull_motion_error(result, error, db_main, case, hull)[ib]
                curves_v[hull] = lines
            written.append(plot_variants(curves_v, f"RAOs by variant, heading {tag} deg",
                                         folder / f"variants_{tag}deg.png",
                                         arms={h: _hull_arm(run.databases, h) for h in curves_v},
                                         bands=bands_v))
    with_probes = {n: r for n, r in run.raos.items() if r.wave_elevation is not None}
    if with_probes:
        for ib, beta in enumerate(db_main.heading):
            written.append(plot_wave_elevation(with_probes, ib,
                                               folder / f"wave_elevation_{_heading_label(beta)}deg.png"))
    with_rel = {n: r for n, r in run.raos.items() if r.relative_elevation is not None}
    if with_rel:
        for ib, beta in enumerate(db_main.heading):
            written.append(plot_relative_elevation(
                with_rel, ib, folder / f"relative_elevation_{_heading_label(beta)}deg.png"))
    if spec is not None and spec.gap_resonance is not None:
        written += write_gap_resonance(case, run.databases, folder, body=spec.gap_resonance.body,
                                       modes=spec.gap_resonance.modes)
    return [p for p in written if p is not None]


def _elevation(value: np.ndarray | None, config: str, name: str) -> np.ndarray:
    """A configuration's elevation at the probes [m/m], which its figure needs."""
    if value is None:
        raise ValueError(f"configuration {config!r} has no {name} (no wave probes)")
    return value


def plot_wave_elevation(results: dict[str, RAOResult], heading_index: int, path: Path) -> Path:
    """|eta/a| at the probes against omega, a line per configuration: the largest over the
    probes (left) and at the probe nearest the centroid of the probes (right)."""
    fig = Figure(figsize=(12, 4.8))
    axes = fig.subplots(1, 2)
    beta = 0.0
    for name, r in results.items():
        beta = r.heading[heading_index]
        eta = np.abs(_elevation(r.wave_elevation, name, "wave_elevation")[heading_index])   # (nw, n_probe)
        pos = np.asarray(r.probe_positions)
        centre = int(np.argmin(np.linalg.norm(pos[:, :2] - pos[:, :2].mean(axis=0), axis=1)))
        axes[0].plot(r.omega, eta.max(axis=1), ".-", ms=3, label=name)
        axes[1].plot(r.omega, eta[:, centre], ".-", ms=3, label=f"{name} ({r.probe_names[centre]})")
    axes[0].set_title("largest over the probes")
    axes[1].set_title("probe nearest the centre")
    for ax in axes:
        ax.set_xlabel("omega [rad/s]")
        ax.set_ylabel("|eta / a| [m/m]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"wave elevation at the probes, heading {_heading_label(beta)} deg")
    return _save(fig, path)


def plot_relative_elevation(results: dict[str, RAOResult], heading_index: int, path: Path) -> Path:
    """|r/a| (solid), |eta/a| (dashed) and |u_z/a| (dotted) against omega, a panel per probe
    with ``relative_to``, a colour per configuration."""
    names = list(dict.fromkeys(n for r in results.values() for n in r.relative_names))
    fig = Figure(figsize=(6 * min(len(names), 3), 4.6 * ((len(names) + 2) // 3)))
    axes = np.atleast_1d(fig.subplots((len(names) + 2) // 3, min(len(names), 3))).ravel()
    beta = 0.0
    for c, (config, r) in enumerate(results.items()):
        beta = r.heading[heading_index]
        colour = f"C{c % 10}"
        for k, probe in enumerate(r.relative_names):
            ax = axes[names.index(probe)]
            eta = _elevation(r.wave_elevation, config, "wave_elevation")[
                heading_index, :, list(r.probe_names).index(probe)]
            rel = _elevation(r.relative_elevation, config, "relative_elevation")[heading_index, :, k]
            ax.plot(r.omega, np.abs(rel), "-", color=colour, label=f"{config}: |r/a|")
            ax.plot(r.omega, np.abs(eta), "--", color=colour, lw=1, label=f"{config}: |eta/a|")
            ax.plot(r.omega, np.abs(eta - rel), ":", color=colour, lw=1, label=f"{config}: |u_z/a|")
            ax.set_title(f"{probe}, relative to {r.relative_bodies[k]}")
    for ax in axes[:len(names)]:
        ax.set_xlabel("omega [rad/s]")
        ax.set_ylabel("[m/m]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes[len(names):]:
        ax.set_visible(False)
    fig.suptitle(f"relative wave elevation (air gap), heading {_heading_label(beta)} deg")
    return _save(fig, path)


def write_gap_resonance(case: Case, databases: dict[str, HydroDB], folder: Path, *, body: str,
                        modes: int = 7) -> list[Path]:
    """``gap_resonance.png`` (seed Fig. 10) and ``gap_resonance.md`` (Tab. 3) of the main
    configuration's database; returns the files written."""
    from .gap import gap_geometry, gap_resonance_table, mean_abs_error, plot_gap_resonance, table_markdown

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    geometry = gap_geometry(case)
    db = databases[case.configurations[0].name]
    lines = [f"# Gap resonance of {case.name}: {body}, clear gap d = {geometry.gap_width:g} m, "
             f"draft {geometry.draft:g} m, overall breadth {geometry.overall_breadth:g} m, "
             f"water depth {geometry.water_depth:g} m", "",
             f"BEM grid {db.omega.min():.2f}-{db.omega.max():.2f} rad/s ({len(db.omega)} frequencies). "
             "Mode n >= 1: the largest peak of the named damping term in the band n/2 +- 1/4 of d/lambda; "
             "piston mode: the lowest peak of any term.", ""]
    tables = {}
    for term, what in (("yaw-yaw", "B66, as the seed (Tab. 3)"),
                       ("sway-sway", "B22 (transverse modes, no node along the gap)")):
        table = tables[term] = gap_resonance_table(db, geometry, body, modes=modes, reference_term=term)
        errors = mean_abs_error(table)
        lines += [f"## Identified from {what}", "", table_markdown(table), "",
                  "Mean |error| over the identified sloshing modes: "
                  + ", ".join(f"{k}: {100 * v:.1f}%" for k, v in errors.items()), ""]
    lines += ["## Every peak found [rad/s]", ""]
    lines += [f"- {k}: " + ", ".join(f"{w:.3f}" for w in v) for k, v in table.peaks.items()]
    lines += [""] + lid_lines(case, databases, geometry, body, tables)
    md = folder / "gap_resonance.md"
    md.write_text("\n".join(lines) + "\n", encoding="utf-8")
    main = case.configurations[0]
    sweep = {n: d for n, d in databases.items() if n == main.name or _base_of(case, n) == main.name}
    png = plot_gap_resonance(sweep if len(sweep) > 1 else databases, body, geometry,
                             folder / "gap_resonance.png", tables=tables)
    return [md, png]


def _base_of(case: Case, name: str) -> str | None:
    for c in case.configurations:
        if c.name == name:
            return c.base
    return None


def lid_lines(case: Case, databases: dict[str, HydroDB], geometry: Any, body: str,
              tables: dict[str, Any]) -> list[str]:
    """The gap-resonance report's lines on the damping lid: without one, that the gap modes
    are undamped; with an eps sweep of the main configuration, each mode identified without
    and with the lid and its damping peak at each eps."""
    from .gap import gap_resonance_table, peak_height

    main = case.configurations[0]
    sweep = [c for c in case.configurations
             if (c.name == main.name or c.base == main.name) and c.name in databases]
    if not main.has_gap_lid:
        return ["## Damping lid", "",
                "No gap lid: the gap modes are undamped potential flow (no dissipation in the gap), "
                "so their peaks are several times what a model test shows. A damping lid "
                "(`[mesh] gap_lid = {epsilon = 0.02}`, docs/freqdomain.md) damps them.", ""]
    out = ["## With and without the damping lid", "",
           "Each mode identified in each eps's database and the height of its damping peak "
           "(the term's largest value within +-0.03 rad/s of the mode identified at the first eps)."]
    for term, table0 in tables.items():
        i, j = (RIGID_DOFS.index(t) for t in term.split("-"))
        out += ["", f"### {term} (B{i + 1}{j + 1})", "",
                "| mode | " + " | ".join(f"eps = {databases[c.name].gap_lid_epsilon:g}: omega [rad/s], peak"
                                        for c in sweep) + " |",
                "|" + "---|" * (1 + len(sweep))]
        per = {c.name: gap_resonance_table(databases[c.name], geometry, body, modes=len(table0.mode) - 1,
                                           reference_term=term) for c in sweep}
        for k, n in enumerate(table0.mode):
            w0 = table0.identified[k]
            if np.isnan(w0):
                continue
            cells = ["piston (0)" if n == 0 else str(n)]
            for c in sweep:
                w = per[c.name].identified[k]
                h = peak_height(databases[c.name], body, term, w0)
                cells.append(("—" if np.isnan(w) else f"{w:.3f}") + f", {h:.4g}")
            out.append("| " + " | ".join(cells) + " |")
    return out + [""]
