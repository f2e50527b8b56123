"""Shared helpers for the output-format tests: small reports built in memory, rendering, the CLI
(in-process with stdout a pipe; as a real process with stdout a terminal)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from app.formats import RenderContext, render
from schemas.report import Diagnostic, FileReport, FixInfo, Report, Tool
from tests.helpers import OUTPUT_ENV, Ran, md5lint, write
from tests.paths import ROOT as REPO
from tests.seeds import MESH_BAD, MESH_OK

ESC = "\x1b["


def diag(severity="warning", line=1, code="MD405", rule="weight-sum-not-one", msg="m", path="meshes[0].verts[0]",
         help="Renormalise the vert's weights so their biases sum to 1", fix=None, column=2) -> Diagnostic:
    """A Diagnostic; ``fix`` = "safe" / "unsafe" / None."""
    info = FixInfo(applicability=fix, title=f"Fix {code} at line {line}") if fix else None
    return Diagnostic(code=code, rule=rule, severity=severity, message=msg, line=line, column=column,
                      end_line=line, end_column=column + 3, path=path, help=help, fix=info)


def report(*files, kind="md5mesh") -> Report:
    """A Report from (path, [diagnostics]) pairs."""
    frs = [FileReport(path=p, kind=kind, diagnostics=list(ds)) for p, ds in files]
    return Report(tool=Tool(version="1"), files=frs, summary=Report.summarise(frs))


def rendered(fmt: str, rep: Report, source: dict[str, bytes] | None = None, **ctx) -> str:
    src = source or {}
    return render(fmt, RenderContext(report=rep, source=lambda p: src.get(p), **ctx))


def annotations(text: str) -> list[str]:
    return [s for s in text.splitlines() if s.startswith("::")]


def clean_env(**extra: str) -> dict[str, str]:
    """os.environ without the variables that change the output, plus ``extra``, with the working
    tree importable."""
    env = {k: v for k, v in os.environ.items() if k not in OUTPUT_ENV}
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    env.update(extra)
    return env


def cli(*args: str, cwd: Path, **env: str) -> Ran:
    """``md5lint ARGS`` in ``cwd`` with stdout a pipe (not a terminal), in-process, without the
    variables that change the output except those given."""
    return md5lint(*args, cwd=cwd, env=env, drop=OUTPUT_ENV)


def cli_on_tty(*args: str, cwd: Path, **env: str) -> tuple[int, str]:
    """``md5lint ARGS`` with stdout a pseudo-terminal: (exit code, what it printed)."""
    pty = pytest.importorskip("pty")
    master, slave = pty.openpty()
    try:
        proc = subprocess.Popen([sys.executable, "-m", "app.cli", *args], cwd=cwd, stdout=slave,
                                stderr=subprocess.PIPE, env=clean_env(TERM="xterm", **env))
        os.close(slave)
        chunks = []
        while True:
            try:
                data = os.read(master, 65536)
            except OSError:            # EIO: the child closed the terminal
                break
            if not data:
                break
            chunks.append(data)
        proc.wait(timeout=300)
    finally:
        os.close(master)
    return proc.returncode, b"".join(chunks).decode("utf-8", "replace")


@pytest.fixture
def models(tmp_path) -> Path:
    """A folder with one broken mesh (an error with a help line) and one clean mesh."""
    write(tmp_path, "box.md5mesh", MESH_BAD)
    write(tmp_path, "ok.md5mesh", MESH_OK)
    return tmp_path
