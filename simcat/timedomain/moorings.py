"""``[[moorings]]``: mooring lines and hawsers, solved by MoorDyn v2 (lumped-mass lines).

Each entry is one of

- ``type = "line"``: a line from an ``anchor`` on the seabed (global frame [m]) to a fairlead
  ``point`` (global frame at rest [m]) of ``body``;
- ``type = "hawser"``: a line between ``point`` of ``body`` and ``point_b`` of ``body_b``;
- ``type = "file"``: a MoorDyn v2 input ``file`` (relative to the case's folder) whose coupled
  bodies (``BODIES`` rows with attachment ``Coupled``, in the file's order) are the simcat
  bodies named in ``bodies``; their ``X0, Y0, Z0`` is the point the file's forces act about.

A line or hawser carries its line type (``diameter`` [m], ``mass_per_length`` [kg/m], ``ea``
[N], ``cd``, ``ca``, ``cd_axial``, ``ca_axial`` [-], ``damping_ratio`` [-] of the internal
damping, MoorDyn's BA = -zeta), its unstretched ``length`` [m] and ``segments``; simcat
writes the MoorDyn file of all lines and hawsers (:func:`moordyn_text`), their ends on the
bodies as MoorDyn *coupled points*.

Refused, naming file, key and value: a mooring without a finite water depth, an anchor off the
seabed (above or below it by more than :data:`SEABED_TOLERANCE`), a fairlead off its hull
(checked with the connectors' rule by :func:`attachment_points` in the preflight), a line
shorter than the straight span between its ends at rest, an unknown body.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..case import Case
from ..casefile import Table
from ..errors import CaseError
from ..hydro.sanity_physics import warn_once

KINDS = ("line", "hawser", "file")
EARTH = "earth"

DTM_FRACTION = 0.5
"""MoorDyn's time step dtM as a fraction of a segment's axial wave transit time sqrt(m/EA) L/N
(0.8 diverges on the snap-load rope of tests/test_moorings_dynamics.py: measured)."""

SEABED_TOLERANCE = 0.01
"""[m] An anchor stands on the seabed when its z is within 1 cm of -water_depth."""


@dataclass(frozen=True)
class LineType:
    """A line's cross-section (MoorDyn's ``LINE TYPES`` row)."""

    diameter: float          # volume-equivalent diameter [m]
    mass_per_length: float   # [kg/m] in air
    ea: float                # axial stiffness [N]
    damping_ratio: float     # internal damping, fraction of critical [-]
    cd: float                # transverse drag coefficient [-]
    ca: float                # transverse added-mass coefficient [-]
    cd_axial: float          # tangential drag coefficient [-]
    ca_axial: float          # tangential added-mass coefficient [-]

    def wet_weight(self, rho: float, g: float) -> float:
        """Submerged weight per length w [N/m]."""
        return (self.mass_per_length - rho * np.pi * self.diameter ** 2 / 4.0) * g


@dataclass(frozen=True)
class MooringSpec:
    """One ``[[moorings]]`` entry (global frame, SI units).

    For a ``line`` the first end is the anchor (``body = "earth"``, ``point`` the anchor) and
    the second the fairlead; for a ``hawser`` both ends are on bodies. A ``file`` entry has
    ``file`` and ``bodies`` only.
    """

    name: str
    kind: str
    body: str = EARTH
    point: np.ndarray | None = None
    body_b: str = EARTH
    point_b: np.ndarray | None = None
    line_type: LineType | None = None
    length: float = 0.0
    segments: int = 0
    file: Path | None = None
    bodies: tuple[str, ...] = ()
    source: str = ""          # the case file (for messages)
    key: str = ""             # its dotted key, e.g. "moorings[2]"


def parse_moorings(tables: list[Table], case: Case) -> tuple[MooringSpec, ...]:
    """Parse ``[[moorings]]`` (registered in :data:`simcat.app.loader.STAGE_TABLES`).

    Parameters
    ----------
    tables : list of Table
    case : Case

    Returns
    -------
    tuple of MooringSpec

    Raises
    ------
    CaseError
        A bad entry, naming the file, the dotted key and the value.
    """
    if isinstance(tables, Table):
        raise CaseError(tables.file, "moorings", "must be an array of tables")
    known = [b.name for b in case.bodies] + [g.name for g in case.groups]
    depth = case.environment.water_depth
    out: list[MooringSpec] = []
    for t in tables:
        name = t.str("name")
        if not name or any(c in name for c in "./ ") or name in [o.name for o in out]:
            raise t.error("name", "must be unique, non-empty, without '.', '/' or spaces", name)
        kind = t.str("type", choices=KINDS)
        if not np.isfinite(depth):
            raise CaseError(str(case.path), "environment.water_depth",
                            f"moorings[{name!r}] need a finite water depth for their seabed", "infinite")
        if kind == "file":
            out.append(_parse_file(t, case, name, known))
        else:
            out.append(_parse_line(t, case, name, kind, known, depth))
        t.finish()
    return tuple(out)


def _body(t: Table, key: str, known: list[str]) -> str:
    b = t.str(key)
    if b not in known:
        raise t.error(key, f"names no body or group; known: {known}", b)
    return b


def _parse_line(t: Table, case: Case, name: str, kind: str, known: list[str], depth: float
                ) -> MooringSpec:
    if kind == "line":
        anchor = t.vector3("anchor")
        if abs(anchor[2] + depth) > SEABED_TOLERANCE:
            where = "above" if anchor[2] > -depth else "below"
            raise t.error("anchor", f"stands {abs(anchor[2] + depth):.4g} m {where} the seabed "
                          f"(z = -{depth:g} m, environment.water_depth): put the anchor on the "
                          "seabed", anchor.tolist())
        body_a, point_a = EARTH, anchor
        body_b, point_b = _body(t, "body", known), t.vector3("point")
        key_b = "point"
    else:
        body_a, point_a = _body(t, "body", known), t.vector3("point")
        body_b, point_b = _body(t, "body_b", known), t.vector3("point_b")
        key_b = "point_b"
        if body_a == body_b:
            raise t.error("body_b", "must differ from body", body_b)
    for key, p in (("point", point_a if kind == "hawser" else point_b), (key_b, point_b)):
        if p[2] < -depth:
            raise t.error(key, f"lies below the seabed (z = -{depth:g} m)", p.tolist())
    lt = _line_type(t.table("line_type"))
    w = lt.wet_weight(case.environment.rho, case.environment.g)
    if kind == "line" and not w > 0:
        raise t.error("line_type.mass_per_length", f"makes the line float (wet weight {w:.4g} N/m with "
                      f"diameter {lt.diameter} m in rho = {case.environment.rho} kg/m^3): an anchored "
                      "line must sink; give its mass in air, or its volume-equivalent diameter",
                      lt.mass_per_length)
    if kind == "hawser" and w < 0:
        warn_floating_hawser(t, name, lt, w, case.environment.rho)
    length = t.float("length", positive=True)
    span = float(np.linalg.norm(point_b - point_a))
    if length < span:
        raise t.error("length", f"is shorter than the span between its ends at rest, {span:.6g} m: "
                      "the line would start torn taut; lengthen it or move its ends", length)
    segments = t.int("segments", 20, min=1)
    return MooringSpec(name=name, kind=kind, body=body_a, point=point_a, body_b=body_b,
                       point_b=point_b, line_type=lt, length=length, segments=segments,
                       source=t.file, key=t.key)


def warn_floating_hawser(t: Table, name: str, lt: LineType, weight: float, rho: float) -> None:
    """Warn once of a hawser lighter than the water it displaces (wet weight ``weight`` < 0
    [N/m]): simcat's statics (the elastic catenary) take a line submerged all along, so a
    floating one arches up between its ends as an inverted catenary, where a real floating
    rope (polypropylene, HMPE) lies on the surface."""
    warn_once(f"{t.file}: {t.path('line_type.mass_per_length')}: hawser {name!r} floats: wet "
              f"weight {weight:.4g} N/m ({lt.mass_per_length:g} kg/m in air, diameter "
              f"{lt.diameter:g} m in rho = {rho:g} kg/m^3); the statics take it submerged all "
              "along, arching up between its ends, not lying on the surface: give its mass in air and "
              "its volume-equivalent diameter (a nylon or polyester rope sinks), or keep it "
              f"knowingly (got {lt.mass_per_length!r})")


def _line_type(t: Table) -> LineType:
    lt = LineType(diameter=t.float("diameter", positive=True),
                  mass_per_length=t.float("mass_per_length", positive=True),
                  ea=t.float("ea", positive=True),
                  damping_ratio=t.float("damping_ratio", 0.8, min=0.0),
                  cd=t.float("cd", 1.2, min=0.0), ca=t.float("ca", 1.0, min=0.0),
                  cd_axial=t.float("cd_axial", 0.2, min=0.0), ca_axial=t.float("ca_axial", 0.0, min=0.0))
    t.finish()
    return lt


def _parse_file(t: Table, case: Case, name: str, known: list[str]) -> MooringSpec:
    rel = t.str("file")
    path = (Path(case.path).parent / rel).resolve()
    if not path.is_file():
        raise t.error("file", f"is not a file ({path})", rel)
    bodies = t.raw("bodies")
    if not isinstance(bodies, list) or not all(isinstance(b, str) for b in bodies):
        raise t.error("bodies", "must be a list of body names", bodies)
    for b in bodies:
        if b not in known:
            raise t.error("bodies", f"names {b!r}, no body or group; known: {known}", bodies)
    coupled = coupled_bodies(path)
    if len(coupled) != len(bodies):
        raise t.error("bodies", f"names {len(bodies)} bodies but {path.name} has {len(coupled)} "
                      "coupled bodies (BODIES rows with attachment Coupled): name one simcat body "
                      "for each, in the file's order", bodies)
    return MooringSpec(name=name, kind="file", file=path, bodies=tuple(bodies), source=t.file,
                       key=t.key)


_HEADER = re.compile(r"^\s*-{3,}.*-{3,}\s*$")


def coupled_bodies(path: Path) -> list[np.ndarray]:
    """The coupled bodies of a MoorDyn v2 file: each one's (X0, Y0, Z0) [m], in file order."""
    lines = Path(path).read_text().splitlines()
    out: list[np.ndarray] = []
    section = ""
    rows = 0
    for line in lines:
        if _HEADER.match(line):
            section = line.strip("- \t").upper()
            rows = 0
            continue
        rows += 1
        if section.startswith("BOD") and rows > 2:
            cols = line.split("#")[0].split()
            if len(cols) >= 5 and cols[1].lower() == "coupled":
                out.append(np.array([float(c) for c in cols[2:5]]))
    return out


