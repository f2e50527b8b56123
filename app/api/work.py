"""The validation job itself: plain data in, JSON bytes out.

It runs in a pool worker (a process by default), so everything here is picklable and top-level.
It runs the same check pipeline as the CLI (app/pipeline.py), with the Plan the route built from
the request's parameters (``plan_for``: the REST service never reads the disk).
"""
from __future__ import annotations

import json


def plan_for(query: dict, fail_on: str):
    """The Plan of a request's parameters (raises ``rules.engine.ConfigError``: the route answers 422)."""
    from app.plan import Plan
    from rules.config import LintConfig
    from rules.engine import resolve

    return Plan(rc=resolve(LintConfig(**query)), fail_on=fail_on, disk=False)


def validate(files: list[tuple[str, bytes, str | None]], plan, mesh: str | None) -> bytes:
    """Check ``files`` (name, data, forced kind) together; return the report JSON with its verdict.

    The same steps as ``md5lint check --isolated --format json`` (inline suppressions included),
    without disk access."""
    from app.pipeline import InputFile, check, make_report, verdict

    reports = check(plan, [InputFile(path=name, data=data, kind=kind) for name, data, kind in files], mesh)
    report = make_report(reports).model_dump(mode="json")
    report["verdict"] = verdict((fr, plan.fail_on) for fr in reports)
    return json.dumps(report, ensure_ascii=False, separators=(",", ":")).encode()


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
    import app.pipeline  # noqa: F401
    import schemas.reader  # noqa: F401

    registry.all_rules()
    return True
