"""``POST /fix``: the fixes of ``md5lint check --fix`` applied to uploaded files.

The same inputs as ``POST /validate`` (a raw body with ``?filename=``, or multipart ``file`` parts
with an optional ``mesh`` field; ``select``/``ignore``/``fail_on``), plus ``unsafe_fixes``. It goes
through the same steps as /validate (app/api/routes.py: bounded parameters, media type, an
admission slot before the body is read, spooled bodies, the job in the worker pool with its
budgets, cancelled when the client disconnects: app/api/dispatch.py); the job is
``app.fix.service_job``. Nothing is
stored and nothing is cached.

Responses:

* a raw body (one file): the fixed file itself (``application/octet-stream``, ``Content-Disposition:
  attachment`` with the file's name), the original bytes when nothing changed; the counts in
  headers: ``X-Md5lint-Fixed`` (fixes applied), ``X-Md5lint-Unsafe-Fixed``, ``X-Md5lint-Remaining``
  (findings left), ``X-Md5lint-Verdict`` (of what is left, against ``fail_on``),
  ``X-Md5lint-Changed`` (true/false), ``X-Md5lint-Unsafe-Fixable`` (left findings an unsafe fix would
  repair) and, when the file was left untouched, ``X-Md5lint-Refused`` (why, ASCII).
* multipart: JSON ``{files: [{path, changed, fixed: {code: count}, unsafe, diff, diff_truncated,
  content: base64 | null, refused, errors}], report}``; ``report`` is what remains, the body of
  ``POST /validate`` (with ``verdict``) for the fixed files.
"""
from __future__ import annotations

import re
from typing import Annotated

from fastapi import APIRouter, Depends, Query, Request
from fastapi.responses import Response
from pydantic import BaseModel, Field

from app import fix
from app.api import dispatch, options, uploads
from app.api.bodies import RequestBodies
from app.api.deps import get_pool, require_token
from app.api.models import VALIDATE_BODY, ValidationReport
from app.api.pool import BudgetExceeded, QueueFull, ValidationPool, WorkerCrashed
from app.api.problems import Problem, responses

fixes = APIRouter(dependencies=[Depends(require_token)])

RAW_TYPE = "application/octet-stream"
HEADERS = ("X-Md5lint-Fixed", "X-Md5lint-Unsafe-Fixed", "X-Md5lint-Remaining", "X-Md5lint-Verdict",
           "X-Md5lint-Changed", "X-Md5lint-Unsafe-Fixable", "X-Md5lint-Refused")


class FixedFileInfo(BaseModel):
    path: str = Field(description="The uploaded file's name (as in the report)")
    changed: bool = Field(description="The fixes changed the file")
    fixed: dict[str, int] = Field(description="Fixes applied per rule code, e.g. {\"MD203\": 1}")
    unsafe: int = Field(description="How many of them were unsafe (only with unsafe_fixes=true)")
    diff: str = Field(description="Unified diff of the file (a/NAME -> b/NAME; empty when unchanged)")
    diff_truncated: bool = Field(description="The diff was cut at 4 MiB characters (content is complete)")
    content: str | None = Field(description="Base64 of the fixed file; null when unchanged")
    refused: str | None = Field(description="Why the file was left untouched (it cannot be read far "
                                            "enough to fix it safely), else null")
    errors: list[str] = Field(description="Fixes that failed (a bug: please report it)")


class FixResult(BaseModel):
    """The fixed files and the report of what remains."""

    files: list[FixedFileInfo]
    report: ValidationReport = Field(description="What remains: the POST /validate report of the fixed files")


_HEADER_DOCS = {
    "X-Md5lint-Fixed": ("integer", "Fixes applied"),
    "X-Md5lint-Unsafe-Fixed": ("integer", "Unsafe fixes among them"),
    "X-Md5lint-Remaining": ("integer", "Findings that remain in the fixed file"),
    "X-Md5lint-Verdict": ("string", "valid or invalid: the remaining findings against fail_on"),
    "X-Md5lint-Changed": ("boolean", "The fixes changed the file"),
    "X-Md5lint-Unsafe-Fixable": ("integer", "Remaining findings that unsafe_fixes=true would repair"),
    "X-Md5lint-Refused": ("string", "Present when the file was left untouched: why"),
}


