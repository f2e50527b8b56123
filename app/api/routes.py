"""The service's routes: /validate, /rules, /healthz, /readyz, /version.

``POST /validate``, in order: its parameters (bounded: at most ``MAX_SELECTORS`` selectors, so
resolving them costs the event loop little; the plan is cached), its media type, then an
admission slot (app/api/admission.py; none free: 503 + Retry-After, the body unread), its body
(app/api/uploads.py: spooled within the memory budget), the report cache, and the job in the
pool (app/api/pool.py) -- cancelled as soon as the client disconnects. Whatever happens, the
request's temporary files are deleted and its slot is freed before it ends.
"""
from __future__ import annotations

import asyncio
import logging
import platform
import shlex
from typing import Annotated, Literal

import anyio.to_thread
from fastapi import APIRouter, Depends, Query, Request
from fastapi.responses import HTMLResponse, JSONResponse, Response

from app import __version__
from app.api import ruledocs, uploads, work
from app.api.admission import Admission
from app.api.bodies import RequestBodies
from app.api.cache import cache_key
from app.api.deps import get_pool, require_token
from app.api.models import VALIDATE_BODY, Health, Ready, RuleDetail, ValidationReport, VersionInfo
from app.api.pool import BudgetExceeded, QueueFull, ValidationPool, WorkerCrashed
from app.api.problems import BUDGET_EXCEEDED, Problem, responses
from app.api.work import OnDisk
from app.settings import Settings, get_settings
from rules import registry
from rules.engine import ConfigError

log = logging.getLogger("md5lint.api")

probes = APIRouter(tags=["service"])
api = APIRouter(dependencies=[Depends(require_token)])

HASH_INLINE_BYTES = 1024 * 1024
MAX_SELECTORS = 256          # select + ignore together, after splitting on commas

Kind = Literal["md5mesh", "md5anim", "md5camera", "def", "mesh", "anim", "camera"]
FailOn = Literal["error", "warning", "info", "never", "none"]    # none: an alias of never


def _selectors(values: list[str] | None) -> tuple[str, ...]:
    out: list[str] = []
    for v in values or ():
        out.extend(s.strip() for s in v.split(",") if s.strip())
    return tuple(dict.fromkeys(out))        # repeats change nothing: resolve each once


class _ClientGone(Exception):
    """The client disconnected while its job was queued or running (the job was cancelled)."""


async def _run_job(request: Request, pool: ValidationPool, *args):
    """``pool.run(work.validate, *args)``, cancelled (queued: dropped; running: its worker is
    killed and replaced) as soon as the client disconnects."""
    job = asyncio.ensure_future(pool.run(work.validate, *args))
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
        raise _ClientGone() from None
    finally:
        watcher.cancel()
        if not job.done():
            job.cancel()


@api.post(
    "/validate",
    summary="Validate one file, or a mesh with its anims",
    response_model=None,
    openapi_extra=VALIDATE_BODY,
    responses={200: {"model": ValidationReport,
                     "description": "The report (also for invalid or unparseable models)"},
               **responses(400, 401, 408, 413, 414, 415, 422, 503)},
)
async def validate(
    request: Request,
    select: Annotated[list[str] | None, Query(
        description="Rules to run: codes, code prefixes, names or ALL (comma separated or repeated)")] = None,
    ignore: Annotated[list[str] | None, Query(description="Rules to skip (same forms as select)")] = None,
    fail_on: Annotated[FailOn, Query(description="Lowest severity that makes the verdict invalid (never/none: always valid)")] = "error",
    filename: Annotated[str | None, Query(max_length=1024,
                                          description="Raw body: the file's name (sets its kind by extension)")] = None,
    kind: Annotated[Kind | None, Query(description="Raw body: force the file kind")] = None,
    mesh: Annotated[str | None, Query(max_length=1024,
                                      description="File name of the uploaded mesh the anims pair with")] = None,
    pool: ValidationPool = Depends(get_pool),
) -> Response:
    query: dict = {}
    if select is not None:
        query["select"] = _selectors(select)
    if ignore is not None:
        query["ignore"] = _selectors(ignore)
    count = sum(len(v) for v in query.values())
    if count > MAX_SELECTORS:
        msg = (f"{count} selectors in select and ignore; at most {MAX_SELECTORS} are accepted "
               "(use code prefixes such as MD4 to select whole groups).")
        raise Problem(422, msg, errors=[{"location": "query", "message": msg}], limit=MAX_SELECTORS)
    fail_on = "never" if fail_on == "none" else fail_on
    try:
        plan = work.plan_for(query, fail_on)
    except ConfigError as e:
        raise Problem(422, str(e), errors=[{"location": "query", "message": str(e)}]) from None
    media = uploads.check_media_type(request)
    state = request.app.state
    slot = state.admission.enter()
    if slot is None:
        _busy(request)
    with slot, RequestBodies(state.body_memory, state.settings.spool_threshold_bytes,
                             state.spool_folder) as bodies:
        files, mesh = await uploads.read_files(request, media, bodies, filename=filename, kind=kind,
                                               mesh=mesh)
        slot.received()
        cache = state.cache
        key = None
        if cache.enabled:
            if any(isinstance(d, OnDisk) for _, d, _ in files) or \
                    sum(len(d) for _, d, _ in files) > HASH_INLINE_BYTES:
                key = await anyio.to_thread.run_sync(cache_key, files, query, mesh, fail_on)
            else:
                key = cache_key(files, query, mesh, fail_on)
            hit = cache.get(key)
            if hit is not None:
                return Response(content=hit, media_type="application/json")
        try:
            body = await _run_job(request, pool, files, plan, mesh)
        except QueueFull:
            _busy(request)
        except WorkerCrashed:
            raise Problem(503, "The validation worker stopped unexpectedly; try again.",
                          headers={"Retry-After": str(state.settings.retry_after_seconds)},
                          retry_after=state.settings.retry_after_seconds) from None
        except BudgetExceeded as e:
            raise _over_budget(e, files, mesh, query) from None
        except _ClientGone:
            # nobody reads this: the job was cancelled because the client went away
            raise Problem(400, "The client closed the connection before the report was ready.") from None
    if key is not None:
        cache.put(key, body)
    return Response(content=body, media_type="application/json")