def attachment_points(specs: tuple[MooringSpec, ...]) -> list[tuple[str, np.ndarray, str, str]]:
    """(body, global point, dotted key, what) of every line end on a body, for the
    preflight's attachment check (:func:`simcat.hydro.sanity.check_attachment`)."""
    out = []
    for sp in specs:
        if sp.kind == "file":
            continue
        ends = (("point", sp.body, sp.point), ("point_b" if sp.kind == "hawser" else "point",
                                               sp.body_b, sp.point_b))
        for key, body, point in ends:
            if body != EARTH and point is not None:
                out.append((body, point, f"{sp.key}.{key}", f"mooring {sp.name!r} fairlead"))
    return out


def moordyn_text(specs: tuple[MooringSpec, ...], *, water_depth: float, rho: float, g: float,
                 dt: float | None = None) -> str:
    """The MoorDyn v2 input file of the lines and hawsers (``file`` entries left out).

    Points: each anchor ``Fixed``, each end on a body ``Coupled`` (in the order of the specs,
    first end before second); one line type a spec. ``dt`` [s] is MoorDyn's dtM (default: half
    the smallest axial wave transit time of a segment, sqrt(m / EA) L / N).
    """
    lines = [s for s in specs if s.kind != "file"]
    if dt is None:
        dt = DTM_FRACTION * min(s.length / s.segments * np.sqrt(s.line_type.mass_per_length / s.line_type.ea)
                       for s in lines if s.line_type is not None)
    out = ["--------------------- MoorDyn Input File ------------------------------------",
           "written by simcat from [[moorings]]",
           "---------------------- LINE TYPES ----------------------------------------",
           "TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx",
           "(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)"]
    for s in lines:
        lt = s.line_type
        if lt is None:
            raise ValueError(f"mooring {s.name!r}: a line or hawser needs its line type")
        out.append(" ".join([s.name, *_nums(lt.diameter, lt.mass_per_length, lt.ea, -lt.damping_ratio),
                             "0", *_nums(lt.cd, lt.ca, lt.cd_axial, lt.ca_axial)]))
    out += ["---------------------- POINTS ----------------------------------------",
            "ID Attachment X Y Z Mass Volume CdA Ca",
            "(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)"]
    ends: list[tuple[int, int]] = []
    pid = 0
    for s in lines:
        ids = []
        for body, p in ((s.body, s.point), (s.body_b, s.point_b)):
            if p is None:
                raise ValueError(f"mooring {s.name!r}: both ends need a point")
            pid += 1
            kind = "Fixed" if body == EARTH else "Coupled"
            out.append(" ".join([str(pid), kind, *_nums(*p), "0 0 0 0"]))
            ids.append(pid)
        ends.append((ids[0], ids[1]))
    out += ["---------------------- LINES ----------------------------------------",
            "ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs",
            "(#) (name) (#) (#) (m) (-) (-)"]
    for i, (s, (a, b)) in enumerate(zip(lines, ends, strict=True), start=1):
        out.append(f"{i} {s.name} {a} {b} {_nums(s.length)[0]} {s.segments} -")
    out += ["---------------------- OPTIONS ----------------------------------------",
            "0 writeLog", *(f"{v} {k}" for v, k in zip(_nums(dt, rho, g, water_depth),
                                                       ("dtM", "rho", "g", "WtrDpth"), strict=True)),
            "1e-4 threshIC", "20 TmaxIC", "1 disableOutput", "1 disableOutTime",
            "------------------------- END ---------------------------------------", ""]
    return "\n".join(out)


def _nums(*values: float) -> list[str]:
    """Numbers as MoorDyn reads them (Python floats' shortest repr)."""
    return [repr(float(v)) for v in values]
