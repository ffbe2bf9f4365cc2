"""The figures a validation script measures, written as JSON beside its printed text.

``write_figures(__file__, {...})`` writes ``validation/out/<script>.json`` atomically (a
temporary file moved into place): ``{"script", "generated", "machine", "figures"}``, the
figures a nested mapping of plain numbers. A page quotes one as
``1.8e-6<!-- out: connectors_penalty.hinge.1e5.error -->`` (the script's name, then the dotted
path under ``figures``); tests/test_validate_numbers.py holds the quoted figure to the file.
"""

from __future__ import annotations

import datetime
import json
import os
import platform
from pathlib import Path
from typing import Any

OUT = Path(__file__).resolve().parent / "out"


def write_figures(script: str, figures: dict[str, Any]) -> Path:
    """Write ``figures`` to ``validation/out/<stem of script>.json`` atomically.

    Parameters
    ----------
    script : str
        The script's path (its ``__file__``); its stem names the file.
    figures : dict
        Nested mapping of str keys (no dots) to numbers, in the units the script prints.

    Returns
    -------
    Path
        The file written.
    """
    name = Path(script).stem
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / f"{name}.json"
    record = {"script": f"validation/{name}.py",
              "generated": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
              "machine": f"{platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}",
              "figures": figures}
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, path)
    return path
