"""The FastAPI application: ``uvicorn app.main:app`` (what ``md5lint serve`` runs).

Middleware, outermost first: CORS (when origins are configured) -> request limits (414 for a
huge query, 413 while the body streams, 408 for a body idle too long: app.api.limits) -> FastAPI.
Errors are RFC 9457 problem documents (app.api.problems). ``POST /validate`` takes an admission
slot before reading its body (app.api.admission), keeps the body within a memory budget and
spools the rest to a private folder (app.api.bodies), and runs its job in a pool of worker
processes with per-job budgets (app.api.pool), all set up here and started by the lifespan. The
web page and every asset it uses (including Swagger UI for /docs) are served from app/static: no CDN.
"""
from __future__ import annotations

from contextlib import asynccontextmanager
from pathlib import Path

from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import FileResponse, HTMLResponse
from fastapi.staticfiles import StaticFiles

from app import __version__
from app.api import problems, ruledocs
from app.api.admission import Admission
from app.api.bodies import BodyMemory, SpoolFolder
from app.api.cache import ReportCache
from app.api.fixes import fixes
from app.api.limits import UploadLimitMiddleware
from app.api.pool import Budget, ValidationPool
from app.api.routes import api, probes
from app.api.viewer import viewer
from app.settings import Settings, get_settings

STATIC = Path(__file__).resolve().parent / "static"

PAGE_HEADERS = {
    # the page only ever talks to its own origin and loads nothing from elsewhere
    "Content-Security-Policy": ("default-src 'self'; img-src 'self' data:; style-src 'self'; "
                                "script-src 'self'; connect-src 'self'; frame-ancestors 'none'"),
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "Cache-Control": "no-store",
}

DESCRIPTION = """Validate id Tech 4 MD5 model files (.md5mesh, .md5anim, .md5camera).

`POST /validate` returns exactly the report of `md5lint check --format json` plus a `verdict`.
Request errors are RFC 9457 `application/problem+json`. Uploaded files are checked in memory and
are not stored.
"""


def create_app(settings: Settings | None = None) -> FastAPI:
    explicit = settings is not None
    settings = settings or get_settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        app.state.spool_folder.open()
        try:
            await app.state.pool.start()
            try:
                yield
            finally:
                await app.state.pool.stop()
        finally:
            app.state.spool_folder.close()

    app = FastAPI(title="md5lint", version=__version__, description=DESCRIPTION,
                  lifespan=lifespan, docs_url=None, redoc_url=None)
    app.state.settings = settings
    app.state.pool = ValidationPool(settings.executor, settings.max_concurrent_validations,
                                    settings.queue_size, budget=Budget.from_settings(settings))
    app.state.admission = Admission(settings.max_concurrent_validations + settings.queue_size)
    app.state.body_memory = BodyMemory(settings.body_memory_bytes)
    app.state.spool_folder = SpoolFolder(settings.spool_dir)
    app.state.cache = ReportCache(settings.report_cache_bytes, settings.report_cache_ttl_seconds)
    if explicit:
        app.dependency_overrides[get_settings] = lambda: settings

    problems.install(app)
    app.include_router(probes)
    app.include_router(api)
    app.include_router(ruledocs.router)
    app.include_router(fixes)
    app.include_router(viewer)
    app.mount("/static", StaticFiles(directory=STATIC), name="static")

    @app.get("/", include_in_schema=False)
    async def index() -> FileResponse:
        return FileResponse(STATIC / "index.html", media_type="text/html", headers=PAGE_HEADERS)

    @app.get("/docs", include_in_schema=False)
    async def docs() -> HTMLResponse:
        return get_swagger_ui_html(openapi_url=app.openapi_url, title="md5lint API",
                                   swagger_js_url="/static/swagger-ui-bundle.js",
                                   swagger_css_url="/static/swagger-ui.css",
                                   swagger_favicon_url="/static/favicon.svg")

    app.add_middleware(UploadLimitMiddleware, max_bytes=settings.max_upload_bytes,
                       idle_timeout=settings.body_idle_timeout_seconds)
    if settings.cors_origins:
        app.add_middleware(CORSMiddleware, allow_origins=settings.cors_origins,
                           allow_methods=["GET", "POST", "OPTIONS"],
                           allow_headers=["Authorization", "Content-Type"],
                           expose_headers=["Retry-After"], max_age=600)
    return app


app = create_app()
