"""``[[moorings]]``: the table's refusals, MoorDyn against the elastic catenary, the static
equilibrium, and a moored barge's surge decay against the linearised stiffness."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from conftest import shipped_case

from simcat.errors import CaseError
from simcat.timedomain.catenary import catenary_span, catenary_tension, end_forces
from simcat.timedomain.integrate import simulate_general
from simcat.timedomain.model import CumminsModel
from simcat.timedomain.mooring_system import (
    MooringElement,
    build_systems,
    linearised_stiffness,
    static_equilibrium,
)
from simcat.timedomain.moorings import LineType, MooringSpec

pytest.importorskip("moordyn")

RHO, G = 1025.0, 9.81
CHAIN = LineType(diameter=0.1, mass_per_length=150.0, ea=1e9, damping_ratio=0.8, cd=1.2, ca=1.0,
                 cd_axial=0.2, ca_axial=0.0)
W = CHAIN.wet_weight(RHO, G)


def _db(names=("b",), refs=((0.0, 0.0, 0.0),)):
    bodies = [SimpleNamespace(reference_point=np.array(r, dtype=float), n_dof=6) for r in refs]
    dofs = tuple(f"{n}.{d}" for n in names for d in ("surge", "sway", "heave", "roll", "pitch", "yaw"))
    return SimpleNamespace(n_dof=6 * len(names), body_names=tuple(names), bodies=bodies, dof_names=dofs)


def _line(name, anchor, fairlead, length, body="b", segments=40):
    return MooringSpec(name=name, kind="line", body="earth", point=np.array(anchor, dtype=float),
                       body_b=body, point_b=np.array(fairlead, dtype=float), line_type=CHAIN,
                       length=length, segments=segments)


# -- the closed form ------------------------------------------------------------------------
@pytest.mark.parametrize("h, v", [(5e4, 1.5e5), (2e5, 8e5)])   # on the seabed, lifted whole
def test_catenary_round_trip(h, v) -> None:
    x, z = catenary_span(h, v, length=450.0, weight=W, ea=1e9)
    assert catenary_tension(x, z, length=450.0, weight=W, ea=1e9) == pytest.approx((h, v), rel=1e-8)


def test_catenary_inextensible_suspended_limit() -> None:
    """EA -> inf, fairlead above the touch-down point (V = w L): the classical catenary,
    h = H/w (cosh(w x / H) - 1) with x = H/w asinh(w L / H)."""
    h_ = 1e5
    x, z = catenary_span(h_, W * 300.0, length=300.0, weight=W, ea=1e15)
    a = h_ / W
    assert x == pytest.approx(a * np.arcsinh(300.0 / a), rel=1e-9)
    assert z == pytest.approx(a * (np.cosh(x / a) - 1.0), rel=1e-9)


# -- check 3a: MoorDyn against the elastic catenary ----------------------------------------
def test_moordyn_line_matches_the_elastic_catenary() -> None:
    """One chain (40 segments, 100 m depth, fairlead 5 m down): MoorDyn's static fairlead force
    against the closed form, horizontal and vertical, over fairlead offsets -20 ... +40 m
    (slack to near taut), to 1 % (the lumped-mass discretisation's error)."""
    depth = 100.0
    systems = build_systems((_line("l1", [400.0, 0, -depth], [0, 0, -5.0], 450.0),), _db(),
                            water_depth=depth, rho=RHO, g=G)
    for dx in (-20.0, 0.0, 20.0, 40.0):
        f = systems[0].moordyn_static_force(np.array([dx, 0, 0, 0, 0, 0]))
        h_, v = catenary_tension(400.0 - dx, depth - 5.0, length=450.0, weight=W, ea=1e9)
        assert f[0] == pytest.approx(h_, rel=0.01), dx
        assert -f[2] == pytest.approx(v, rel=0.01), dx
        assert abs(f[1]) < 1e-6 * h_
        # and the simcat-side statics (the closed form) give the same force and moment
        assert systems[0].static_force(np.array([dx, 0, 0, 0, 0, 0])) == pytest.approx(
            np.array([h_, 0, -v, 0, -5.0 * h_, 0]), rel=1e-9, abs=1e-6)


def test_end_forces_of_a_hawser_balance_its_weight() -> None:
    """A hawser hung between two points: the ends carry its weight w L, horizontals opposite."""
    on_a, on_b = end_forces(np.array([0.0, 0, 0]), np.array([60.0, 0, 5.0]), length=62.0,
                            weight=W, ea=1e9, seabed=False)
    assert on_a[0] == pytest.approx(-on_b[0], rel=1e-12)
    assert on_a[2] + on_b[2] == pytest.approx(-W * 62.0, rel=1e-9)


# -- the barge, its statics and its surge decay ----------------------------------------------
L_B, B_B, T_B = 40.0, 20.0, 4.0


def _barge():
    mass = RHO * L_B * B_B * T_B
    inertia = mass * np.array([(B_B ** 2 + T_B ** 2) / 12, (L_B ** 2 + T_B ** 2) / 12,
                               (L_B ** 2 + B_B ** 2) / 12])
    m = np.diag([mass, mass, mass, *inertia]) + np.diag([0.1, 0.3, 1.0, 0.2, 0.5, 0.2]) * np.diag(
        [mass, mass, mass, *inertia])
    c = np.zeros((6, 6))
    c[2, 2] = RHO * G * L_B * B_B
    vol = L_B * B_B * T_B
    c[3, 3] = RHO * G * (L_B * B_B ** 3 / 12 - vol * T_B / 2)   # G on the waterline
    c[4, 4] = RHO * G * (B_B * L_B ** 3 / 12 - vol * T_B / 2)
    depth = 100.0
    lines = []
    for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
        fair = [sx * L_B / 2, sy * B_B / 4, -2.0]
        anchor = [sx * (L_B / 2 + 300.0), sy * B_B / 4, -depth]
        lines.append(_line(f"l{i}", anchor, fair, 330.0, segments=30))
    return m, c, tuple(lines), depth


def test_spread_mooring_equilibrium_is_symmetric_and_balanced() -> None:
    """Four chains symmetric fore-aft and port-starboard: no surge, sway, roll, pitch or yaw at
    equilibrium; the heave sinkage balances the chains' vertical pull, C33 X3 = F3(X)."""
    _, c, lines, depth = _barge()
    systems = build_systems(lines, _db(), water_depth=depth, rho=RHO, g=G)
    x, k = static_equilibrium(systems, c)
    f = sum(s.static_force(x) for s in systems)
    assert np.abs(x[[0, 1, 3, 4, 5]]).max() < 1e-6
    assert x[2] < 0                                 # pulled down
    assert c[2, 2] * x[2] == pytest.approx(f[2], rel=1e-4)
    assert k == pytest.approx(k.T, rel=1e-3, abs=1e-3 * np.abs(k).max())   # conservative
    assert k[0, 0] > 0 and k[1, 1] > 0


def test_surge_decay_period_matches_the_linearised_stiffness() -> None:
    """The barge released 3 m off its equilibrium in surge, MoorDyn's lines coupled to the
    general path: the surge period from the zero crossings against the frequency domain's
    2 pi / omega of the surge mode of (M, C + K_lin), to 2 %."""
    m, c, lines, depth = _barge()
    db = _db()
    systems = build_systems(lines, db, water_depth=depth, rho=RHO, g=G)
    x_eq, k_lin = static_equilibrium(systems, c)
    lam, vec = np.linalg.eig(np.linalg.solve(m, c + k_lin))
    surge_mode = int(np.argmax(np.abs(vec[0]) / np.linalg.norm(vec, axis=0)))
    period_fd = 2 * np.pi / np.sqrt(lam[surge_mode].real)
    model = CumminsModel(dof_names=db.dof_names, mass=m, damping=np.zeros((6, 6)), stiffness=c,
                         radiation_a=np.zeros((0, 0)), radiation_b=np.zeros((0, 6)),
                         radiation_c=np.zeros((6, 0)))
    element = MooringElement(systems, k_lin)
    dt = 0.5
    t = np.arange(0.0, 2.2 * period_fd, dt)
    x0 = x_eq + np.array([3.0, 0, 0, 0, 0, 0])
    try:
        r = simulate_general(model, t, nonlinear_force=element, motion0=x0)
    finally:
        element.close()
    s = r.motion[:, 0] - x_eq[0]
    up = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0))
    crossings = t[up] - s[up] * dt / (s[up + 1] - s[up])          # linear interpolation
    assert len(crossings) >= 2
    period_td = float(np.mean(np.diff(crossings)))
    assert period_td == pytest.approx(period_fd, rel=0.02)
    times, tensions = element.tension_record()
    assert tensions.shape == (len(t), 4) and np.all(tensions > 0)
    assert times == pytest.approx(t, abs=1e-9)