_BUDGETS = {"wall": ("wall-clock time", "s", "MD5LINT_JOB_TIMEOUT_SECONDS"),
            "cpu": ("CPU time", "s", "MD5LINT_JOB_CPU_SECONDS"),
            "memory": ("memory", "MB", "MD5LINT_WORKER_MEMORY_MB")}


def _over_budget(e: BudgetExceeded, files: list, mesh: str | None, query: dict) -> Problem:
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


def _busy(request: Request) -> None:
    settings: Settings = request.app.state.settings
    raise Problem(503, "The validation queue is full; retry later.",
                  headers={"Retry-After": str(settings.retry_after_seconds)},
                  retry_after=settings.retry_after_seconds)


def _wants_html(request: Request, fmt: str | None) -> bool:
    if fmt is not None:
        return fmt == "html"
    accept = request.headers.get("accept", "")
    first = accept.split(",", 1)[0].split(";", 1)[0].strip().lower()
    return first in ("text/html", "application/xhtml+xml")


Format = Literal["json", "html"]


@api.get("/rules", summary="The rule catalogue", response_model=list[RuleDetail],
         responses={200: {"content": {"text/html": {}}}, **responses(401, 422)})
async def list_rules(request: Request,
                     format: Annotated[Format | None, Query(description="json (default) or html")] = None):
    if _wants_html(request, format):
        return HTMLResponse(ruledocs.catalogue_html())
    return JSONResponse(ruledocs.catalogue())


@api.get("/rules/{code_or_name}", summary="One rule's documentation", response_model=RuleDetail,
         responses={200: {"content": {"text/html": {}}}, **responses(401, 404, 422)})
async def get_rule(request: Request, code_or_name: str,
                   format: Annotated[Format | None, Query(description="json (default) or html")] = None):
    r = registry.get(code_or_name.strip())
    if r is None:
        raise Problem(404, f"No rule with code or name {code_or_name!r}.")
    if _wants_html(request, format):
        return HTMLResponse(ruledocs.rule_html(r))
    return JSONResponse(ruledocs.rule_detail(r))


@api.get("/version", summary="Tool and ruleset version", response_model=VersionInfo,
         responses=responses(401))
async def version() -> VersionInfo:
    return VersionInfo(name="md5lint", version=__version__, rules=len(registry.all_rules()),
                       python=platform.python_version())


@probes.get("/healthz", summary="Liveness: the process answers", response_model=Health)
async def healthz() -> Health:
    return Health(status="ok")


@probes.get("/readyz", summary="Readiness: the validation pool can take work", response_model=Ready,
            responses=responses(503))
async def readyz(request: Request, pool: ValidationPool = Depends(get_pool),
                 settings: Settings = Depends(get_settings)):
    admission: Admission = request.app.state.admission
    counts = {"running": pool.running, "queued": pool.queued, "receiving": admission.receiving,
              "in_flight": admission.in_flight, "capacity": admission.capacity}
    retry = {"Retry-After": str(settings.retry_after_seconds)}
    if not pool.ready:
        raise Problem(503, "The validation pool is starting.", headers=retry, **counts)
    if admission.full:
        raise Problem(503, "Every admission slot is taken (receiving, queued or running).",
                      headers=retry, **counts)
    return Ready(status="ready", executor=pool.mode, running_and_queued=pool.in_flight, **counts)
