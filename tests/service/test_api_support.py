"""Shared helpers for the service tests (no tests here): corpus lookup, a real uvicorn server.
The small meshes the service tests post are tests/seeds.py's ``VALID_MESH`` and ``BROKEN_MESH``."""
from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

from tests.paths import CORPUS, ROOT as REPO


def corpus_file(rel: str) -> Path | None:
    p = CORPUS / rel
    return p if p.is_file() else None


def corpus_files() -> list[Path]:
    if not CORPUS.is_dir():
        return []
    return sorted(p for p in CORPUS.rglob("*") if p.is_file() and p.suffix in
                  (".md5mesh", ".md5anim", ".md5camera"))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """``python -m uvicorn app.main:app`` on a free loopback port, with extra environment."""

    def __init__(self, env: dict[str, str] | None = None, ready_path: str = "/readyz"):
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.env = {**os.environ, "PYTHONPATH": str(REPO), **(env or {})}
        self.ready_path = ready_path
        self.proc: subprocess.Popen | None = None
        self.log = b""
        self._out = None

    def __enter__(self) -> "Server":
        self._out = tempfile.TemporaryFile()
        # a session of its own: on exit the whole group (server and pool workers) is ended
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "uvicorn", "app.main:app", "--host", "127.0.0.1",
             "--port", str(self.port), "--log-level", "warning"],
            cwd=REPO, env=self.env, stdout=self._out, stderr=subprocess.STDOUT,
            start_new_session=True)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited: {self._read_log().decode(errors='replace')}")
            with contextlib.suppress(httpx.HTTPError):
                if httpx.get(self.url + self.ready_path, timeout=2).status_code == 200:
                    return self
            time.sleep(0.2)
        self.__exit__(None, None, None)
        raise RuntimeError("server did not become ready in 60 s")

    def _read_log(self) -> bytes:
        self._out.seek(0)
        return self._out.read()

    def __exit__(self, *exc) -> None:
        if self.proc is None:
            return
        self.proc.terminate()
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(timeout=20)
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.proc.pid, signal.SIGKILL)     # anything of ours still in the group
        self.log = self._read_log()
        self._out.close()
        self.proc = None
