"""The one error a user can cause without a bug: exit code 2 (stdlib only, imported at start-up)."""
from __future__ import annotations


class UsageError(Exception):
    """A problem with the command line, a path or a configuration: exit code 2."""


_TYPES = {int: "an integer", float: "a number", bool: "true or false", str: "text"}
_BOUNDS = (("ge", ">="), ("gt", ">"), ("le", "<="), ("lt", "<"))


def _allowed(field) -> str:
    """What a settings field accepts, in words: its type, its Literal values and its bounds."""
    import typing
    if field is None:
        return ""
    ann = field.annotation
    args = [a for a in typing.get_args(ann) if a is not type(None)]
    if typing.get_origin(ann) is typing.Literal:
        return "one of " + ", ".join(str(a) for a in typing.get_args(ann))
    if typing.get_origin(ann) in (list, tuple) or ann in (list, tuple):
        return "a comma separated list or a JSON list"
    base = ann if ann in _TYPES else next((a for a in args if a in _TYPES), None)
    bounds = [f"{op} {getattr(meta, attr)}" for meta in field.metadata for attr, op in _BOUNDS
              if getattr(meta, attr, None) is not None]
    return ", ".join(filter(None, [_TYPES.get(base, ""), " and ".join(bounds)]))


def settings_error(exc, settings_cls) -> UsageError:
    """A pydantic ValidationError of the service settings (``MD5LINT_*`` environment variables or
    ``.env``) as a usage error that names each variable, the value given and what it allows."""
    parts = []
    for err in exc.errors():
        name = str((err.get("loc") or ("?",))[0])
        field = settings_cls.model_fields.get(name)
        secret = "token" in name or "secret" in name or "password" in name
        given = "(hidden)" if secret else repr(err.get("input"))
        allowed = _allowed(field)
        parts.append(f"MD5LINT_{name.upper()}={given}: {err.get('msg', 'invalid')}"
                     + (f" (allowed: {allowed})" if allowed else ""))
    return UsageError("invalid service setting (environment or .env): " + "; ".join(parts))
