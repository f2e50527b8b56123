"""The Dockerfile, checked without a Docker engine.

The file is parsed; its layout is checked (slim base, dependencies in a layer before the code,
non-root user, HEALTHCHECK on /healthz, ``md5lint serve`` as CMD); then its COPY and RUN steps
are replayed in a temporary folder with a fresh venv standing in for the image's Python. The
installed ``md5lint`` must run, the app must import from the install (not from the checkout),
and the HEALTHCHECK command must pass against the installed server. Broken steps fail the test.
Slow (a pip install from the package index, well under two minutes with a warm pip cache).
"""
from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.paths import ROOT as REPO
from tests.service.test_api_support import free_port

DOCKERFILE = REPO / "Dockerfile"
SYSTEM_STEPS = ("useradd", "groupadd", "adduser", "apt-get", "chown")   # need root in an image

pytestmark = pytest.mark.slow


def parse(text: str) -> list[tuple[str, str]]:
    """Instructions as (NAME, arguments), continuation lines joined, comments dropped."""
    out: list[tuple[str, str]] = []
    buf = ""
    for line in text.splitlines():
        if not buf and (not line.strip() or line.lstrip().startswith("#")):
            continue
        if buf and line.lstrip().startswith("#"):
            continue
        if line.rstrip().endswith("\\"):
            buf += line.rstrip()[:-1] + " "
            continue
        buf += line
        name, _, args = buf.strip().partition(" ")
        out.append((name.upper(), args.strip()))
        buf = ""
    return out


@pytest.fixture(scope="module")
def steps():
    return parse(DOCKERFILE.read_text())


def _index(steps, pred) -> int:
    return next(i for i, s in enumerate(steps) if pred(s))


def test_layout(steps):
    names = [n for n, _ in steps]
    assert steps[0] == ("FROM", "python:3.11-slim")
    first_copy = _index(steps, lambda s: s[0] == "COPY")
    assert "pyproject.toml" in steps[first_copy][1].split()
    deps = _index(steps, lambda s: s[0] == "RUN" and "pip install" in s[1])
    code = _index(steps, lambda s: s[0] == "COPY" and s[1].split()[0] in ("app", ".", "./"))
    assert first_copy < deps < code, "dependencies must be installed before the code is copied"
    assert "." not in steps[first_copy][1].split()[:-1], "the dependency layer must not copy the whole tree"
    user = _index(steps, lambda s: s[0] == "USER")
    assert steps[user][1] not in ("root", "0", "0:0")
    assert all(n != "RUN" for n in names[user:]), "nothing may run as root after USER"
    health = dict(steps)["HEALTHCHECK"]
    assert "/healthz" in health and "urllib" in health and "CMD" in health
    cmd = json.loads(dict(steps)["CMD"])
    assert cmd[:2] == ["md5lint", "serve"] and cmd[cmd.index("--host") + 1] == "0.0.0.0"
    ignored = (REPO / ".dockerignore").read_text().split()
    assert {".git", ".venv", "tests"} <= set(ignored)


def _copy(src_spec: str, workdir: Path) -> None:
    *srcs, dest = shlex.split(src_spec)
    target = workdir / dest
    for src in srcs:
        p = REPO / src
        assert p.exists(), f"COPY source missing: {src}"
        if p.is_dir():
            shutil.copytree(p, target if not dest.endswith("/") and len(srcs) == 1 and dest not in (".", "./")
                            else target / p.name, dirs_exist_ok=True,
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info"))
        else:
            (target if dest.endswith("/") or dest in (".", "./") else target.parent).mkdir(parents=True, exist_ok=True)
            shutil.copy2(p, target / p.name if dest.endswith("/") or dest in (".", "./") else target)


def test_install_steps_in_a_fresh_venv(steps, tmp_path):
    if sys.version_info[:2] != (3, 11):
        pytest.skip("the image's Python is 3.11")
    root = tmp_path / "image"
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=120)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV", "MD5LINT_"))}
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    workdir = root
    ran = []
    for name, args in steps:
        if name == "ENV":
            for key, value in re.findall(r'(\w+)=("[^"]*"|\S+)', args):
                if key != "PIP_NO_CACHE_DIR":          # keep the local pip cache: same result, faster
                    env[key] = value.strip('"')
        elif name == "WORKDIR":
            workdir = root / args.lstrip("/")
            workdir.mkdir(parents=True, exist_ok=True)
        elif name == "COPY":
            _copy(args, workdir)
        elif name == "RUN":
            if any(re.search(rf"\b{w}\b", args) for w in SYSTEM_STEPS):
                continue
            proc = subprocess.run(["/bin/sh", "-c", args], cwd=workdir, env=env, capture_output=True,
                                  text=True, timeout=600)
            assert proc.returncode == 0, f"RUN {args}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
            ran.append(args)
    assert len(ran) >= 2

    py = str(venv / "bin" / "python")
    out = tmp_path / "elsewhere"
    out.mkdir()
    probe = subprocess.run([py, "-c", "import app, app.main, os; print(os.path.dirname(app.__file__)); "
                                      "print(os.path.isfile(os.path.join(os.path.dirname(app.__file__), 'static', 'index.html')))"],
                           cwd=out, env=env, capture_output=True, text=True, timeout=120)
    assert probe.returncode == 0, probe.stderr
    where, has_static = probe.stdout.split()
    assert str(venv) in where, f"app imported from {where}, not from the install"
    assert has_static == "True", "app/static is not in the installed package"

    md5lint = str(venv / "bin" / "md5lint")
    v = subprocess.run([md5lint, "--version"], cwd=out, env=env, capture_output=True, text=True, timeout=60)
    assert v.returncode == 0 and "md5lint" in v.stdout + v.stderr
    assert subprocess.run([md5lint, "serve", "--help"], cwd=out, env=env, capture_output=True,
                          timeout=60).returncode == 0

    # CMD (on a loopback port) + HEALTHCHECK, as the image would run them
    port = free_port()
    cmd = json.loads(dict(steps)["CMD"])
    cmd = [md5lint if c == "md5lint" else ("127.0.0.1" if c == "0.0.0.0" else c) for c in cmd]
    server_env = {**env, "MD5LINT_PORT": str(port)}
    server = subprocess.Popen([*cmd, "--port", str(port)], cwd=out, env=server_env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        check = dict(steps)["HEALTHCHECK"].split(" CMD ", 1)[1]
        check = re.sub(r"^python\b", py, check.strip())
        deadline = time.monotonic() + 60
        ok = False
        while time.monotonic() < deadline and server.poll() is None:
            if subprocess.run(["/bin/sh", "-c", check], env=server_env, capture_output=True,
                              timeout=30).returncode == 0:
                ok = True
                break
            time.sleep(0.5)
        assert ok, f"HEALTHCHECK never passed; server: {server.stderr.read().decode() if server.poll() is not None else 'running'}"
        page = subprocess.run([py, "-c", f"import urllib.request; print(urllib.request.urlopen("
                                         f"'http://127.0.0.1:{port}/').read().decode())"],
                              env=env, capture_output=True, text=True, timeout=30)
        assert "not stored" in page.stdout
    finally:
        server.terminate()
        try:
            server.wait(20)
        except subprocess.TimeoutExpired:
            server.kill()
