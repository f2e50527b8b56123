"""Helpers shared by the test modules: the check pipeline on in-memory files, and the ``md5lint``
command line in-process (``md5lint``) or as a real process (``md5lint_process``)."""
from __future__ import annotations

import gc
import io
import os
import signal
import subprocess
import sys
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import pytest

from app.pipeline import InputFile, check, make_report  # noqa: F401  (re-exported for the tests)
from app.plan import Plan  # noqa: F401
from rules.config import LintConfig
from rules.engine import resolve  # noqa: F401
from tests.paths import ROOT

# environment variables that change what ``md5lint check`` prints (the tests set them explicitly)
OUTPUT_ENV = ("NO_COLOR", "FORCE_COLOR", "MD5LINT_DOCS_URL", "GITHUB_ACTIONS", "TERM")


def on_disk(files: list[InputFile]) -> bool:
    """True when every input is a real file of the same size (as the CLI's inputs are)."""
    try:
        return bool(files) and all(os.path.isfile(f.path) and os.path.getsize(f.path) == len(f.data)
                                   for f in files)
    except (OSError, ValueError):
        return False


def check_files(files: list[InputFile], config: LintConfig | None = None, *, mesh: str | None = None,
                disk: bool | None = None, **plan):
    """The check pipeline on ``files`` with a plan from ``config`` (disk access when the inputs are
    real files, as for the CLI, unless ``disk`` says otherwise)."""
    p = Plan(rc=resolve(config), disk=on_disk(files) if disk is None else disk, **plan)
    return check(p, files, mesh)


def write(folder: Path, name: str, text: str) -> Path:
    """``folder/name`` with ``text`` (folders made as needed)."""
    p = folder / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text)
    return p


# ---- the command line --------------------------------------------------------------------------

@dataclass
class Ran:
    """What an in-process ``md5lint`` run did (the fields a ``subprocess.CompletedProcess`` has)."""
    returncode: int
    stdout: str
    stderr: str


class _Stdin(io.TextIOWrapper):
    """A piped stdin: text, with the bytes under it as ``.buffer``."""

    def __init__(self, data: bytes):
        super().__init__(io.BytesIO(data), encoding="utf-8")


def _pipe() -> io.TextIOWrapper:
    """A stdout/stderr like a pipe's: UTF-8, not a terminal, with a binary ``.buffer``."""
    return io.TextIOWrapper(io.BytesIO(), encoding="utf-8", write_through=True)


def _text(stream: io.TextIOWrapper) -> str:
    """What was written, read back as ``subprocess.run(text=True)`` reads a pipe (universal newlines)."""
    stream.flush()
    data = stream.buffer.getvalue().decode("utf-8", "replace")
    return data.replace("\r\n", "\n").replace("\r", "\n")


@contextmanager
def _environment(env: dict[str, str] | None, drop: tuple[str, ...]):
    saved = dict(os.environ)
    try:
        for k in drop:
            os.environ.pop(k, None)
        os.environ.update(env or {})
        yield
    finally:
        os.environ.clear()
        os.environ.update(saved)


def _watchdog(seconds: int):
    def expired(*_):   # pytest's Failed is a BaseException: the CLI's own handlers do not catch it
        pytest.fail(f"md5lint did not return within {seconds} s (blocked on a FIFO or stdin?)")
    return signal.signal(signal.SIGALRM, expired)


def md5lint(*args, cwd: Path | str | None = None, stdin: str | bytes | None = None,
            env: dict[str, str] | None = None, drop: tuple[str, ...] = ("GITHUB_ACTIONS",),
            timeout: int = 300) -> Ran:
    """``md5lint ARGS`` in-process: ``app.cli.main(argv)`` in ``cwd`` (default: the current folder)
    with ``env`` set and the ``drop`` variables unset, stdin a pipe holding ``stdin`` (empty when
    None), stdout and stderr captured as pipes are; everything restored afterwards. The same code
    as the console script after its argument list (the exit code is returned, not raised; a
    SystemExit still counts). A watchdog fails a run that blocks for ``timeout`` seconds."""
    from app.cli import main
    data = stdin.encode() if isinstance(stdin, str) else (stdin or b"")
    out, err = _pipe(), _pipe()
    saved = sys.stdin, sys.stdout, sys.stderr
    here = os.getcwd()
    old = _watchdog(timeout)
    signal.alarm(timeout)
    try:
        with _environment(env, drop):
            if cwd is not None:
                os.chdir(cwd)
            sys.stdin, sys.stdout, sys.stderr = _Stdin(data), out, err
            try:
                code = main([str(a) for a in args])
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
        sys.stdin, sys.stdout, sys.stderr = saved
        os.chdir(here)
        gc.unfreeze()      # app.jobs.run freezes what a short-lived process has imported; this one lives on
    return Ran(code, _text(out), _text(err))


def md5lint_process(*args, cwd: Path | str | None = None, stdin: str | None = None,
                    env: dict[str, str] | None = None, drop: tuple[str, ...] = ("GITHUB_ACTIONS",),
                    **kw) -> subprocess.CompletedProcess:
    """``md5lint ARGS`` as a real process (``python -m app.cli``, the working tree importable), for the
    end-to-end tests: what only a process has (a closed fd, a terminal, signals, start-up)."""
    e = {k: v for k, v in os.environ.items() if k not in drop}
    e["PYTHONPATH"] = str(ROOT) + os.pathsep + e.get("PYTHONPATH", "")
    e.update(env or {})
    kw.setdefault("timeout", 300)
    return subprocess.run([sys.executable, "-m", "app.cli", *map(str, args)], cwd=cwd, input=stdin,
                          capture_output=True, text=True, env=e, **kw)
