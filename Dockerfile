# md5lint REST service: `docker build -t md5lint . && docker run -p 8000:8000 md5lint`
# then open http://localhost:8000/ (web page), /docs (API). Settings: MD5LINT_* variables
# (app/settings.py), e.g. -e MD5LINT_API_TOKEN=... -e MD5LINT_MAX_UPLOAD_BYTES=...
# tests/app/test_dockerfile.py runs this file's install steps in a fresh venv (no Docker engine needed).
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    MD5LINT_HOST=0.0.0.0 \
    MD5LINT_PORT=8000

WORKDIR /app

# Dependencies first, in their own layer: it is rebuilt only when pyproject.toml changes.
COPY pyproject.toml README.md ./
RUN python -c "import tomllib; print('\n'.join(tomllib.load(open('pyproject.toml', 'rb'))['project']['dependencies']))" > requirements.txt \
    && python -m pip install -r requirements.txt

# Then the code (changes often; this layer is cheap).
COPY schemas ./schemas
COPY rules ./rules
COPY app ./app
RUN python -m pip install --no-deps . \
    && rm -rf build *.egg-info requirements.txt

RUN useradd --system --uid 10001 --no-create-home --shell /usr/sbin/nologin md5lint
USER md5lint

EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
    CMD python -c "import os, sys, urllib.request; sys.exit(0 if urllib.request.urlopen('http://127.0.0.1:%s/healthz' % os.environ.get('MD5LINT_PORT', '8000'), timeout=4).status == 200 else 1)"

CMD ["md5lint", "serve", "--host", "0.0.0.0"]
