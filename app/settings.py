"""Service settings, read from the environment (prefix ``MD5LINT_``) by pydantic-settings.

| Variable | Default | Meaning |
|---|---|---|
| ``MD5LINT_HOST`` | ``127.0.0.1`` | interface ``md5lint serve`` binds (the Docker image uses ``0.0.0.0``) |
| ``MD5LINT_PORT`` | ``8000`` | TCP port |
| ``MD5LINT_WORKERS`` | ``1`` | uvicorn worker processes |
| ``MD5LINT_MAX_UPLOAD_BYTES`` | ``67108864`` (64 MiB) | largest request body; larger ones get 413 while streaming |
| ``MD5LINT_MAX_CONCURRENT_VALIDATIONS`` | CPU count (at least 1) | validations running at once (pool size) |
| ``MD5LINT_QUEUE_SIZE`` | ``32`` | validations that may wait for a free slot; more get 503 + Retry-After |
| ``MD5LINT_RETRY_AFTER_SECONDS`` | ``1`` | value of the Retry-After header on 503 |
| ``MD5LINT_EXECUTOR`` | ``process`` | ``process`` (a process pool: the event loop never waits on the GIL) or ``thread`` |
| ``MD5LINT_REPORT_CACHE_BYTES`` | ``33554432`` (32 MiB) | memory for recent reports (not files) to answer repeats; 0 = off |
| ``MD5LINT_REPORT_CACHE_TTL_SECONDS`` | ``300`` | how long a cached report is reused |
| ``MD5LINT_CORS_ORIGINS`` | empty | allowed CORS origins, comma separated or a JSON list (``*`` for any) |
| ``MD5LINT_API_TOKEN`` | unset | when set, API requests need ``Authorization: Bearer <token>`` |

Every value can also be given in a ``.env`` file in the working directory.
"""
from __future__ import annotations

import os
from functools import lru_cache
from typing import Annotated, Literal

from pydantic import Field, SecretStr, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

MIB = 1024 * 1024


def _cpu_count() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="MD5LINT_", env_file=".env", extra="ignore",
                                      frozen=True)

    host: str = Field("127.0.0.1", description="Interface to bind")
    port: int = Field(8000, ge=0, le=65535, description="TCP port")
    workers: int = Field(1, ge=1, description="uvicorn worker processes")
    max_upload_bytes: int = Field(64 * MIB, ge=1, description="Largest accepted request body, bytes")
    max_concurrent_validations: int = Field(default_factory=_cpu_count, ge=1,
                                            description="Validations running at once")
    queue_size: int = Field(32, ge=0, description="Validations allowed to wait for a free slot")
    retry_after_seconds: int = Field(1, ge=0, description="Retry-After on 503")
    executor: Literal["process", "thread"] = Field(
        "process", description="Where validation runs: a process pool or a thread pool")
    report_cache_bytes: int = Field(32 * MIB, ge=0, description="Memory for cached reports (0 = off)")
    report_cache_ttl_seconds: float = Field(300, ge=0, description="Lifetime of a cached report")
    cors_origins: Annotated[list[str], NoDecode] = Field(
        default_factory=list, description="Allowed CORS origins")
    api_token: SecretStr | None = Field(None, description="Bearer token required by the API")

    @field_validator("cors_origins", mode="before")
    @classmethod
    def _split_origins(cls, v):
        if isinstance(v, str):
            s = v.strip()
            if s.startswith("["):
                import json
                return json.loads(s)
            return [o.strip() for o in s.split(",") if o.strip()]
        return v

    @field_validator("api_token", mode="before")
    @classmethod
    def _empty_token_is_none(cls, v):
        if isinstance(v, str) and not v.strip():
            return None
        return v


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    """The process-wide settings (a FastAPI dependency; tests override it)."""
    return Settings()
