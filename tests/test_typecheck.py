"""The type checker on simcat/: no errors.

mypy runs at the level set in pyproject.toml's ``[tool.mypy]`` (its defaults: the bodies of
annotated functions checked, no ``--strict``; numpy's stubs; packages without stubs, such as
capytaine, taken as Any). Any error fails the test, which lists each one as mypy prints it
(``file:line: error: ... [code]``); run ``mypy simcat`` from the repository root to see them.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ERROR = re.compile(r"^simcat/[^:]+\.py:\d+: error: ")


def errors_of(output: str) -> list[str]:
    """The error lines of mypy's output (its notes and summary left out)."""
    return [line for line in output.splitlines() if ERROR.match(line)]


def mypy_errors() -> list[str]:
    """The errors of ``mypy simcat`` (run from the repository root)."""
    pytest.importorskip("mypy")
    run = subprocess.run([sys.executable, "-m", "mypy", "simcat", "--no-color-output", "--no-error-summary"],
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    if run.returncode not in (0, 1) or "error: " in run.stderr:
        raise RuntimeError(f"mypy did not run: {run.stderr or run.stdout}")
    found = errors_of(run.stdout)
    if run.returncode == 1 and not found:
        raise RuntimeError(f"mypy failed without an error line this test reads: {run.stdout}")
    return found


def test_no_type_errors() -> None:
    found = mypy_errors()
    assert not found, f"{len(found)} mypy errors (run `mypy simcat`):\n" + "\n".join(found)


def test_errors_of_reads_error_lines_only() -> None:
    output = ("simcat/a.py:3: error: Incompatible types in assignment  [assignment]\n"
              "simcat/a.py:3: note: Possible overload variants:\n"
              "simcat/sub/b.py:12: error: Item \"None\" of \"X | None\" has no attribute \"y\"  [union-attr]\n"
              "Found 2 errors in 2 files (checked 3 source files)\n")
    assert errors_of(output) == [output.splitlines()[0], output.splitlines()[2]]
    assert errors_of("Success: no issues found in 136 source files\n") == []
