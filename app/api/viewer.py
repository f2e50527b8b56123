"""The web page's two helper routes: ``POST /preview`` (3D data of the uploaded models) and
``POST /report/sarif`` (a report JSON the page already has, as SARIF 2.1.0).

``POST /preview`` takes the same inputs as ``POST /validate`` (multipart ``file`` parts with an
optional ``mesh`` field, or a raw body with ``?filename=``), goes through the same admission slot,
body spooling and worker pool with its budgets, and answers ``application/vnd.md5lint.preview``:
the binary payload app/preview.py documents. Files are read in the worker and discarded; nothing
is stored. A file that cannot be previewed only gets notes in the payload (200), never an error.

``POST /report/sarif`` takes a report (``application/json``, at most ``MAX_REPORT_BYTES``),
validates it with ``schemas.report.Report`` and answers the SARIF document of
``app.formats.sarif`` for it, without any file: nothing is re-uploaded or re-checked. The upload
has no folder on the server, so the SARIF has no ``originalUriBaseIds`` (it would name the
server's working folder); the artifact URIs stay relative to ``%SRCROOT%``.
"""
from __future__ import annotations

import asyncio
import json
from typing import Annotated, Literal

import anyio.to_thread
from fastapi import APIRouter, Depends, Query, Request
from fastapi.responses import Response
from pydantic import ValidationError
from starlette.requests import ClientDisconnect

from app import preview
from app.api import uploads
from app.api.bodies import RequestBodies
from app.api.deps import get_pool, require_token
from app.api.pool import BudgetExceeded, QueueFull, ValidationPool, WorkerCrashed
from app.api.problems import BUDGET_EXCEEDED, Problem, responses

Kind = Literal["md5mesh", "md5anim", "md5camera", "def", "mesh", "anim", "camera"]

viewer = APIRouter(dependencies=[Depends(require_token)], tags=["web page"])

PREVIEW_TYPE = "application/vnd.md5lint.preview"
SARIF_TYPE = "application/sarif+json"
MAX_REPORT_BYTES = 32 * 1024 * 1024

_PREVIEW_BODY = {"requestBody": {"required": True, "content": {
    "multipart/form-data": {"schema": {"type": "object", "properties": {
        "file": {"type": "array", "items": {"type": "string", "format": "binary"}},
        "mesh": {"type": "string", "description": "File name of the uploaded mesh the anims pair with"}},
        "required": ["file"]}},
    "application/octet-stream": {"schema": {"type": "string", "format": "binary"}},
    "text/plain": {"schema": {"type": "string"}}}}}

_REPORT_BODY = {"requestBody": {"required": True, "content": {
    "application/json": {"schema": {"$ref": "#/components/schemas/ValidationReport"}}}}}


def _busy(request: Request) -> None:
    seconds = request.app.state.settings.retry_after_seconds
    raise Problem(503, "The validation queue is full; retry later.",
                  headers={"Retry-After": str(seconds)}, retry_after=seconds)


async def _run(request: Request, pool: ValidationPool, *args):
    """``pool.run(preview.build, *args)``, cancelled when the client disconnects."""
    job = asyncio.ensure_future(pool.run(preview.build, *args))

    async def watch() -> None:
        while (await request.receive())["type"] != "http.disconnect":
            pass
        job.cancel()

    watcher = asyncio.ensure_future(watch())
    try:
        return await job
    except asyncio.CancelledError:
        if not watcher.done() or watcher.cancelled() or watcher.exception() is not None:
            job.cancel()
            raise
        raise Problem(400, "The client closed the connection before the preview was ready.") from None
    finally:
        watcher.cancel()
        if not job.done():
            job.cancel()


