"""Nemoh v2/v3 results folders in (``Nemoh.cal``, ``Results/*.tec``, ``Mesh/`` hydrostatics).

- ``Nemoh.cal``: rho, g, depth (0 = infinite), bodies (mesh names, the point of each body's
  rotation DOFs = its reference point). Only six rigid DOFs per body are read.
- ``RadiationCoefficients.tec``: a zone per radiating DOF ("Motion of body b in DoF d"), each row
  omega then (A, B) of every influenced DOF: A[:, i, j] with j the zone.
- ``ExcitationForce.tec``, ``FKForce.tec``, ``DiffractionForce.tec``: a zone per heading
  ("... beta = X deg"), each row omega then (|F|, phase [rad]) per DOF. Nemoh writes
  F = |F| exp(i phase) in the time convention Re{F exp(-i omega t)}, simcat's own (the two-cube
  files agree with Capytaine's to four digits in phase, see tests/test_formats_cubes.py), so no
  conjugate is taken; WEC-Sim's BEMIO negates the phase to reach WAMIT's convention.
- ``Mesh/KH[_k].dat`` (6x6 hydrostatic stiffness), ``Mesh/Hydrostatics[_k].dat`` (centres of
  buoyancy and gravity, displacement, mass), ``Mesh/Inertia[_k|_hull].dat`` (3x3 inertia).
Frequencies are read from the ``.tec`` files, whose VARIABLES header says rad/s, Hz or s.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..hydro.database import HydroDB
from .common import FormatError, ImportedDB, check_body_names, default_bodies, rigid_dof_names, warn

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[EeDd][-+]?\d+)?"


def _first_number(line: str, file: str, n: int, what: str) -> float:
    m = re.match(r"\s*(" + _NUM + ")", line)
    if not m:
        raise FormatError(file, f"line {n}", f"expected {what}", line.strip())
    return float(m.group(1))


def _read_cal(path: Path) -> dict:
    file = str(path)
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    k = 0

    def next_value(what: str) -> tuple[int, str]:
        nonlocal k
        while k < len(lines) and (not lines[k].strip() or lines[k].lstrip().startswith("---")):
            k += 1
        if k >= len(lines):
            raise FormatError(file, "end of file", f"truncated before {what}")
        k += 1
        return k, lines[k - 1]

    n, s = next_value("RHO")
    rho = _first_number(s, file, n, "RHO")
    n, s = next_value("G")
    g = _first_number(s, file, n, "G")
    n, s = next_value("DEPTH")
    depth = _first_number(s, file, n, "DEPTH")
    next_value("XEFF YEFF")
    n, s = next_value("number of bodies")
    nbody = int(_first_number(s, file, n, "the number of bodies"))
    names, refs = [], []
    for b in range(nbody):
        n, s = next_value(f"the mesh file of body {b + 1}")
        names.append(Path(s.split()[0].replace("\\", "/")).stem)
        next_value("points and panels")
        n, s = next_value("number of DOFs")
        ndof = int(_first_number(s, file, n, "the number of DOFs"))
        dofs = []
        for _ in range(ndof):
            n, s = next_value("a DOF line")
            try:
                dofs.append([float(v) for v in s.split()[:7]])
            except ValueError:
                raise FormatError(file, f"line {n}", "expected a DOF line (type, direction, point)",
                                  s) from None
        expected = [(1, e) for e in np.eye(3)] + [(2, e) for e in np.eye(3)]
        if ndof != 6 or any(int(d[0]) != t or not np.allclose(d[1:4], e) for d, (t, e) in zip(dofs, expected,
                                                                                                strict=True)):
            raise FormatError(file, f"line {n}", f"body {b + 1}: only the six rigid DOFs (surge..yaw in "
                              "order) are read")
        pts = np.array([d[4:7] for d in dofs[3:]])
        if not np.allclose(pts, pts[0]):
            raise FormatError(file, f"line {n}",
                              f"body {b + 1}: the three rotations are about different points")
        refs.append(pts[0])
        n, s = next_value("number of generalised forces")
        for _ in range(int(_first_number(s, file, n, "the number of forces"))):
            next_value("a force line")
        n, s = next_value("lines of additional information")
        for _ in range(int(_first_number(s, file, n, "the number of additional lines"))):
            next_value("an additional line")
    return {"rho": rho, "g": g, "depth": np.inf if depth <= 0 else depth, "names": names,
            "refs": np.array(refs)}


def _read_tec(path: Path, npairs: int) -> tuple[str, list[tuple[str, np.ndarray]]]:
    """(unit of the first column, [(zone title, rows (nw, 1 + 2 npairs))])."""
    file = str(path)
    text = path.read_text(encoding="utf-8", errors="replace").splitlines()
    unit = ""
    zones: list[tuple[str, int, list[str]]] = []
    for n, line in enumerate(text, 1):
        s = line.strip()
        if s.upper().startswith("VARIABLES"):
            unit = s
        elif s.lower().startswith("zone"):
            m = re.search(r'[tT]\s*=\s*"([^"]*)"', s)
            zones.append((m.group(1) if m else s, n, []))
        elif s and not s.startswith('"'):
            if not zones:
                raise FormatError(file, f"line {n}", "numbers before the first Zone line", s)
            zones[-1][2].extend(s.split())
    if not zones:
        raise FormatError(file, "", "holds no Zone")
    out = []
    for title, n, tokens in zones:
        try:
            values = np.array([float(t.replace("D", "E")) for t in tokens])
        except ValueError as exc:
            raise FormatError(file, f"zone at line {n}", f"a token is not a number ({exc})") from None
        m = re.search(r"I\s*=\s*(\d+)", text[n - 1])
        width = 1 + 2 * npairs
        if values.size % width or (m and values.size != int(m.group(1)) * width):
            raise FormatError(file, f"zone at line {n}", f"holds {values.size} numbers; expected rows of "
                              f"{width}" + (f" x {m.group(1)}" if m else "") + " (truncated?)")
        out.append((title, values.reshape(-1, width)))
    return unit, out


def _to_omega(x: np.ndarray, unit: str, file: str) -> np.ndarray:
    u = unit.lower()
    if "rad/s" in u:
        return x
    if "hz" in u:
        return 2 * np.pi * x
    if "(s)" in u:
        return 2 * np.pi / x
    raise FormatError(file, "VARIABLES", "first column is neither rad/s, Hz nor s", unit)


def _forces(path: Path, n: int, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    file = str(path)
    unit, zones = _read_tec(path, n)
    headings, forces = [], []
    for title, rows in zones:
        m = re.search(r"beta\s*=\s*(" + _NUM + ")", title)
        if not m:
            raise FormatError(file, f"zone {title!r}", "title names no heading (beta = ... deg)")
        headings.append(float(m.group(1)))
        w = _to_omega(rows[:, 0], unit, file)
        if w.shape != omega.shape or not np.allclose(w, omega, rtol=1e-6):
            raise FormatError(file, f"zone {title!r}", "frequencies differ from RadiationCoefficients.tec'")
        forces.append(rows[:, 1::2] * np.exp(1j * rows[:, 2::2]))
    return np.array(headings), np.array(forces)


def _mesh_file(mesh: Path, base: str, k: int, nbody: int) -> Path | None:
    names = [f"{base}_{k}.dat"] if nbody > 1 else [f"{base}.dat", f"{base}_0.dat"]
    if base == "Inertia":
        names += ["Inertia_hull.dat"] if nbody == 1 else []
    for nm in names:
        if (mesh / nm).is_file():
            return mesh / nm
    return None


def read_nemoh(path: str | Path) -> ImportedDB:
    """Read a Nemoh run folder (or its ``Nemoh.cal``)."""
    path = Path(path)
    folder = path.parent if path.is_file() else path
    cal = folder / "Nemoh.cal"
    if not cal.is_file():
        raise FormatError(str(cal), "", "no such file: a Nemoh import needs the run folder with Nemoh.cal")
    info = _read_cal(cal)
    notes: list[str] = []
    names = check_body_names(info["names"], file=str(cal), key="mesh file names")
    nbody, n = len(names), 6 * len(names)
    results = next((folder / d for d in ("Results", "results") if (folder / d).is_dir()), None)
    if results is None:
        raise FormatError(str(folder / "Results"), "", "no Results folder")
    rad = results / "RadiationCoefficients.tec"
    if not rad.is_file():
        raise FormatError(str(rad), "", "no such file")
    unit, zones = _read_tec(rad, n)
    if len(zones) != n:
        raise FormatError(str(rad), "Zone", f"has {len(zones)} zones, expected {n} (6 per body)")
    omega = _to_omega(zones[0][1][:, 0], unit, str(rad))
    A = np.zeros((len(omega), n, n))
    B = np.zeros((len(omega), n, n))
    for j, (title, rows) in enumerate(zones):
        m = re.search(r"body\s+(\d+)\s+in\s+DoF\s+(\d+)", title)
        if not m or (int(m.group(1)) - 1) * 6 + int(m.group(2)) - 1 != j:
            raise FormatError(str(rad), f"zone {title!r}", f"expected the motion of DOF {j + 1} in order")
        if not np.allclose(_to_omega(rows[:, 0], unit, str(rad)), omega):
            raise FormatError(str(rad), f"zone {title!r}", "frequencies differ between zones")
        A[:, :, j] = rows[:, 1::2]
        B[:, :, j] = rows[:, 2::2]
    exc = results / "ExcitationForce.tec"
    if not exc.is_file():
        raise FormatError(str(exc), "", "no such file")
    heading_deg, F = _forces(exc, n, omega)
    fk = sc = None
    if (results / "FKForce.tec").is_file() and (results / "DiffractionForce.tec").is_file():
        h1, fk = _forces(results / "FKForce.tec", n, omega)
        h2, sc = _forces(results / "DiffractionForce.tec", n, omega)
        if not (np.array_equal(h1, heading_deg) and np.array_equal(h2, heading_deg)):
            raise FormatError(str(results / "FKForce.tec"), "beta",
                              "headings differ from ExcitationForce.tec's")
    mesh = next((folder / d for d in ("Mesh", "mesh") if (folder / d).is_dir()), None)
    C = np.zeros((n, n))
    M = np.zeros((n, n))
    cog, cob, vol, mass = info["refs"].copy(), info["refs"].copy(), np.zeros(nbody), np.zeros(nbody)
    texts = []
    for k in range(nbody):
        body_rows = slice(6 * k, 6 * k + 6)
        kh = _mesh_file(mesh, "KH", k, nbody) if mesh else None
        hs = _mesh_file(mesh, "Hydrostatics", k, nbody) if mesh else None
        if mesh is None or kh is None or hs is None:
            warn(notes, f"{folder}: no Mesh/KH or Hydrostatics file for body {k + 1}; stiffness zero")
            continue
        try:
            C[body_rows, body_rows] = np.loadtxt(kh).reshape(6, 6)
        except ValueError:
            raise FormatError(str(kh), "", "is not a 6x6 matrix") from None
        text = hs.read_text(encoding="utf-8", errors="replace")
        texts.append(text + kh.read_text())
        vals = {key: float(v) for key, v in re.findall(r"(\w+)\s*=\s*(" + _NUM + ")", text)}
        try:
            cob[k] = [vals["XF"], vals["YF"], vals["ZF"]]
            cog[k] = [vals["XG"], vals["YG"], vals["ZG"]]
            vol[k] = vals["Displacement"]
        except KeyError as exc:
            raise FormatError(str(hs), str(exc.args[0]), "is missing") from None
        mass[k] = vals.get("Mass", info["rho"] * vol[k])
        M[6 * k:6 * k + 3, 6 * k:6 * k + 3] = np.eye(3) * mass[k]
        inertia = _mesh_file(mesh, "Inertia", k, nbody)
        if inertia is not None:
            M[6 * k + 3:6 * k + 6, 6 * k + 3:6 * k + 6] = np.loadtxt(inertia).reshape(3, 3)
    if nbody > 1 and len(texts) == nbody and len(set(texts)) == 1:
        warn(notes, f"{folder}: the Mesh/ hydrostatics files of all {nbody} bodies are identical "
             "(made from one mesh of all hulls?); check the stiffness and mass before use")
    db = HydroDB(dof_names=rigid_dof_names(names),
                 bodies=default_bodies(names, reference_points=info["refs"], centers_of_gravity=cog,
                                       centers_of_buoyancy=cob, volumes=vol, masses=mass),
                 omega=omega, heading=np.deg2rad(heading_deg), added_mass=A, radiation_damping=B,
                 excitation_force=F, hydrostatic_stiffness=C, mass_matrix=M, froude_krylov_force=fk,
                 diffraction_force=sc, water_depth=info["depth"], rho=info["rho"], g=info["g"])
    warn(notes, f"{folder}: Nemoh gives no infinite-frequency added mass")
    return ImportedDB(db=db, source_format="nemoh", notes=tuple(notes))
