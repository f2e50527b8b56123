"""The CLI's inputs: files named on the command line, files found by walking folders, and stdin.

md5lint runs on untrusted checkouts (CI, pre-commit), so collecting inputs never opens anything but
regular files and never follows a walk out of the checked folders:

* A folder walk (sorted, skipping VCS/virtualenv and dot folders) takes the .md5mesh, .md5anim,
  .md5camera and .def files that are regular files. It never follows a symlinked folder, and takes
  a symlinked file only when its target is inside the checked folders (the folders named on the
  command line). A special file (FIFO, socket, device, /proc-like pseudo file) or a symlink leading
  outside is *skipped*: a ``Skipped`` notice, never opened, no report, no effect on the exit code.
* A folder walk skips what ignore files ignore, as ruff does (``respect-gitignore``, default on):
  ``.gitignore`` and ``.ignore`` files (git's syntax, through ``pathspec``) in the walked folder, in
  its subfolders (each for its own subtree) and in the folders above it up to the repository's top
  (the folder holding ``.git``), plus ``.git/info/exclude``. Outside a repository only the walked
  folders' own ignore files apply. Precedence as ripgrep/ruff: any ``.ignore`` match beats any
  ``.gitignore`` match, which beats ``info/exclude``; among files of one kind the deepest that
  matches decides; within a file the last matching line. Each path is matched on its own (git's
  rules; an ignored folder is not entered, so nothing in it can be re-included). A subfolder
  holding ``.git`` is another repository: the ``.gitignore`` files above it stop applying. Ignore
  files are read only when they are regular files (in the tree: not symlinks, as git) of at most
  ``MAX_IGNORE_FILE`` bytes; any other is a ``Skipped`` notice. A path named on the command line is
  checked (a folder: walked) even when ignored, unless ``--force-exclude``.
* A file named on the command line is read as given (symlinks followed), but only if it is a
  regular file.
* Whatever cannot be read (a named special file, a dangling or looping symlink, permissions, a
  folder that cannot be entered, a file that vanishes) is a ``Problem``: the run goes on and the
  path gets an MD903 unreadable-file report (``unreadable_report``; also made by app/jobs.py when
  a read fails later).

Every input gets its kind here once (``schemas.reader.kind_of``): by extension, else (for a file
named on the command line with another extension) by its content.

An input that matches no model file says so (``unmatched``: a warning on stderr, the exit code is
not changed): a named folder with no model file to check (saying how many the ignore files and
``exclude`` left out), and a named file that is none of the four kinds by name or content.
"""
from __future__ import annotations

import errno
import functools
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
GIT = ".git"
EXCLUDE = ".git/info/exclude"
IGNORE_SOURCES = (".ignore", ".gitignore", EXCLUDE)   # precedence, highest first
MAX_IGNORE_FILE = 1 << 20
FOUND_NONE = "no .md5mesh, .md5anim, .md5camera or .def files found"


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
class Walked:
    """A folder named on the command line: what its walk found and what ignore files left out."""

    path: str
    found: list[str] = field(default_factory=list)    # the model files found (readable or not)
    ignored: dict[str, list[int]] = field(default_factory=dict)   # source -> [files, folders] skipped
    itself: str | None = None       # --force-exclude: the source that ignores the folder itself


@dataclass
class Inputs:
    entries: list = field(default_factory=list)     # Source | Problem, in command-line order
    skipped: list[Skipped] = field(default_factory=list)
    walks: list[Walked] = field(default_factory=list)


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


# ---- ignore files: .gitignore, .ignore, .git/info/exclude ------------------------------------

def _patterns(text: str) -> tuple:
    """(regex, ignores, folders only) of each usable line of an ignore file, in file order (pathspec
    translates git's wildmatch syntax; a line git cannot use is skipped, as git does)."""
    from pathspec.patterns.gitwildmatch import GitWildMatchPattern
    out = []
    for line in text.removeprefix("\ufeff").splitlines():
        folders_only = line.rstrip(" ").endswith("/**/")
        if folders_only:        # `a/**/`: the folders inside a, not a (pathspec's regex matches a too)
            line = line.rstrip(" ")[:-1]
        try:
            p = GitWildMatchPattern(line)
        except ValueError:      # GitWildMatchPatternError and other malformed lines
            continue
        if p.include is not None and p.regex is not None:
            out.append((p.regex, p.include, folders_only))
    return tuple(out)


