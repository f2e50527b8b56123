"""The validation job itself: plain data in, JSON bytes out.

It runs in a pool worker (a process by default), so everything here is picklable and
top-level. It calls the same service function as the CLI.
"""
from __future__ import annotations

import json

from schemas.report import SEVERITY_RANK

FAIL_ON = ("error", "warning", "info", "never", "none")


def verdict(report: dict, fail_on: str) -> str:
    """``invalid`` when any diagnostic is at or above ``fail_on`` (``never``/``none``: never)."""
    if fail_on in ("never", "none"):
        return "valid"
    threshold = SEVERITY_RANK[fail_on]
    for f in report["files"]:
        for d in f["diagnostics"]:
            if SEVERITY_RANK.get(d["severity"], 0) >= threshold:
                return "invalid"
    return "valid"


def validate(files: list[tuple[str, bytes, str | None]], config: dict, mesh: str | None,
             fail_on: str) -> bytes:
    """Check ``files`` (name, data, forced kind) together; return the report JSON with verdict.

    The same steps as ``md5lint check --isolated --format json``: one ``check_files`` call, which
    also applies the inline ``// md5lint: ignore[...]`` suppressions (and MD901) of each file.
    """
    from app.service import InputFile, check_files, make_report
    from rules.config import LintConfig
    from rules.engine import resolve

    rc = resolve(LintConfig(**config))
    inputs = [InputFile(path=name, data=data, kind=kind) for name, data, kind in files]
    reports = check_files(inputs, rc, mesh=mesh, disk=False)
    report = make_report(reports).model_dump(mode="json")
    report["verdict"] = verdict(report, fail_on)
    return json.dumps(report, ensure_ascii=False, separators=(",", ":")).encode()


def check_config(config: dict) -> None:
    """Raise ``rules.engine.ConfigError`` for unknown selectors (cheap; runs in the event loop)."""
    from rules.config import LintConfig
    from rules.engine import resolve

    resolve(LintConfig(**config))


def worker_init(parent_pid: int) -> None:
    """In each pool process: exit as soon as the server process is gone (even after a SIGKILL),
    so no worker is ever left behind."""
    import os
    import threading
    import time

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(1.0)
        os._exit(0)

    threading.Thread(target=watch, name="md5lint-parent-watch", daemon=True).start()


def warm_up() -> bool:
    """Import the engine and build the rule catalogue once in a fresh worker."""
    from rules import registry
    import app.service  # noqa: F401
    import schemas.reader  # noqa: F401

    registry.all_rules()
    return True