@viewer.post(
    "/preview",
    summary="3D preview data of uploaded models (the web page's viewer)",
    response_model=None,
    openapi_extra=_PREVIEW_BODY,
    responses={200: {"content": {PREVIEW_TYPE: {}},
                     "description": "The preview payload (app/preview.py: MD5P header + arrays)"},
               **responses(400, 401, 408, 413, 415, 422, 503)},
)
async def post_preview(
    request: Request,
    filename: Annotated[str | None, Query(max_length=1024,
                                          description="Raw body: the file's name (sets its kind by extension)")] = None,
    kind: Annotated[Kind | None, Query(description="Raw body: force the file kind")] = None,
    mesh: Annotated[str | None, Query(max_length=1024,
                                      description="File name of the uploaded mesh the anims pair with")] = None,
    pool: ValidationPool = Depends(get_pool),
) -> Response:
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
        try:
            body = await _run(request, pool, files, mesh)
        except QueueFull:
            _busy(request)
        except WorkerCrashed:
            seconds = state.settings.retry_after_seconds
            raise Problem(503, "The preview worker stopped unexpectedly; try again.",
                          headers={"Retry-After": str(seconds)}, retry_after=seconds) from None
        except BudgetExceeded as e:
            raise Problem(422, f"{str(e)[:1].upper()}{str(e)[1:]} while building the preview; the "
                               "report is not affected.",
                          title="The preview exceeded its budget", type=BUDGET_EXCEEDED,
                          budget=e.kind, limit=e.limit, used=e.used) from None
    return Response(content=body, media_type=PREVIEW_TYPE, headers={"Cache-Control": "no-store"})


async def _read_json(request: Request, limit: int) -> bytes:
    media = request.headers.get("content-type", "").split(";", 1)[0].strip().lower()
    if media != "application/json":
        raise Problem(415, f"Unsupported Content-Type {media!r}: send the report as application/json.")
    length = request.headers.get("content-length", "").strip()
    if length.isdigit() and int(length) > limit:
        raise Problem(413, f"The report is larger than {limit:,} bytes.", limit=limit)
    chunks, size = [], 0
    try:
        async for chunk in request.stream():
            size += len(chunk)
            if size > limit:
                raise Problem(413, f"The report is larger than {limit:,} bytes.", limit=limit)
            chunks.append(chunk)
    except ClientDisconnect:
        raise Problem(400, "The client closed the connection before the body was complete.") from None
    if not size:
        raise Problem(400, "No report: the request body is empty.")
    return b"".join(chunks)


def _sarif(body: bytes) -> bytes:
    from app.formats import RenderContext
    from app.formats import sarif
    from schemas.report import Report

    try:
        data = json.loads(body)
    except (ValueError, RecursionError) as e:
        raise Problem(400, f"The body is not JSON: {str(e)[:200]}") from None
    try:
        report = Report.model_validate(data)
    except ValidationError as e:
        errors = [{"location": "body." + ".".join(str(p) for p in err.get("loc", ())),
                   "message": err.get("msg", "invalid")} for err in e.errors()[:20]]
        raise Problem(422, f"The body is not an md5lint report ({e.error_count()} problem"
                           f"{'s' if e.error_count() != 1 else ''}; first: {errors[0]['location']}: "
                           f"{errors[0]['message']}).", errors=errors) from None
    doc = json.loads(sarif.render(RenderContext(report=report)))
    for run in doc.get("runs", ()):
        run.pop("originalUriBaseIds", None)     # the server's working folder means nothing here
    return json.dumps(doc, ensure_ascii=False, indent=2).encode()


@viewer.post(
    "/report/sarif",
    summary="A report (as /validate returns it) converted to SARIF 2.1.0",
    response_model=None,
    openapi_extra=_REPORT_BODY,
    responses={200: {"content": {SARIF_TYPE: {}}, "description": "The SARIF 2.1.0 log"},
               **responses(400, 401, 413, 415, 422)},
)
async def report_sarif(request: Request) -> Response:
    body = await _read_json(request, MAX_REPORT_BYTES)
    text = await anyio.to_thread.run_sync(_sarif, body)
    return Response(content=text, media_type=SARIF_TYPE,
                    headers={"Content-Disposition": 'attachment; filename="md5lint.sarif"'})