@functools.cache
def _dir_mark() -> str:
    """The regex group pathspec marks a folder's trailing slash with (GitIgnoreSpec reads it too)."""
    from pathspec.patterns import gitwildmatch
    return getattr(gitwildmatch, "_DIR_MARK", "ps_d")


def _itself(regex, m, query: str, is_dir: bool) -> bool:
    """Whether a pathspec match is a match of the path itself. pathspec's regexes also match what is
    below a matching folder (for whole-path matching); git matches each path on its own, and a walk
    never enters an ignored folder, so a match that only holds through a parent must not count:
    ``!docs/`` in a deeper .gitignore does not re-include ``docs/x.md5mesh`` from a ``*.md5mesh``
    higher up."""
    mark = _dir_mark()
    if mark in regex.groupindex:
        at = m.start(mark)
        return at < 0 or (is_dir and at == len(query) - 1)
    # no folder mark (`a/**`, `**`): a folder is matched itself only without its trailing slash
    return not is_dir or regex.match(query[:-1]) is not None


@dataclass(frozen=True)
class _Layer:
    """One ignore file: its folder (relative to the walk's top, with ``/``; "" = the top), its source
    (one of IGNORE_SOURCES) and its patterns."""

    base: str
    source: str
    patterns: tuple

    def decide(self, rel: str, is_dir: bool) -> bool | None:
        """True: ignored, False: re-included (``!``), None: no line matches ``rel`` itself."""
        sub = rel[len(self.base) + 1:] if self.base else rel
        query = sub + "/" if is_dir else sub
        for regex, ignores, folders_only in reversed(self.patterns):   # the last matching line wins
            if folders_only and not is_dir:
                continue
            m = regex.match(query)
            if m is not None and _itself(regex, m, query, is_dir):
                return ignores
        return None


def _read_ignore_file(path: str, shown: str, skipped: list, in_tree: bool = True) -> tuple:
    """The patterns of an ignore file, () when there is none. Only a regular file (in the tree: not a
    symlink, as git since 2.32) of at most MAX_IGNORE_FILE bytes is read; another is a Skipped notice."""
    try:
        st = os.lstat(path)
    except (OSError, ValueError):
        return ()
    if stat.S_ISLNK(st.st_mode):
        if in_tree:
            skipped.append(Skipped(shown, "a symlinked ignore file, not read (git does not follow them either)"))
            return ()
        try:
            st = os.stat(path)
        except OSError as e:
            skipped.append(Skipped(shown, f"an ignore file that cannot be read: {_link_error(e)}"))
            return ()
    why = refusal(st, os.path.realpath(path))
    if why is None and st.st_size > MAX_IGNORE_FILE:
        why = f"larger than md5lint reads for an ignore file ({MAX_IGNORE_FILE >> 20} MiB)"
    if why is None:
        try:
            with open_regular(path) as fh:
                return _patterns(fh.read(MAX_IGNORE_FILE).decode("utf-8", "surrogateescape"))
        except Unreadable as e:
            why = str(e)
    skipped.append(Skipped(shown, f"an ignore file, not read: {why}"))
    return ()


def _git_dir(folder: str) -> str | None:
    """The git folder of a repository's top: ``.git``, or where a ``.git`` file (a worktree or a
    submodule) points (its common folder, which holds info/exclude)."""
    dot_git = os.path.join(folder, GIT)
    if os.path.isdir(dot_git):
        return dot_git
    try:
        with open_regular(dot_git) as fh:
            text = fh.read(4096).decode("utf-8", "surrogateescape")
    except Unreadable:
        return None
    if not text.startswith("gitdir:"):
        return None
    gitdir = os.path.join(folder, text[len("gitdir:"):].strip())
    try:
        with open_regular(os.path.join(gitdir, "commondir")) as fh:
            return os.path.join(gitdir, fh.read(4096).decode("utf-8", "surrogateescape").strip())
    except Unreadable:
        return gitdir


def _repo_top(folder: str) -> str | None:
    """The closest folder from ``folder`` (absolute) upwards that holds ``.git``."""
    d = folder
    while True:
        if os.path.lexists(os.path.join(d, GIT)):
            return d
        parent = os.path.dirname(d)
        if parent == d:
            return None
        d = parent


