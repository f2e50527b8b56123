"""The validation job itself: plain data in, JSON bytes out.

It runs in a pool worker (a process by default), so everything here is picklable and top-level.
It runs the same check pipeline as the CLI (app/pipeline.py), with the Plan built from the
request's parameters (app/api/options.py, ``plan_for``: the REST service never reads the disk).

A file's data is its ``bytes`` (small uploads) or :class:`OnDisk`, the temporary file the server
spooled a large upload into (app/api/bodies.py): the worker reads it itself, so the event-loop
process neither copies nor pickles it. That file is the server's own, never a client-given path.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache


@dataclass(frozen=True)
class OnDisk:
    """An upload the server spooled to a temporary file (``path``, ``size`` bytes)."""

    path: str
    size: int

    def __len__(self) -> int:
        return self.size


def load(data: "bytes | OnDisk") -> bytes:
    """The bytes of one file's data."""
    if isinstance(data, OnDisk):
        with open(data.path, "rb") as f:
            return f.read()
    return data


def plan_for(query: dict, fail_on: str):
    """The Plan of a request's parameters (raises ``rules.engine.ConfigError``: app/api/options.py
    answers 422).

    Recent plans are reused: resolving a long selector list is the one step of a request that runs
    in the event loop (app/api/options.py bounds how many selectors it takes)."""
    return _plan(tuple(sorted((k, tuple(v)) for k, v in query.items())), fail_on)


@lru_cache(maxsize=64)
def _plan(query: tuple, fail_on: str):
    from app.plan import Plan
    from rules.config import LintConfig
    from rules.engine import resolve

    return Plan(rc=resolve(LintConfig(**dict(query))), fail_on=fail_on, disk=False)


def validate(files: list[tuple[str, "bytes | OnDisk", str | None]], plan, mesh: str | None) -> bytes:
    """Check ``files`` (name, data, forced kind) together; return the report JSON with its verdict.

    The same steps as ``md5lint check --isolated --format json`` (inline suppressions included),
    without disk access."""
    from app.pipeline import InputFile, check, make_report, verdict

    inputs = [InputFile(path=name, data=load(data), kind=kind) for name, data, kind in files]
    del files
    reports = check(plan, inputs, mesh)     # a MemoryError (the worker's memory budget) propagates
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
