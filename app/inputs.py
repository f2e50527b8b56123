"""The CLI's inputs: files named on the command line, files found by walking folders, and stdin.

md5lint runs on untrusted checkouts (CI, pre-commit), so collecting inputs never opens anything but
regular files and never follows a walk out of the checked folders:

* A folder walk (sorted, skipping VCS/virtualenv and dot folders) takes the .md5mesh, .md5anim,
  .md5camera and .def files that are regular files. It never follows a symlinked folder, and takes
  a symlinked file only when its target is inside the checked folders (the folders named on the
  command line). A special file (FIFO, socket, device, /proc-like pseudo file) or a symlink leading
  outside is *skipped*: a ``Skipped`` notice, never opened, no report, no effect on the exit code.
* A file named on the command line is read as given (symlinks followed), but only if it is a
  regular file.
* Whatever cannot be read (a named special file, a dangling or looping symlink, permissions, a
  folder that cannot be entered, a file that vanishes) is a ``Problem``: the run goes on and the
  path gets an MD903 unreadable-file report (``unreadable_report``; also made by app/jobs.py when
  a read fails later).

Every input gets its kind here once (``schemas.reader.kind_of``): by extension, else (for a file
named on the command line with another extension) by its content.
"""
from __future__ import annotations

import errno
import os
import stat
import sys
from dataclasses import dataclass, field

from app.disk import Unreadable, describe_error, inside, open_regular, refusal
from app.errors import UsageError
from schemas.reader.sniff import EXTENSIONS, kind_from_name, kind_of

SKIP_DIRS = {".git", ".hg", ".svn", ".venv", "venv", "__pycache__", "node_modules", ".tox",
             ".mypy_cache", ".pytest_cache", ".ruff_cache"}
SNIFF_BYTES = 65536
UNREADABLE = "MD903"


@dataclass
class Source:
    path: str                       # as shown in the report
    read_from: str | None           # where to read it (None: ``data`` is given)
    data: bytes | None
    kind: str
    size: int
    explicit: bool                  # named on the command line (not found by walking a folder)


@dataclass(frozen=True)
class Problem:
    """An input that cannot be read: it gets an MD903 report."""

    path: str
    reason: str
    kind: str
    explicit: bool


@dataclass(frozen=True)
class Skipped:
    """A special file or an outward symlink a folder walk came across: a notice, nothing else."""

    path: str
    reason: str


@dataclass
class Inputs:
    entries: list = field(default_factory=list)     # Source | Problem, in command-line order
    skipped: list[Skipped] = field(default_factory=list)


def _md5_name(name: str) -> bool:
    return name.lower().endswith(tuple(EXTENSIONS))


def _report_kind(path: str) -> str:
    return kind_from_name(path) or "unknown"


def _link_error(e: OSError) -> str:
    if e.errno == errno.ENOENT:
        return "a dangling symlink (its target does not exist)"
    return f"a symlink that cannot be followed: {describe_error(e)}"


def _classify_link(path: str, name: str, roots) -> tuple[str, str, int]:
    try:
        st = os.stat(path)
    except OSError as e:
        return ("error", _link_error(e), 0) if _md5_name(name) else ("", "", 0)
    real = os.path.realpath(path)
    if stat.S_ISDIR(st.st_mode):
        if name in SKIP_DIRS or name.startswith(".") or inside(real, roots):
            return "", "", 0     # never followed; a folder inside the checked folders is walked anyway
        return "skip", f"a symlink to a folder outside the checked folders ({real}), not followed", 0
    if not _md5_name(name):
        return "", "", 0
    if not inside(real, roots):
        return "skip", f"a symlink to a file outside the checked folders ({real})", 0
    why = refusal(st, real)
    return ("skip", why, 0) if why else ("file", "", st.st_size)


def _classify(e: os.DirEntry, roots, real_dir: str) -> tuple[str, str, int]:
    """(what, reason, size) of a folder entry: what is dir, file, skip, error or '' (not ours)."""
    try:
        is_link = e.is_symlink()
        is_dir = not is_link and e.is_dir(follow_symlinks=False)
    except OSError as err:
        return ("error", describe_error(err), 0) if _md5_name(e.name) else ("", "", 0)
    if is_dir:
        return ("dir", "", 0) if e.name not in SKIP_DIRS and not e.name.startswith(".") else ("", "", 0)
    if is_link:
        return _classify_link(e.path, e.name, roots)
    if not _md5_name(e.name):
        return "", "", 0
    try:
        st = e.stat(follow_symlinks=False)
    except OSError as err:
        return "error", describe_error(err), 0
    why = refusal(st, os.path.join(real_dir, e.name))   # walks never follow folder symlinks
    return ("skip", why, 0) if why else ("file", "", st.st_size)