class _Ignores:
    """The ignore files that apply in one folder of a walk (deepest last)."""

    def __init__(self, layers: tuple = ()):
        self.layers = layers

    def enter(self, folder: str, rel: str, shown: str, skipped: list) -> "_Ignores":
        """The ignore files that apply in ``folder`` (absolute; ``rel`` from the top, ``shown`` as
        reported), a subfolder of the folder ``self`` applies in (or the top)."""
        layers = self.layers
        if os.path.lexists(os.path.join(folder, GIT)):   # a repository: the .gitignore files above stop
            layers = tuple(layer for layer in layers if layer.source == ".ignore")
            gitdir = _git_dir(folder)
            exclude = () if gitdir is None else _read_ignore_file(
                os.path.join(gitdir, "info", "exclude"), os.path.normpath(os.path.join(shown, EXCLUDE)), skipped,
                in_tree=False)
            if exclude:
                layers += (_Layer(rel, EXCLUDE, exclude),)
        for name in (".gitignore", ".ignore"):
            patterns = _read_ignore_file(os.path.join(folder, name), os.path.normpath(os.path.join(shown, name)),
                                         skipped)
            if patterns:
                layers += (_Layer(rel, name, patterns),)
        return self if layers is self.layers else _Ignores(layers)

    def ignored_by(self, rel: str, is_dir: bool) -> str | None:
        """The source that ignores ``rel`` (relative to the top), None when nothing does."""
        for source in IGNORE_SOURCES:
            for layer in reversed(self.layers):
                if layer.source == source:
                    decided = layer.decide(rel, is_dir)
                    if decided is not None:
                        return source if decided else None
        return None


class _Above:
    """The ignore files that apply to paths named on the command line: those in the folders from
    the repository's top down to the path (outside a repository: none above a named folder, the
    folder's own for a named file), read once per folder."""

    def __init__(self, skipped: list):
        self.skipped = skipped
        self._in: dict[tuple[str, str], tuple[_Ignores, str, str | None]] = {}   # (folder, top) -> _folder()

    def _folder(self, folder: str, top: str) -> tuple[_Ignores, str, str | None]:
        """(the ignore files that apply in ``folder``, its path from ``top``, what ignores it or a
        folder above it)."""
        key = (folder, top)
        if key in self._in:
            return self._in[key]
        if folder == top:
            ign, rel, by = _Ignores(), "", None
        else:
            parent, name = os.path.split(folder)
            ign, rel, by = self._folder(parent, top)
            rel = f"{rel}/{name}" if rel else name
            by = by or ign.ignored_by(rel, True)
        ign = ign.enter(folder, rel, os.path.relpath(folder), self.skipped)
        self._in[key] = (ign, rel, by)
        return ign, rel, by

    def of(self, path: str, is_dir: bool) -> tuple[_Ignores, str, str | None]:
        """For a named path: (the ignore files of the folder holding it, its path from the top, what
        ignores it or a folder above it). A named folder's own ignore files are the walk's."""
        absolute = os.path.abspath(path)
        parent = os.path.dirname(absolute)
        top = _repo_top(absolute if is_dir else parent) or (absolute if is_dir else parent)
        if absolute == top:
            return _Ignores(), "", None
        ign, rel, by = self._folder(parent, top)
        rel = f"{rel}/{os.path.basename(absolute)}" if rel else os.path.basename(absolute)
        return ign, rel, by or ign.ignored_by(rel, is_dir)


def _count(ignored: dict | None, source: str, is_dir: bool) -> None:
    if ignored is not None:
        ignored.setdefault(source, [0, 0])[1 if is_dir else 0] += 1


