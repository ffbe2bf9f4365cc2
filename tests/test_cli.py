"""The command line's edges: help, flags before or after the command, one name for "no
figures", ``simcat info``'s key values and a quiet exit into ``head``, the gap-resonance table
at the end of ``simcat rao``; and the figures: quantity and unit on every axis, terms zero by
symmetry drawn as zero, each gap-resonance panel marking its own modes."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from conftest import ROOT
from matplotlib.figure import Figure

from simcat.app.cli import build_parser, main
from simcat.errors import CaseError

TWIN = """
name = "twin_small"
[mesh]
panel_size = 5.0
[hydrodynamics]
omega = {start = 0.5, stop = 1.4, num = 6}
headings = [90.0]
[[bodies]]
name = "a"
hull = {type = "box", length = 40.0, beam = 10.0, draft = 4.0}
position = [0.0, -10.0, 0.0]
center_of_gravity = [0.0, 0.0, -1.0]
radii_of_gyration = [3.5, 12.0, 12.0]
[[bodies]]
name = "b"
hull = {type = "box", length = 40.0, beam = 10.0, draft = 4.0}
position = [0.0, 10.0, 0.0]
center_of_gravity = [0.0, 0.0, -1.0]
radii_of_gyration = [3.5, 12.0, 12.0]
[frequency_domain]
gap_resonance = { body = "a", modes = 3 }
"""


@pytest.fixture
def figures(monkeypatch) -> list[Figure]:
    """Every matplotlib Figure saved while the test runs (still written)."""
    saved: list[Figure] = []
    real = Figure.savefig

    def savefig(self, *args, **kwargs):
        saved.append(self)
        return real(self, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", savefig)
    return saved


def test_top_level_help_describes_the_tool_and_lists_commands_in_pipeline_order(capsys) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert "floating bodies" in out and "connectors" in out and "results/<case name>/results.h5" in out
    listing = out[out.index("commands, in pipeline order"):]
    order = [listing.index(f"\n    {name} ") if f"\n    {name} " in listing else listing.index(f"\n    {name}\n")
             for name in ("bem", "connectors", "rao", "fit", "simulate", "check", "run", "import",
                          "export", "info")]
    assert order == sorted(order)
    assert "CLI owns the terminal" not in out


def test_quiet_and_debug_after_the_command(tmp_path, capsys) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[mesh]\npanel_size = -1.0\n")
    assert main(["bem", str(bad)]) == 1
    assert "mesh.panel_size" in capsys.readouterr().err
    for argv in (["--debug", "bem", str(bad)], ["bem", str(bad), "--debug"]):
        with pytest.raises(CaseError):
            main(argv)
    parser = build_parser()
    for argv in (["--quiet", "rao", "c.toml"], ["rao", "c.toml", "--quiet"]):
        args = parser.parse_args(argv)
        assert args.quiet and not args.debug
    assert not parser.parse_args(["rao", "c.toml"]).quiet
    assert parser.parse_args(["info", "f.h5", "--debug"]).debug


def test_one_flag_for_no_figures_and_the_old_spelling_still_works(capsys) -> None:
    parser = build_parser()
    for command in ("rao", "fit", "run"):
        assert parser.parse_args([command, "c.toml", "--no-figures"]).no_figures
        assert not parser.parse_args([command, "c.toml"]).no_figures
    assert parser.parse_args(["fit", "c.toml", "--no-plots"]).no_figures
    with pytest.raises(SystemExit):
        main(["fit", "--help"])
    out = capsys.readouterr().out
    assert "--no-figures" in out and "--no-plots" not in out
    assert parser.parse_args(["bem", "c.toml", "--force"]).force_bem
    assert parser.parse_args(["run", "c.toml", "--force"]).force_bem
    assert parser.parse_args(["simulate", "c.toml", "--force"]).force     # rerun stored runs


def _results_copy(tmp_path: Path) -> Path:
    """A results file with two databases (twin, single: 40 frequencies, no headings, deep
    water) and a 7-state radiation fit of the twin one."""
    path = tmp_path / "results.h5"
    shutil.copy(ROOT / "tests" / "data" / "radiation_barges.h5", path)
    with h5py.File(path, "r+") as f:
        f.attrs["simcat_version"] = "test"
        f.create_dataset("twin/radiation/A", data=np.zeros((7, 7)))
    return path


def test_info_shows_the_key_values_beside_the_tree(tmp_path, capsys) -> None:
    path = _results_copy(tmp_path)
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    values = out[out.index("key values:"):out.index("contents:")]
    for text in ("single: 40 frequencies 0.05-1.6 rad/s", "twin: 40 frequencies", "headings [] deg",
                 "water depth infinite", "rho 1025 kg/m^3", "g 9.81 m/s^2", "masses: barge1 ",
                 "radiation fit: 7 states"):
        assert text in values, text
    assert "added_mass: float64 (40, 12, 12)" in out[out.index("contents:"):]


def test_info_into_head_exits_quietly(tmp_path) -> None:
    path = _results_copy(tmp_path)
    with h5py.File(path, "r+") as f:     # more output than a pipe holds
        for i in range(3000):
            f.create_dataset(f"many/d{i:04d}", data=np.zeros(1))
    proc = subprocess.Popen([sys.executable, "-m", "simcat", "info", str(path)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, cwd=ROOT)
    first = proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 0
    assert str(path).encode() in first
    assert err == "", err


def test_rao_prints_the_gap_table_and_every_axis_has_quantity_and_unit(tmp_path, capsys,
                                                                       figures) -> None:
    case = tmp_path / "twin.toml"
    case.write_text(TWIN)
    out = tmp_path / "out"
    assert main(["--quiet", "rao", str(case), "--out", str(out)]) == 0
    printed = capsys.readouterr().out.strip().splitlines()
    assert printed[-1] == f"gap resonance table: {out / 'figures' / 'gap_resonance.md'}"
    assert any(line.startswith("| piston (0) |") for line in printed)
    assert any("identified from b66" in line.lower() for line in printed)
    assert len(figures) >= 5
    for fig in figures:
        for ax in fig.axes:
            for label in (ax.get_xlabel(), ax.get_ylabel()):
                assert label and "[" in label and "]" in label, (fig.texts, ax.get_title(), label)


def _red_lines(ax) -> list[float]:
    return sorted(float(line.get_xdata()[0]) for line in ax.lines if line.get_color() == "r")


def test_gap_figure_marks_each_panels_own_modes(twin_barge_db, tmp_path, figures) -> None:
    """The B66 (and A66) panels mark the modes read from B66; the B22 (and A22) panels those
    from B22 (before: the last table of the loop, B22's, on every panel)."""
    from simcat.conventions import wavenumber
    from simcat.freqdomain.gap import GapGeometry, GapResonanceTable, plot_gap_resonance

    geometry = GapGeometry(gap_width=41.0, draft=4.0, overall_breadth=109.86, length=91.44,
                           water_depth=347.8, g=9.81)

    def table(term: str, identified: list[float]) -> GapResonanceTable:
        return GapResonanceTable(mode=np.arange(3), identified=np.array(identified), predicted={},
                                 peaks={}, reference_term=term, omega_range=(0.2, 1.3))

    tables = {"yaw-yaw": table("yaw-yaw", [0.6, 0.9, np.nan]),
              "sway-sway": table("sway-sway", [0.6, 1.05, 1.25])}
    plot_gap_resonance({"twin": twin_barge_db}, "barge1", geometry, tmp_path / "gap.png", tables=tables)
    axes = figures[-1].axes
    ratio = lambda w: [float(41.0 * wavenumber(x, 347.8, 9.81) / (2 * np.pi)) for x in w]  # noqa: E731
    for ax in axes[:2]:       # A66, B66
        np.testing.assert_allclose(_red_lines(ax), ratio([0.6, 0.9]))
    for ax in axes[2:]:       # A22, B22
        np.testing.assert_allclose(_red_lines(ax), ratio([0.6, 1.05, 1.25]))


def test_terms_zero_by_symmetry_are_drawn_as_zero(single_barge_db, tmp_path, figures) -> None:
    """A lone barge in head seas: sway, roll and yaw excitation are zero by symmetry (BEM
    round-off ~1e-16 of the others); its sway-heave coupling too. They are drawn as exactly 0,
    the physical terms as they are."""
    from simcat.freqdomain.figures import plot_coefficients, plot_excitation

    db = single_barge_db
    head = int(np.argmin(np.abs(db.heading - np.pi)))
    plot_excitation({"single": db}, "barge1", head, tmp_path / "exc.png")
    axes = figures[-1].axes
    for k in (1, 3, 5):
        assert np.all(axes[k].lines[0].get_ydata() == 0.0), k
    for k in (0, 2, 4):
        assert np.max(axes[k].lines[0].get_ydata()) > 0, k
    plot_coefficients({"single": db}, "barge1", "added_mass", tmp_path / "a.png")
    axes = figures[-1].axes
    titles = [ax.get_title() for ax in axes]
    assert np.all(axes[titles.index("sway-heave")].lines[0].get_ydata() == 0.0)
    assert np.max(np.abs(axes[titles.index("heave-roll")].lines[0].get_ydata())) == 0.0
    assert axes[titles.index("sway-heave")].get_ylabel() == "A23 [kg]"
    assert axes[titles.index("pitch-yaw")].get_ylabel() == "A56 [kg m^2]"
    assert np.max(np.abs(axes[titles.index("pitch-pitch")].lines[0].get_ydata())) > 0