@fixes.post(
    "/fix",
    summary="Fix one file, or a mesh with its anims (as md5lint check --fix)",
    response_model=None,
    openapi_extra=VALIDATE_BODY,
    responses={200: {"model": FixResult,
                     "description": "Multipart: the fixed files (JSON). Raw body: the fixed file itself, "
                                    "the counts in headers.",
                     "content": {RAW_TYPE: {"schema": {"type": "string", "format": "binary"}}},
                     "headers": {name: {"schema": {"type": t}, "description": d}
                                 for name, (t, d) in _HEADER_DOCS.items()}},
               **responses(400, 401, 408, 413, 414, 415, 422, 503)},
)
async def post_fix(
    request: Request,
    select: Annotated[list[str] | None, Query(
        description="Rules to run: codes, code prefixes, names or ALL (comma separated or repeated)")] = None,
    ignore: Annotated[list[str] | None, Query(description="Rules to skip (same forms as select)")] = None,
    fail_on: Annotated[options.FailOn, Query(description="Lowest severity that makes the verdict of what "
                                                        "remains invalid (never/none: always valid)")] = "error",
    unsafe_fixes: Annotated[bool, Query(description="Apply unsafe fixes too (they change what the engine "
                                                    "does: the likely intent, not guaranteed)")] = False,
    filename: Annotated[str | None, Query(max_length=1024,
                                          description="Raw body: the file's name (sets its kind by extension)")] = None,
    kind: Annotated[options.Kind | None, Query(description="Raw body: force the file kind")] = None,
    mesh: Annotated[str | None, Query(max_length=1024,
                                      description="File name of the uploaded mesh the anims pair with")] = None,
    pool: ValidationPool = Depends(get_pool),
) -> Response:
    opts = options.resolve(select, ignore, fail_on)
    media = uploads.check_media_type(request)
    raw = media != "multipart/form-data"
    state = request.app.state
    slot = state.admission.enter()
    if slot is None:
        dispatch.busy(request)
    with slot, RequestBodies(state.body_memory, state.settings.spool_threshold_bytes,
                             state.spool_folder) as bodies:
        files, mesh = await uploads.read_files(request, media, bodies, filename=filename, kind=kind,
                                               mesh=mesh)
        slot.received()
        try:
            result = await dispatch.run_job(request, pool, fix.service_job, files, opts.plan, mesh,
                                            unsafe_fixes, raw)
        except QueueFull:
            dispatch.busy(request)
        except WorkerCrashed:
            raise dispatch.crashed(request, "fixing") from None
        except BudgetExceeded as e:
            raise _over_budget(e, files, mesh, opts.query, unsafe_fixes) from None
        except dispatch.ClientGone:
            raise Problem(400, "The client closed the connection before the fixes were ready.") from None
        names = [name for name, _, _ in files]
    if not raw:
        return Response(content=result, media_type="application/json", headers={"Cache-Control": "no-store"})
    data, counts = result
    return Response(content=data, media_type=RAW_TYPE,
                    headers=_raw_headers(names[0] if names[0] != "-" else "fixed", counts))


def _over_budget(e: BudgetExceeded, files: list, mesh: str | None, query: dict, unsafe: bool) -> Problem:
    """/validate's 422 for a job over budget, naming ``md5lint check --fix`` as the command."""
    p = dispatch.over_budget(e, files, mesh, query)
    flags = "--fix --unsafe-fixes" if unsafe else "--fix"
    command = p.extra["command"].replace("md5lint check", f"md5lint check {flags}", 1)
    p.detail = p.detail.replace(p.extra["command"], command).replace("each validation", "each fix")
    p.extra["command"] = command
    p.title = (p.title or "").replace("Validation", "The fix")
    return p


_NOT_ASCII = re.compile(r"[^\x20-\x7e]")


def _ascii(text: str, limit: int = 500) -> str:
    """A header value: printable ASCII only (a reason may quote the file)."""
    return _NOT_ASCII.sub("?", text)[:limit]


def _raw_headers(name: str, counts: dict) -> dict[str, str]:
    from urllib.parse import quote
    ascii_name = _ascii(name, 200).replace('"', "'").replace("\\", "_")
    headers = {
        "Content-Disposition": f"attachment; filename=\"{ascii_name}\"; filename*=UTF-8''{quote(name, safe='')}",
        "Cache-Control": "no-store",
        "X-Md5lint-Fixed": str(counts["fixed"]),
        "X-Md5lint-Unsafe-Fixed": str(counts["unsafe"]),
        "X-Md5lint-Remaining": str(counts["remaining"]),
        "X-Md5lint-Verdict": counts["verdict"],
        "X-Md5lint-Changed": "true" if counts["changed"] else "false",
        "X-Md5lint-Unsafe-Fixable": str(counts["unsafe_fixable"]),
    }
    if counts["refused"] or counts["errors"]:
        headers["X-Md5lint-Refused"] = _ascii("; ".join([*filter(None, [counts["refused"]]), *counts["errors"]]))
    return headers
