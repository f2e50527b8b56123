"""FastAPI dependencies: settings, the validation pool, the API token."""
from __future__ import annotations

import secrets

from fastapi import Depends, Request

from app.api.pool import ValidationPool
from app.api.problems import Problem
from app.settings import Settings, get_settings


def get_pool(request: Request) -> ValidationPool:
    return request.app.state.pool


def require_token(request: Request, settings: Settings = Depends(get_settings)) -> None:
    """401 unless ``Authorization: Bearer <MD5LINT_API_TOKEN>`` (when a token is configured)."""
    if settings.api_token is None:
        return
    expected = settings.api_token.get_secret_value().encode()
    header = request.headers.get("authorization", "")
    scheme, _, given = header.partition(" ")
    if scheme.lower() != "bearer" or not secrets.compare_digest(given.strip().encode(), expected):
        raise Problem(401, "This server requires an API token: send 'Authorization: Bearer <token>'."
                      if not header else "The API token is missing or wrong.",
                      headers={"WWW-Authenticate": 'Bearer realm="md5lint"'})