# -- the table -------------------------------------------------------------------------------
FAIR = [45.0, -34.215, -2.0]
LT = {"diameter": 0.1, "mass_per_length": 150.0, "ea": 1e9}


def _entry(**changes):
    e = {"name": "bow", "type": "line", "anchor": [645.0, -34.215, -347.8], "body": "barge1",
         "point": FAIR, "length": 720.0, "segments": 30, "line_type": dict(LT)}
    e.update(changes)
    return e


def test_moorings_table_parses() -> None:
    case = shipped_case("catamaran_tow", moorings=[
        _entry(), {"name": "hawser", "type": "hawser", "body": "barge1", "point": [0.0, -20.5, 1.0],
                   "body_b": "barge2", "point_b": [0.0, 20.5, 1.0], "length": 42.0,
                   "line_type": {"diameter": 0.08, "mass_per_length": 5.0, "ea": 5e7}}])
    line, hawser = case.stages.moorings
    assert line.length == 720.0 and line.body == "earth" and line.body_b == "barge1"
    assert hawser.body_b == "barge2" and hawser.segments == 20


@pytest.mark.parametrize("changes, key, match", [
    ({"anchor": [645.0, -34.215, -300.0]}, "moorings[0].anchor", "47.8 m above the seabed"),
    ({"length": 650.0}, "moorings[0].length", "shorter than the span"),
    ({"body": "barge9"}, "moorings[0].body", "names no body"),
    ({"colour": "red"}, "moorings[0].colour", "not a known key"),
    ({"line_type": {"diameter": 0.1, "mass_per_length": 150.0}}, "moorings[0].line_type.ea", "required"),
])
def test_bad_mooring_names_file_key_and_value(changes, key, match) -> None:
    with pytest.raises(CaseError, match=match) as info:
        shipped_case("catamaran_tow", moorings=[_entry(**changes)])
    assert key in str(info.value) and "catamaran_tow.toml" in str(info.value)
    if "anchor" in changes:
        assert "-300.0" in str(info.value)
    if "length" in changes:
        assert "650.0" in str(info.value)