def walk(folder: str, roots=None) -> tuple[list, list[Skipped]]:
    """The inputs under a folder, sorted (a folder's files, then its subfolders): ``(path, size)`` of
    each file, ``Problem`` for each entry or folder that cannot be read; and the ``Skipped`` ones.
    ``roots``: real paths symlinked files must stay inside (default: the folder)."""
    roots = [os.path.realpath(folder)] if roots is None else roots
    found: list = []
    skipped: list[Skipped] = []
    stack = [folder]
    while stack:
        d = stack.pop()
        try:
            with os.scandir(d) as it:
                listing = sorted(it, key=lambda e: e.name)
        except OSError as err:
            found.append(Problem(os.path.normpath(d), f"cannot enter the folder: {describe_error(err)}",
                                 "unknown", False))
            continue
        subdirs = []
        real_dir = os.path.realpath(d)
        for e in listing:
            what, why, size = _classify(e, roots, real_dir)
            path = os.path.normpath(e.path)
            if what == "dir":
                subdirs.append(e.path)
            elif what == "file":
                found.append((path, size))
            elif what == "error":
                found.append(Problem(path, why, _report_kind(path), False))
            elif what == "skip":
                skipped.append(Skipped(path, why))
        stack.extend(reversed(subdirs))
    return found, skipped


def _head(path: str) -> bytes:
    with open_regular(path) as fh:
        return fh.read(SNIFF_BYTES)


def read_stdin() -> bytes:
    """All of stdin; a closed or unreadable stdin is a usage error."""
    stream = sys.stdin
    buffer = getattr(stream, "buffer", None) if stream is not None else None
    if buffer is None:
        raise UsageError("cannot read stdin (`-`): it is closed")
    try:
        return buffer.read()
    except (OSError, ValueError) as e:
        raise UsageError(f"cannot read stdin (`-`): {e}") from None


class _Collector:
    def __init__(self, roots):
        self.roots = roots
        self.out = Inputs()
        self.seen: set[str] = set()

    def add(self, path: str, explicit: bool, size: int, kind: str | None = None) -> None:
        key = os.path.realpath(path)
        if key in self.seen:
            return
        self.seen.add(key)
        if kind is None and not kind_from_name(path):   # a named file with another extension: by content
            try:
                kind = kind_of(path, _head(path))
            except Unreadable as e:
                self.out.entries.append(Problem(path, str(e), "unknown", explicit))
                return
        kind = kind or kind_of(path)
        self.out.entries.append(Source(path, path, None, kind, size, explicit))

    def named(self, raw: str) -> None:
        try:
            st = os.stat(raw)
        except ValueError:
            raise UsageError(f"invalid path (a NUL byte): {raw!r}") from None
        except OSError as e:
            if e.errno == errno.ENOENT and not os.path.lexists(raw):
                raise UsageError(f"no such file or folder: {raw}") from None
            why = _link_error(e) if os.path.islink(raw) else describe_error(e)
            self.out.entries.append(Problem(raw, why, _report_kind(raw), True))
            return
        if stat.S_ISDIR(st.st_mode):
            found, skipped = walk(raw, self.roots)
            self.out.skipped.extend(skipped)
            for f in found:
                if isinstance(f, Problem):
                    self.out.entries.append(f)
                else:
                    self.add(f[0], False, f[1])
            return
        why = refusal(st, os.path.realpath(raw))
        if why is not None:
            self.out.entries.append(Problem(raw, why, _report_kind(raw), True))
            return
        self.add(raw if not raw.startswith("./") else os.path.normpath(raw), True, st.st_size)


def _check_mesh(mesh: str, paths: list[str]) -> int:
    try:
        st = os.stat(mesh)
    except (OSError, ValueError):
        raise UsageError(f"--mesh: no such file: {mesh}") from None
    why = refusal(st, os.path.realpath(mesh))
    if why is not None:
        raise UsageError(f"--mesh: {mesh} is not a regular file ({why})")
    if not paths:
        raise UsageError("--mesh needs the md5anim files to check against it")
    return st.st_size


def collect(paths: list[str], *, mesh: str | None = None, stdin_name: str | None = None,
            read_stdin=read_stdin) -> Inputs:
    """The inputs in command-line order, each file once (by real path), and the skipped notices."""
    named = paths or ["."]
    roots = [os.path.realpath(p) for p in named if p != "-" and os.path.isdir(p)]
    c = _Collector(roots)
    if mesh:
        c.add(mesh, True, _check_mesh(mesh, paths), "md5mesh")
    for raw in named:
        if raw == "-":
            data = read_stdin()
            name = stdin_name or "-"
            c.out.entries.append(Source(name, None, data, kind_of(name, data[:SNIFF_BYTES]), len(data), True))
        else:
            c.named(raw)
    return c.out


def unreadable_report(plan, path: str, kind: str | None, reason, through_baseline: bool = True):
    """The report of an input that could not be read: one MD903 unreadable-file diagnostic at 1:1
    (honouring the selection, severity, per-file-ignores and, unless ``through_baseline`` is False,
    the baseline and cap, like every other report)."""
    from app.pipeline import finish_report
    from rules import registry
    from rules.base import Finding
    from rules.engine import diagnostic
    from schemas.report import FileReport
    from schemas.source import SourceMap
    fr = FileReport(path=path, kind=kind if kind in ("md5mesh", "md5anim", "md5camera", "def") else "unknown")
    meta = registry.get(UNREADABLE)
    if plan.rc.enabled(UNREADABLE):
        if any(registry.matches(s, meta) for s in plan.ignored_for(path)):
            fr.suppressed += 1
        else:
            level = plan.rc.level(meta, fr.kind)
            fr.diagnostics.append(diagnostic(meta, Finding(f"Not read: {reason}", start=0), SourceMap(b""), level))
    if through_baseline:
        finish_report(plan, fr)
    return fr
