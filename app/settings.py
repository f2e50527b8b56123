"""Service settings, read from the environment (prefix ``MD5LINT_``) by pydantic-settings.

| Variable | Default | Meaning |
|---|---|---|
| ``MD5LINT_HOST`` | ``127.0.0.1`` | interface ``md5lint serve`` binds (the Docker image uses ``0.0.0.0``) |
| ``MD5LINT_PORT`` | ``8000`` | TCP port |
| ``MD5LINT_WORKERS`` | ``1`` | uvicorn worker processes |
| ``MD5LINT_MAX_UPLOAD_BYTES`` | ``67108864`` (64 MiB) | largest request body; larger ones get 413 while streaming |
| ``MD5LINT_MAX_CONCURRENT_VALIDATIONS`` | CPU count (at least 1) | validations running at once (pool size) |
| ``MD5LINT_QUEUE_SIZE`` | ``32`` | requests that may wait beyond those: admission has ``MAX_CONCURRENT_VALIDATIONS + QUEUE_SIZE`` slots, taken by each ``POST /validate`` from before its body is read until its response (receiving, queued or running); when all are taken a request gets 503 + Retry-After at once, its body unread |
| ``MD5LINT_RETRY_AFTER_SECONDS`` | ``1`` | value of the Retry-After header on 503 |
| ``MD5LINT_EXECUTOR`` | ``process`` | ``process`` (one worker process per slot: the event loop never waits on the GIL, a crash or a budget only ends its own job) or ``thread`` |
| ``MD5LINT_JOB_TIMEOUT_SECONDS`` | ``60`` | wall-clock budget of one validation once it runs (queue time not counted); past it the worker is killed and the request gets an error; 0 = none |
| ``MD5LINT_JOB_CPU_SECONDS`` | ``60`` | CPU budget of one validation (``RLIMIT_CPU`` in the worker, whole seconds); 0 = none |
| ``MD5LINT_WORKER_MEMORY_MB`` | ``2048`` | address-space limit of each worker process (``RLIMIT_AS``, includes the upload); a validation that needs more fails and its worker is replaced; 0 = none, else at least 256 |
| ``MD5LINT_BODY_IDLE_TIMEOUT_SECONDS`` | ``30`` | a request body that sends nothing for this long gets 408 and its connection is closed (frees its admission slot); 0 = none |
| ``MD5LINT_SPOOL_THRESHOLD_BYTES`` | ``1048576`` (1 MiB) | body bytes one request may hold in the server's memory; the rest of its files go to temporary files (raw and multipart bodies alike), which the worker reads by path |
| ``MD5LINT_BODY_MEMORY_BYTES`` | ``268435456`` (256 MiB) | body bytes all requests together may hold in memory; past it every further byte goes to temporary files at once |
| ``MD5LINT_SPOOL_DIR`` | system temp dir | where the temporary files go (a private ``md5lint-uploads-*`` folder inside, removed at shutdown); each file is deleted when its request ends |
| ``MD5LINT_REPORT_CACHE_BYTES`` | ``33554432`` (32 MiB) | memory for recent reports (not files) to answer repeats; 0 = off |
| ``MD5LINT_REPORT_CACHE_TTL_SECONDS`` | ``300`` | how long a cached report is reused |
| ``MD5LINT_CORS_ORIGINS`` | empty | allowed CORS origins, comma separated or a JSON list (``*`` for any) |
| ``MD5LINT_API_TOKEN`` | unset | when set, API requests need ``Authorization: Bearer <token>`` |
| ``MD5LINT_DOCS_URL`` | unset | where the md5lint repository's files are published (``{url}/RULES.md#...`` must resolve), for absolute doc links: SARIF ``helpUri``, ``md5lint rule``; unset, they are left out. Read from the environment by ``app.docs.docs_base`` for the CLI and the service alike (not a field here: not read from ``.env``) |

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
    job_timeout_seconds: float = Field(
        60, ge=0, description="Wall-clock budget per validation job, seconds (0 = none; process executor)")
    job_cpu_seconds: float = Field(
        60, ge=0, description="CPU budget per validation job, seconds (0 = none; process executor)")
    worker_memory_mb: int = Field(
        2048, ge=0, description="Address-space limit per worker process, MiB (0 = none, else >= 256; "
                                "process executor)")
    body_idle_timeout_seconds: float = Field(
        30, ge=0, description="408 for a request body idle this long, seconds (0 = none)")
    spool_threshold_bytes: int = Field(
        MIB, ge=0, description="Body bytes one request keeps in memory; the rest goes to temporary files")
    body_memory_bytes: int = Field(
        256 * MIB, ge=0, description="Body bytes all requests together keep in memory")
    spool_dir: str | None = Field(None, description="Folder for spooled bodies (default: the system's)")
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

    @field_validator("worker_memory_mb")
    @classmethod
    def _room_for_the_engine(cls, v: int) -> int:
        if 0 < v < 256:
            raise ValueError("a worker needs at least 256 MiB to load the engine (0 = no limit)")
        return v

    @field_validator("spool_dir", mode="before")
    @classmethod
    def _empty_dir_is_default(cls, v):
        if isinstance(v, str) and not v.strip():
            return None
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
