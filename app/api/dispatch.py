"""A request's job in the validation pool (app/api/pool.py), and the pool's refusals as problems.

``run_job`` runs it cancelled as soon as the client disconnects (queued: dropped; running: its
worker is killed and replaced); ``busy`` is the 503 of a full queue, ``crashed`` the 503 of a worker
that died, ``over_budget`` the 422 of a job a budget stopped (naming the CLI command that checks the
files without limits).
"""
from __future__ import annotations

import asyncio
import shlex
from typing import NoReturn

from starlette.requests import Request

from app.api.pool import BudgetExceeded, ValidationPool
from app.api.problems import BUDGET_EXCEEDED, Problem


class ClientGone(Exception):
    """The client disconnected while its job was queued or running (the job was cancelled)."""


async def run_job(request: Request, pool: ValidationPool, fn, *args):
    """``pool.run(fn, *args)``, cancelled (queued: dropped; running: its worker is killed and
    replaced) as soon as the client disconnects: then ``ClientGone``."""
    job = asyncio.ensure_future(pool.run(fn, *args))
    receive = request.receive

    async def watch() -> None:
        # the body is complete: the next message is the disconnect (or the end of the response)
        while (await receive())["type"] != "http.disconnect":
            pass
        job.cancel()

    watcher = asyncio.ensure_future(watch())
    try:
        return await job
    except asyncio.CancelledError:
        if not watcher.done() or watcher.cancelled() or watcher.exception() is not None:
            job.cancel()                 # we are being cancelled ourselves: take the job along
            raise
        raise ClientGone() from None
    finally:
        watcher.cancel()
        if not job.done():
            job.cancel()


def busy(request: Request) -> NoReturn:
    """503 + Retry-After: the validation queue is full (or no admission slot is free)."""
    settings = request.app.state.settings
    raise Problem(503, "The validation queue is full; retry later.",
                  headers={"Retry-After": str(settings.retry_after_seconds)},
                  retry_after=settings.retry_after_seconds)


def crashed(request: Request, worker: str) -> Problem:
    """503 + Retry-After: the ``worker`` ("validation", "fixing") died running the job."""
    seconds = request.app.state.settings.retry_after_seconds
    return Problem(503, f"The {worker} worker stopped unexpectedly; try again.",
                   headers={"Retry-After": str(seconds)}, retry_after=seconds)


_BUDGETS = {"wall": ("wall-clock time", "s", "MD5LINT_JOB_TIMEOUT_SECONDS"),
            "cpu": ("CPU time", "s", "MD5LINT_JOB_CPU_SECONDS"),
            "memory": ("memory", "MB", "MD5LINT_WORKER_MEMORY_MB")}


def over_budget(e: BudgetExceeded, files: list, mesh: str | None, query: dict) -> Problem:
    """The 422 of a job stopped by a budget: which one, and the CLI command without limits."""
    what, unit, setting = _BUDGETS[e.kind]
    limit = f" of {e.limit:g} {unit}" if e.limit else ""
    names = [name for name, _, _ in files]
    words = ["md5lint", "check"]
    for option in ("select", "ignore"):
        value = ",".join(query.get(option, ()))
        if value and len(value) <= 200:
            words += [f"--{option}", value]
    if mesh:
        words += ["--mesh", mesh]
    words += names[:8]
    command = " ".join(shlex.quote(w) for w in words) + (" ..." if len(names) > 8 else "")
    return Problem(
        422,
        f"{str(e)[:1].upper()}{str(e)[1:]}. This service limits each validation ({setting}); "
        f"run `{command}` locally to check it without limits.",
        title=f"Validation exceeded its {what} budget{limit}",
        type=BUDGET_EXCEEDED, budget=e.kind, limit=e.limit, used=e.used, command=command)