def walk(folder: str, roots=None, ignores: _Ignores | None = None, rel: str = "",
         ignored: dict | None = None) -> tuple[list, list[Skipped]]:
    """The inputs under a folder, sorted (a folder's files, then its subfolders): ``(path, size)`` of
    each file, ``Problem`` for each entry or folder that cannot be read; and the ``Skipped`` ones.
    ``roots``: real paths symlinked files must stay inside (default: the folder). ``ignores``: the
    ignore files that apply above the folder (None: ignore files are not read), ``rel`` the folder's
    path from their top; what they ignore is left out (ignored folders are not entered) and counted
    in ``ignored`` (source -> [files, folders])."""
    roots = [os.path.realpath(folder)] if roots is None else roots
    found: list = []
    skipped: list[Skipped] = []
    stack = [(folder, os.path.abspath(folder), rel, ignores)]
    while stack:
        d, absolute, rel, ign = stack.pop()
        try:
            with os.scandir(d) as it:
                listing = sorted(it, key=lambda e: e.name)
        except OSError as err:
            found.append(Problem(os.path.normpath(d), f"cannot enter the folder: {describe_error(err)}",
                                 "unknown", False))
            continue
        if ign is not None:
            ign = ign.enter(absolute, rel, d, skipped)
        subdirs = []
        real_dir = os.path.realpath(d)
        for e in listing:
            what, why, size = _classify(e, roots, real_dir)
            if not what:
                continue
            sub = f"{rel}/{e.name}" if rel else e.name
            if ign is not None:
                by = ign.ignored_by(sub, what == "dir")
                if by is not None:
                    _count(ignored, by, what == "dir")
                    continue
            path = os.path.normpath(e.path)
            if what == "dir":
                subdirs.append((e.path, os.path.join(absolute, e.name), sub, ign))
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
    def __init__(self, roots, respect=None, force_exclude: bool = False):
        self.roots = roots
        self.out = Inputs()
        self.seen: set[str] = set()
        self.respect = respect or (lambda path: False)
        self.force_exclude = force_exclude
        self.above = _Above(self.out.skipped)

    def _forced_out(self, raw: str, is_dir: bool) -> str | None:
        """--force-exclude: the source that ignores a named path (or a folder above it), else None."""
        if not self.force_exclude or not self.respect(os.path.join(raw, "_") if is_dir else raw):
            return None
        return self.above.of(raw, is_dir)[2]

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
            if self._forced_out(raw, False):
                return
            why = _link_error(e) if os.path.islink(raw) else describe_error(e)
            self.out.entries.append(Problem(raw, why, _report_kind(raw), True))
            return
        is_dir = stat.S_ISDIR(st.st_mode)
        forced_out = self._forced_out(raw, is_dir)
        if is_dir:
            w = Walked(raw, itself=forced_out)
            self.out.walks.append(w)
            if forced_out:
                return
            ign, rel = None, ""
            if self.respect(os.path.join(raw, "_")):    # the configuration of the folder's files
                ign, rel, _ = self.above.of(raw, True)
            found, skipped = walk(raw, self.roots, ign, rel, w.ignored)
            self.out.skipped.extend(skipped)
            for f in found:
                w.found.append(f.path if isinstance(f, Problem) else f[0])
                if isinstance(f, Problem):
                    self.out.entries.append(f)
                else:
                    self.add(f[0], False, f[1])
            return
        if forced_out:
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
            read_stdin=read_stdin, respect_gitignore=None, force_exclude: bool = False) -> Inputs:
    """The inputs in command-line order, each file once (by real path), the skipped notices and the
    named folders' walks. ``respect_gitignore(path)``: whether ignore files apply to a path (a named
    file, or a path inside a named folder: its configuration's ``respect-gitignore``); None: never.
    ``force_exclude``: named paths they ignore are left out too."""
    named = paths or ["."]
    roots = [os.path.realpath(p) for p in named if p != "-" and os.path.isdir(p)]
    c = _Collector(roots, respect_gitignore, force_exclude)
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


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def unmatched(got: Inputs, excluded, items) -> list[str]:
    """Warnings for the inputs that match no model file: each named folder whose walk left nothing
    to check (``excluded(path)``: the configuration's ``exclude`` drops a walked file), saying what
    the ignore files and ``exclude`` left out; and each named file checked (``items``, the
    ``jobs.Item`` kept) that is none of the four kinds by its name or its content."""
    out = []
    checked = None
    for w in got.walks:
        dropped = sum(1 for p in w.found if excluded(p))
        if dropped < len(w.found):
            continue
        if dropped:     # also named on the command line (so checked, exclude or not)?
            checked = checked or {os.path.realpath(it.path) for it in items if it.read_from is not None}
            if any(os.path.realpath(p) in checked for p in w.found):
                continue
        why = [f"--force-exclude: the folder is ignored by {w.itself}"] if w.itself else []
        for source in IGNORE_SOURCES:
            files, folders = w.ignored.get(source, (0, 0))
            what = " and ".join(_plural(n, word) for n, word in ((files, "file"), (folders, "folder")) if n)
            if what:
                why.append(f"{what} ignored by {source}")
        if dropped:
            why.append(f"{_plural(dropped, 'file')} excluded by `exclude`")
        hint = "; --no-respect-gitignore checks them" if w.itself or w.ignored else ""
        out.append(f"md5lint: warning: {w.path}: {FOUND_NONE}" + (f" ({', '.join(why)}{hint})" if why else ""))
    for it in items:
        if it.explicit and it.read_from is not None and it.kind == "unknown":
            out.append(f"md5lint: warning: {it.path}: not a .md5mesh, .md5anim, .md5camera or .def file "
                       "(neither its name nor its content says which); checked anyway")
    return out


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