def test_moorings_need_a_finite_depth() -> None:
    with pytest.raises(CaseError, match="environment.water_depth.*finite water depth"):
        shipped_case("catamaran_tow", {"environment.water_depth": "infinite"}, moorings=[_entry()])


def test_fairlead_off_its_hull_is_refused() -> None:
    from simcat.app.preflight import check_attachments
    case = shipped_case("catamaran_tow", moorings=[_entry(point=[200.0, -34.215, -2.0],
                                                          anchor=[800.0, -34.215, -347.8])])
    with pytest.raises(CaseError, match=r"moorings\[0\]\.point.*fairlead.*barge1") as info:
        check_attachments(case)
    assert "200.0" in str(info.value)


def test_shipped_moored_mating_case_loads_and_its_lines_attach() -> None:
    """cases/float_over_mating_moored.toml: eight chains and four hawsers, every end near its
    hull, the chains' anchors on the seabed; the first chain rests partly on the seabed at rest
    (a slack catenary: its fairlead carries less than the chain's whole wet weight)."""
    from conftest import CASES

    from simcat.app.loader import load_case
    from simcat.app.preflight import check_attachments
    case = load_case(CASES / "float_over_mating_moored.toml")
    specs = case.stages.moorings
    assert [s.kind for s in specs].count("line") == 8 and [s.kind for s in specs].count("hawser") == 4
    assert not any(c.name in ("mooring1", "mooring2") for c in case.stages.connectors)
    check_attachments(case)
    chain = specs[0]
    on_a, on_b = end_forces(chain.point, chain.point_b, length=chain.length,
                            weight=chain.line_type.wet_weight(RHO, G), ea=chain.line_type.ea)
    w = chain.line_type.wet_weight(RHO, G)
    assert np.hypot(*on_b[:2]) > 0 and 0 < -on_b[2] < w * chain.length


def test_recorded_fairlead_tension_is_the_catenary_tension_at_rest() -> None:
    """The element's first record, bodies at rest: the chain's fairlead tension |(H, V)| of the
    closed form, to the 1 % of the MoorDyn check."""
    depth = 100.0
    systems = build_systems((_line("l1", [400.0, 0, -depth], [0, 0, -5.0], 450.0),), _db(),
                            water_depth=depth, rho=RHO, g=G)
    element = MooringElement(systems)
    try:
        element(0.0, np.zeros(6), np.zeros(6))
        _, tension = element.tension_record()
    finally:
        element.close()
    h_, v = catenary_tension(400.0, depth - 5.0, length=450.0, weight=W, ea=1e9)
    assert tension[0, 0] == pytest.approx(np.hypot(h_, v), rel=0.01)


