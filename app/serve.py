"""``md5lint serve``: the REST service (``app.main:app``) under uvicorn.

Imported only by that command: uvicorn, pydantic and the settings are loaded then, never on the
check path.
"""
from __future__ import annotations

from app.errors import UsageError


def serve(host: str | None = None, port: int | None = None, workers: int | None = None) -> None:
    """Run the service until it stops; what is not given comes from the settings (``MD5LINT_HOST``,
    ``MD5LINT_PORT``, ``MD5LINT_WORKERS``). A missing uvicorn or a bad ``MD5LINT_*`` value is a
    ``UsageError``."""
    try:
        import uvicorn
    except ImportError:
        raise UsageError("`md5lint serve` needs uvicorn (pip install uvicorn)") from None
    from pydantic import ValidationError

    from app.errors import settings_error
    from app.settings import Settings, get_settings
    try:
        settings = get_settings()
    except ValidationError as e:   # a bad MD5LINT_* value is the user's configuration, not a bug
        raise settings_error(e, Settings) from None
    uvicorn.run("app.main:app", host=host or settings.host, port=port or settings.port,
                workers=workers or settings.workers)
