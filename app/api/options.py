"""The check options of ``POST /validate`` and ``POST /fix``: ``select``, ``ignore`` and ``fail_on``
into the request's query and its Plan.

Bounded: at most ``MAX_SELECTORS`` selectors (select and ignore together, after splitting on
commas), so resolving them costs the event loop little; the plans are cached (``work.plan_for``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from app.api import work
from app.api.problems import Problem
from rules.engine import ConfigError

MAX_SELECTORS = 256          # select + ignore together, after splitting on commas

Kind = Literal["md5mesh", "md5anim", "md5camera", "def", "mesh", "anim", "camera"]
FailOn = Literal["error", "warning", "info", "never", "none"]    # none: an alias of never


@dataclass(frozen=True)
class CheckOptions:
    query: dict          # "select" / "ignore" -> selectors, as given (the cache key and the CLI command)
    fail_on: str         # "none" is "never"
    plan: object         # app.plan.Plan


def selectors(values: list[str] | None) -> tuple[str, ...]:
    out: list[str] = []
    for v in values or ():
        out.extend(s.strip() for s in v.split(",") if s.strip())
    return tuple(dict.fromkeys(out))        # repeats change nothing: resolve each once


def resolve(select: list[str] | None, ignore: list[str] | None, fail_on: str) -> CheckOptions:
    """The options of a request, or a 422 problem (too many selectors, or ones that do not resolve)."""
    query: dict = {}
    if select is not None:
        query["select"] = selectors(select)
    if ignore is not None:
        query["ignore"] = selectors(ignore)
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
    return CheckOptions(query, fail_on, plan)