USER_FILE = """--------------------- MoorDyn Input File ------------------------------------
a user's file: one coupled body, one chain
---------------------- LINE TYPES ----------------------------------------
TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx
(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)
chain 0.1 150.0 1e9 -0.8 0 1.2 1.0 0.2 0.0
---------------------- BODIES ----------------------------------------
ID Attachment X0 Y0 Z0 r0 p0 y0 Mass CG* I* Volume CdA* Ca*
(#) (word) (m) (m) (m) (deg) (deg) (deg) (kg) (m) (kg-m^2) (m^3) (m^2) (-)
1 Coupled 0 0 0 0 0 0 0 0 0 0 0 0
---------------------- POINTS ----------------------------------------
ID Attachment X Y Z Mass Volume CdA Ca
(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)
1 Fixed 400.0 0.0 -100.0 0 0 0 0
2 Body1 0.0 0.0 -5.0 0 0 0 0
---------------------- LINES ----------------------------------------
ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs
(#) (name) (#) (#) (m) (-) (-)
1 chain 1 2 450.0 40 -
---------------------- OPTIONS ----------------------------------------
0 writeLog
0.002 dtM
1025.0 rho
9.81 g
100.0 WtrDpth
1 disableOutput
1 disableOutTime
------------------------- END ---------------------------------------
"""


def test_user_moordyn_file_with_a_coupled_body(tmp_path) -> None:
    """A ``file`` entry: its coupled body moves with the simcat body. Held at a surge of 10 m
    and a pitch of 0.02 rad, the force and moment on the DOFs are the elastic catenary's of the
    displaced fairlead (moment about the reference point), to MoorDyn's 1 %."""
    from simcat.timedomain.moorings import coupled_bodies
    path = tmp_path / "lines.txt"
    path.write_text(USER_FILE)
    assert [p.tolist() for p in coupled_bodies(path)] == [[0.0, 0.0, 0.0]]
    spec = MooringSpec(name="user", kind="file", file=path, bodies=("b",))
    systems = build_systems((spec,), _db(), water_depth=100.0, rho=RHO, g=G)
    x = np.array([10.0, 0, 0, 0, 0.02, 0])
    f = systems[0].static_force(x)
    fair = np.array([10.0, 0, -5.0]) + np.cross([0, 0.02, 0], [0, 0, -5.0])   # small rotation
    h_, v = catenary_tension(400.0 - fair[0], fair[2] + 100.0, length=450.0, weight=W, ea=1e9)
    force = np.array([h_, 0.0, -v])
    moment = np.cross(fair - [10.0, 0, 0], force)
    assert f[:3] == pytest.approx(force, rel=0.01, abs=0.01 * h_)
    assert f[4] == pytest.approx(moment[1], rel=0.02)


def test_file_entry_bodies_must_match_the_file(tmp_path) -> None:
    import shutil

    from conftest import CASES
    (tmp_path / "lines.txt").write_text(USER_FILE)
    shutil.copy(CASES / "catamaran_tow.toml", tmp_path / "c.toml")
    text = (tmp_path / "c.toml").read_text() + (
        '\n[[moorings]]\nname = "user"\ntype = "file"\nfile = "lines.txt"\nbodies = ["barge1", "barge2"]\n')
    (tmp_path / "c.toml").write_text(text)
    from simcat.app.loader import load_case
    with pytest.raises(CaseError, match=r"moorings\[0\]\.bodies.*1 coupled bodies") as info:
        load_case(tmp_path / "c.toml")
    assert "c.toml" in str(info.value) and "'barge2'" in str(info.value)


def test_lines_pretension_turns_with_the_body() -> None:
    """simcat's coupled points and a user's coupled body give the same moment when the body
    pitches: the lever arm turns with it (the pretension's geometric stiffness; for the
    fairlead 5 m under the reference point, dM_y/dtheta = -5 V more restoring), to 1 %."""
    import tempfile
    from pathlib import Path

    path = Path(tempfile.mkdtemp(prefix="simcat-test-")) / "lines.txt"
    path.write_text(USER_FILE)
    user = build_systems((MooringSpec(name="u", kind="file", file=path, bodies=("b",)),), _db(),
                         water_depth=100.0, rho=RHO, g=G)[0]
    ours = build_systems((_line("l1", [400.0, 0, -100.0], [0, 0, -5.0], 450.0),), _db(),
                         water_depth=100.0, rho=RHO, g=G)[0]
    x = np.array([0, 0, 0, 0, 0.02, 0])
    assert ours.moordyn_static_force(x)[4] == pytest.approx(user.moordyn_static_force(x)[4], rel=0.01)
    f0 = ours.static_force(np.zeros(6))
    k = linearised_stiffness([ours], np.zeros(6))
    v = -f0[2]
    # pitch theta moves the fairlead by theta x r = (-5 theta, 0, 0) and turns its lever to
    # r = (-5 theta, 0, -5): M_y = r_z F_x - r_x F_z = -5 (F_x0 + 5 theta K11) - 5 theta V,
    # so K55 = -dM_y/dtheta = 25 K11 + 5 V (central differences of the closed form: 1e-3)
    assert k[4, 4] == pytest.approx(25.0 * k[0, 0] + 5.0 * v, rel=1e-3)


