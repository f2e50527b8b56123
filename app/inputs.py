"""The CLI's inputs: files named on the command line, files found by walking folders, and stdin.

Every input gets its kind here once (``schemas.reader.kind_of``): by extension, else (for a file
named on the command line with another extension) by its content.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

from app.errors import UsageError
from schemas.reader.sniff import EXTENSIONS, kind_from_name, kind_of

SKIP_DIRS = {".git", ".hg", ".svn", ".venv", "venv", "__pycache__", "node_modules", ".tox",
             ".mypy_cache", ".pytest_cache", ".ruff_cache"}
SNIFF_BYTES = 65536


@dataclass
class Source:
    path: str                       # as shown in the report
    read_from: str | None           # where to read it (None: ``data`` is given)
    data: bytes | None
    kind: str
    size: int
    explicit: bool                  # named on the command line (not found by walking a folder)


def walk(folder: str) -> list[str]:
    """MD5 and .def files under a folder, sorted, skipping VCS/virtualenv folders."""
    out: list[str] = []
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS and not d.startswith("."))
        for name in sorted(files):
            if name.lower().endswith(tuple(EXTENSIONS)):
                out.append(os.path.join(root, name))
    return out


def _head(path: str) -> bytes | None:
    try:
        with open(path, "rb") as fh:
            return fh.read(SNIFF_BYTES)
    except OSError:
        return None


def collect(paths: list[str], *, mesh: str | None = None, stdin_name: str | None = None,
            read_stdin=None) -> list[Source]:
    """The inputs in command-line order, each file once (by real path)."""
    out: list[Source] = []
    seen: set[str] = set()

    def add(path: str, explicit: bool, kind: str | None = None):
        key = os.path.realpath(path)
        if key in seen:
            return
        seen.add(key)
        try:
            size = os.path.getsize(path)
        except OSError:
            size = 0
        if kind is None:    # by extension; a named file with another extension by its content
            kind = kind_of(path, None if kind_from_name(path) else _head(path))
        out.append(Source(path, path, None, kind, size, explicit))

    if mesh:
        if not os.path.isfile(mesh):
            raise UsageError(f"--mesh: no such file: {mesh}")
        if not paths:
            raise UsageError("--mesh needs the md5anim files to check against it")
        add(mesh, True, "md5mesh")
    for raw in paths or ["."]:
        if raw == "-":
            data = read_stdin()
            name = stdin_name or "-"
            out.append(Source(name, None, data, kind_of(name, data[:SNIFF_BYTES]), len(data), True))
        elif os.path.isdir(raw):
            for f in walk(raw):
                add(os.path.normpath(f), False)
        elif os.path.isfile(raw):
            add(raw if not raw.startswith("./") else os.path.normpath(raw), True)
        else:
            raise UsageError(f"no such file or folder: {raw}")
    return out
