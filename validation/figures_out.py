"""The figures a validation script measures, written as JSON beside its printed text.

``write_figures(__file__, {...})`` writes ``validation/out/<script>.json`` atomically (a
temporary file moved into place): ``{"script", "generated", "machine", "figures"}``, the
figures a nested mapping of plain numbers. A page quotes one as
``1.8e-6<!-- out: connectors_penalty.hinge.1e5.error -->`` (the script's name, then the dotted
path under ``figures``); tests/test_validate_numbers.py holds the quoted figure to the file.

A benchmark that prints text keeps a copy of it (``with captured() as text:``) and parses its own
output into figures; ``from_text(script, parse)`` rebuilds the JSON of a stored output
(``validation/out/<script>.txt``) without rerunning it, dated by the commit that stored that
text.
"""

from __future__ import annotations

import contextlib
import datetime
import io
import json
import os
import platform
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, TextIO

OUT = Path(__file__).resolve().parent / "out"


def write_figures(script: str, figures: dict[str, Any], *, generated: str | None = None,
                  machine: str | None = None) -> Path:
    """Write ``figures`` to ``validation/out/<stem of script>.json`` atomically.

    Parameters
    ----------
    script : str
        The script's path (its ``__file__``); its stem names the file.
    figures : dict
        Nested mapping of str keys (no dots) to numbers, in the units the script prints.
    generated, machine : str, optional
        When and where the figures were measured (default: now, this machine).

    Returns
    -------
    Path
        The file written.
    """
    name = Path(script).stem
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / f"{name}.json"
    record = {"script": f"validation/{name}.py",
              "generated": generated or datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
              "machine": machine or f"{platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}",
              "figures": figures}
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, path)
    return path


class _Tee(io.StringIO):
    """A text buffer that also writes through to ``out``."""

    def __init__(self, out: TextIO) -> None:
        super().__init__()
        self._out = out

    def write(self, text: str) -> int:
        self._out.write(text)
        return super().write(text)


@contextlib.contextmanager
def captured() -> Iterator[io.StringIO]:
    """Print as usual and keep a copy: ``with captured() as text: ...; text.getvalue()``."""
    tee = _Tee(sys.stdout)
    with contextlib.redirect_stdout(tee):
        yield tee


def from_text(script: str, parse: Callable[[str], dict[str, Any]], text_file: str | None = None) -> Path:
    """Write ``validation/out/<script>.json`` from a stored printed output (default
    ``validation/out/<script>.txt``), parsed by ``parse``; dated by the commit that stored the
    text (its committer date), the machine being the one that printed it.

    Returns
    -------
    Path
        The file written.
    """
    name = Path(script).stem
    source = Path(text_file) if text_file else OUT / f"{name}.txt"
    date = subprocess.run(["git", "log", "-1", "--format=%cd", "--date=format-local:%Y-%m-%d %H:%M UTC",
                           "--", source.name], cwd=source.parent, capture_output=True, text=True,
                          env=dict(os.environ, TZ="UTC")).stdout.strip()
    stamp = f"{date or 'uncommitted'}: parsed from validation/out/{source.name}"
    return write_figures(script, parse(source.read_text()), generated=stamp,
                         machine=f"the machine that printed validation/out/{source.name} (see that text)")
