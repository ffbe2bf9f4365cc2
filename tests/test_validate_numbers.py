"""Every figure README.md and docs/ quote from ``simcat validate`` equals the committed report.

A quoted figure is tagged with an HTML comment right after it (invisible in the rendered page):

    within 2.4 %<!-- report: maccamy_fuchs.mean_drift.error -->

names ``cases.<case>.checks.<quantity>.<field>`` of ``validation/report/report.json``. The
number before the tag (a trailing ``%`` divides it by 100; its sign is dropped for a key
ending in ``error``, a magnitude) must equal the report's value within half a unit of its last quoted
digit. A tag naming a case, quantity or field the report lacks fails. After a new
``simcat validate --out validation/report`` the quoted figures follow the report (docs/validation.md).

A figure a validation script measures (not a registered case) is tagged

    1.8e-6<!-- out: connectors_penalty.hinge.1e5.error -->

naming ``figures.hinge.1e5.error`` of ``validation/out/connectors_penalty.json``, the JSON the
script writes beside its printed text (validation/figures_out.py), held to the same rule.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REPORT = ROOT / "validation" / "report" / "report.json"
OUT = ROOT / "validation" / "out"
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
TAG = re.compile(r"([-+\u2212]?\d+(?:\.\d+)?(?:e[-+\u2212]?\d+)?)\s*(%?)\s*<!-- (report|out): ([\w.]+) -->")


def quoted(text: str) -> list[tuple[str, str, str, str]]:
    """(number, percent sign or '', 'report' or 'out', key) of every tagged figure in a page."""
    return TAG.findall(text)


def half_unit(number: str) -> float:
    """Half a unit of the last digit of a quoted number: 2.4 -> 0.05, 1.4e-7 -> 0.05e-7."""
    mantissa, _, exponent = number.replace("\u2212", "-").lstrip("+-").partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 0.5 * 10.0 ** (-decimals) * 10.0 ** int(exponent or 0)


def report_value(report: dict, key: str) -> float:
    """The value a tag names: ``case.quantity.field`` under ``cases.<case>.checks``."""
    case, quantity, field = key.split(".")
    try:
        return float(report["cases"][case]["checks"][quantity][field])
    except KeyError:
        raise AssertionError(f"{key}: not in {REPORT.relative_to(ROOT)}") from None


def out_value(key: str) -> float:
    """The value an ``out:`` tag names: ``script.a.b`` is ``figures.a.b`` of
    ``validation/out/script.json``."""
    script, _, path = key.partition(".")
    file = OUT / f"{script}.json"
    if not file.is_file():
        raise AssertionError(f"{key}: {file.relative_to(ROOT)} does not exist")
    node = json.loads(file.read_text())["figures"]
    try:
        for part in path.split("."):
            node = node[part]
        return float(node)
    except (KeyError, TypeError):
        raise AssertionError(f"{key}: figures.{path} not in {file.relative_to(ROOT)}") from None


def test_half_unit_and_the_tag_pattern():
    assert half_unit("2.4") == pytest.approx(0.05)
    assert half_unit("17") == pytest.approx(0.5)
    assert half_unit("1.4e-7") == pytest.approx(0.05e-7)
    found = quoted("off by \u22121.6 %<!-- report: a.b.error --> and 3<!-- report: c.d.simcat -->"
                   " and 2e-7<!-- out: s.x.y -->")
    assert found == [("\u22121.6", "%", "report", "a.b.error"), ("3", "", "report", "c.d.simcat"),
                     ("2e-7", "", "out", "s.x.y")]


def test_an_out_tag_reads_the_scripts_json_and_names_what_it_lacks(tmp_path, monkeypatch):
    monkeypatch.setattr(sys.modules[__name__], "OUT", tmp_path)
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path.parent)
    (tmp_path / "demo.json").write_text(json.dumps({"figures": {"hinge": {"1e5": {"error": 1.8e-6}}}}))
    assert out_value("demo.hinge.1e5.error") == 1.8e-6
    lacks = r"demo\.hinge\.1e4\.error: figures\.hinge\.1e4\.error not in .*demo\.json"
    with pytest.raises(AssertionError, match=lacks):
        out_value("demo.hinge.1e4.error")
    with pytest.raises(AssertionError, match=r"other\.a: .*other\.json does not exist"):
        out_value("other.a")


def test_every_tagged_figure_equals_the_report():
    report = json.loads(REPORT.read_text())
    seen = 0
    wrong = []
    for page in PAGES:
        for number, percent, source, key in quoted(page.read_text(encoding="utf-8")):
            seen += 1
            value = float(number.replace("\u2212", "-"))
            tol = half_unit(number)
            if percent:
                value, tol = value / 100, tol / 100
            got = report_value(report, key) if source == "report" else out_value(key)
            if key.endswith("error"):
                value, got = abs(value), abs(got)
            # a hair of slack for the binary representation of the rounding boundary
            if abs(got - value) > tol * (1 + 1e-9):
                wrong.append(f"{page.relative_to(ROOT)}: {number}{percent} tagged {source}: {key}, file {got:.6g}")
    assert seen >= 10, f"only {seen} tagged figures"
    assert not wrong, "\n".join(wrong)


def test_the_committed_report_passed_and_says_how_it_was_made():
    report = json.loads(REPORT.read_text())
    assert report["passed"] is True
    for key in ("generated", "quick", "machine", "simcat_version"):
        assert key in report


def test_each_scripts_json_says_how_it_was_made():
    files = sorted(OUT.glob("*.json"))
    assert files, f"no JSON in {OUT.relative_to(ROOT)}"
    for file in files:
        record = json.loads(file.read_text())
        for key in ("script", "generated", "machine", "figures"):
            assert key in record, f"{file.relative_to(ROOT)}: no {key!r}"
        assert (ROOT / record["script"]).is_file(), f"{file.relative_to(ROOT)}: script {record['script']} missing"
        assert record["script"] == f"validation/{file.stem}.py"
