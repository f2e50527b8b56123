"""Helpers shared by the test modules."""
from __future__ import annotations

import os

from app.pipeline import InputFile, check, make_report  # noqa: F401  (re-exported for the tests)
from app.plan import Plan  # noqa: F401
from rules.config import LintConfig
from rules.engine import resolve  # noqa: F401


def on_disk(files: list[InputFile]) -> bool:
    """True when every input is a real file of the same size (as the CLI's inputs are)."""
    try:
        return bool(files) and all(os.path.isfile(f.path) and os.path.getsize(f.path) == len(f.data)
                                   for f in files)
    except (OSError, ValueError):
        return False


def check_files(files: list[InputFile], config: LintConfig | None = None, *, mesh: str | None = None,
                disk: bool | None = None, **plan):
    """The check pipeline on ``files`` with a plan from ``config`` (disk access when the inputs are
    real files, as for the CLI, unless ``disk`` says otherwise)."""
    p = Plan(rc=resolve(config), disk=on_disk(files) if disk is None else disk, **plan)
    return check(p, files, mesh)