def test_mooring_stiffness_is_added_like_a_connectors() -> None:
    """The RAOs' connectors with the lines' K_lin: summed into K_c (made for a case without
    connectors), the rest of the connectors untouched."""
    import dataclasses

    from simcat.app.moorings import with_mooring_stiffness
    names = _db().dof_names
    k = np.arange(36.0).reshape(6, 6)
    alone = with_mooring_stiffness(None, k, names)
    assert alone is not None and np.array_equal(alone.stiffness, k) and not np.any(alone.mass)
    both = with_mooring_stiffness(dataclasses.replace(alone, mass=np.eye(6)), k, names)
    assert np.array_equal(both.stiffness, 2 * k) and np.array_equal(both.mass, np.eye(6))
    assert with_mooring_stiffness(alone, None, names) is alone


def test_floating_anchored_line_is_refused() -> None:
    light = dict(LT, mass_per_length=5.0)          # lighter than the 8.05 kg/m of water it displaces
    with pytest.raises(CaseError, match=r"moorings\[0\]\.line_type\.mass_per_length.*float") as info:
        shipped_case("catamaran_tow", moorings=[_entry(line_type=light)])
    assert "5.0" in str(info.value)


def test_weightless_hawser_is_an_elastic_bar() -> None:
    """A neutrally buoyant rope: no catenary, tension EA (d - L) / L along the chord when taut,
    none when slack."""
    a, b = np.zeros(3), np.array([3.0, 4.0, 0.0])
    on_a, on_b = end_forces(a, b, length=4.9, weight=0.0, ea=1e6, seabed=False)
    assert on_b == pytest.approx(-1e6 * 0.1 / 4.9 * np.array([0.6, 0.8, 0.0]), rel=1e-12)
    assert on_a == pytest.approx(-on_b, rel=1e-12)
    assert not np.any(end_forces(a, b, length=5.1, weight=0.0, ea=1e6, seabed=False)[1])


def test_floating_hawser_warns_once_naming_the_line_and_its_wet_weight(caplog) -> None:
    """A hawser lighter than the water it displaces (0.09 m, 6 kg/m: 1025 pi 0.045^2 = 6.52 kg/m
    displaced) loads (a hawser may float, unlike an anchored line) with one warning naming the
    file, the dotted key, the hawser and its wet weight (6 - 6.52) g = -5.1 N/m; loading it
    again does not repeat it. The shipped case's nylon hawsers (3.09 N/m) do not warn."""
    import logging

    d, m = 0.09, 6.0
    w = (m - RHO * np.pi * d ** 2 / 4) * G
    hawser = {"name": "pp_hawser", "type": "hawser", "body": "barge1", "point": [0.0, -20.5, 1.0],
              "body_b": "barge2", "point_b": [0.0, 20.5, 1.0], "length": 42.0,
              "line_type": {"diameter": d, "mass_per_length": m, "ea": 5e7}}
    with caplog.at_level(logging.WARNING):
        for _ in range(2):
            shipped_case("catamaran_tow", moorings=[_entry(), hawser])
    found = [r.getMessage() for r in caplog.records if "pp_hawser" in r.getMessage()]
    assert len(found) == 1
    assert "catamaran_tow.toml" in found[0] and "moorings[1].line_type.mass_per_length" in found[0]
    assert f"{w:.4g} N/m" in found[0] and w < -5.0
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        case = shipped_case("float_over_mating_moored")
    assert not [r for r in caplog.records if "floats" in r.getMessage()]
    hawsers = [s for s in case.stages.moorings if s.kind == "hawser"]
    assert len(hawsers) == 4
    for s in hawsers:
        assert s.line_type.wet_weight(RHO, G) == pytest.approx((3.125 - RHO * np.pi * 0.0591 ** 2 / 4) * G)
        assert s.line_type.wet_weight(RHO, G) > 3.0
