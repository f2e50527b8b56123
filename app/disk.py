"""Reading the disk safely, and what pairing may read besides the inputs (CLI only; never the REST
service).

md5lint runs on checkouts anyone can send as a pull request, so every file it opens goes through
``open_regular``: the path is stat'ed first and only a regular file is opened (a FIFO would block,
a device may act on open); it is opened non-blocking and the open file must be the file that was
stat'ed; files of pseudo file systems (``/proc``, ``/sys``, ``/dev``, or a "regular" file that says
it is empty but is not, as ``/proc`` files do) are refused. A refusal or an I/O error is an
``Unreadable`` with the reason in words; callers turn it into a report (MD903) or skip the file.

Pairing (app/pairing.py) reads through one ``Disk`` per check: .def files near the inputs, the
md5mesh an anim is checked against, and the header and hierarchy of anims on disk that pair with
a checked mesh. Those reads stay inside the *project roots* of the inputs (for each input: the
closest folder, from its own upwards, that holds ``.git``, else the closest that holds
md5lint.toml, .md5lint.toml or pyproject.toml, else ``MAX_ANCESTORS`` levels up), are limited in
size, and only read files whose names end in .md5mesh, .md5anim or .def. Each file is read at most
once per ``Disk`` (one per group of files checked together, app/check.py).
"""
from __future__ import annotations

import errno
import glob
import os
import re
import stat

MAX_DEF_FILES = 64
MAX_DEF_BYTES = 8 << 20
MAX_MODEL_BYTES = 512 << 20       # an md5mesh or md5anim that pairing reads whole
MAX_HEADER_BYTES = 8 << 20        # the header + hierarchy prefix of an anim on disk
MAX_ANCESTORS = 6                 # levels searched above a file when no project root marker is found
MAX_ROOT_SEARCH = 64              # levels searched for a project root marker
MAX_DISK_ANIMS = 1024             # anims on disk one mesh is checked against
FIRST_CHUNK = 8 << 10             # first read of an anim header (about 150 joints)
HEADER_TOKENS = 64                # tokens before `hierarchy` in an anim header (it has about 12)
PSEUDO_ROOTS = ("/proc", "/sys", "/dev")
GIT_MARKER = ".git"
CONFIG_MARKERS = ("md5lint.toml", ".md5lint.toml", "pyproject.toml")
PAIRING_SUFFIXES = (".md5mesh", ".md5anim", ".def")

_MODES = ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISSOCK, "a socket"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
          (stat.S_ISDIR, "a folder"))


class Unreadable(OSError):
    """A path md5lint will not or cannot read (an OSError, so ``except OSError`` covers it), with the
    reason in words."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason

    def __str__(self) -> str:
        return self.reason


def describe_error(e: OSError) -> str:
    """An OSError in words (no traceback, no errno numbers)."""
    if e.errno == errno.ENOENT:
        return "it does not exist (removed while md5lint ran, or a dangling symlink)"
    if e.errno == errno.ELOOP:
        return "a symlink loop"
    if e.errno in (errno.EACCES, errno.EPERM):
        return "permission denied"
    if e.errno == errno.ENAMETOOLONG:
        return "the name is too long"
    return e.strerror or type(e).__name__


def special_kind(st: os.stat_result) -> str | None:
    """What a non-regular file is ("a FIFO (named pipe)", ...), None for a regular file."""
    for test, name in _MODES:
        if test(st.st_mode):
            return name
    return None if stat.S_ISREG(st.st_mode) else "not a regular file"


def _devices(paths) -> frozenset[int]:
    out = set()
    for root in paths:
        try:
            out.add(os.stat(root).st_dev)
        except OSError:
            pass
    return frozenset(out)


PSEUDO_DEVICES = _devices(PSEUDO_ROOTS)   # the file systems of /proc, /sys and /dev (a constant)


def is_pseudo(st: os.stat_result, real: str | None = None) -> bool:
    """A file of a pseudo file system: on the device of /proc, /sys or /dev, or (given its real path)
    below one of them (debugfs, cgroup and the like are mounted there on devices of their own)."""
    if st.st_dev in PSEUDO_DEVICES:
        return True
    return real is not None and any(real == r or real.startswith(r + "/") for r in PSEUDO_ROOTS)


def refusal(st: os.stat_result, real: str | None = None) -> str | None:
    """Why a file stat'ed as ``st`` (``real``: its real path, when known) must not be opened, or
    None for an ordinary regular file."""
    kind = special_kind(st)
    if kind is not None:
        return kind
    if is_pseudo(st, real):
        return "a /proc-like pseudo file"
    return None


def open_regular(path: str, limit: int | None = None):
    """A binary file object for ``path``, only if it is an ordinary regular file (at most ``limit``
    bytes); raises Unreadable otherwise. Follows symlinks (callers decide about those)."""
    try:
        st = os.stat(path)
    except OSError as e:
        raise Unreadable(describe_error(e)) from None
    except ValueError:   # a NUL byte in the name
        raise Unreadable("the name holds a NUL byte") from None
    why = refusal(st)
    if why is not None:
        raise Unreadable(why)
    if limit is not None and st.st_size > limit:
        raise Unreadable(f"larger than md5lint reads for pairing ({limit >> 20} MiB)")
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except OSError as e:
        raise Unreadable(describe_error(e)) from None
    now = os.fstat(fd)
    if (now.st_dev, now.st_ino) != (st.st_dev, st.st_ino) or not stat.S_ISREG(now.st_mode):
        os.close(fd)
        raise Unreadable("it changed while md5lint opened it")
    return os.fdopen(fd, "rb")


def read_regular(path: str, limit: int | None = None) -> bytes:
    """The bytes of an ordinary regular file (see ``open_regular``); raises Unreadable."""
    fh = open_regular(path, limit)
    size = os.fstat(fh.fileno()).st_size
    try:
        with fh:
            data = fh.read(-1 if limit is None else limit + 1)
    except OSError as e:
        raise Unreadable(describe_error(e)) from None
    if limit is not None and len(data) > limit:
        raise Unreadable(f"larger than md5lint reads for pairing ({limit >> 20} MiB)")
    if data and not size:
        raise Unreadable("a /proc-like pseudo file (it says it is empty but is not)")
    return data


def inside(path: str, roots) -> bool:
    """The real path of ``path`` is one of ``roots`` (real paths) or below one."""
    real = os.path.realpath(path)
    return any(real == r or real.startswith(r.rstrip(os.sep) + os.sep) for r in roots)


def ancestors(path: str, levels: int = MAX_ANCESTORS) -> list[str]:
    """The folder of ``path`` and up to ``levels`` folders above it."""
    d = os.path.dirname(os.path.abspath(path))
    out = []
    for _ in range(levels + 1):
        out.append(d)
        parent = os.path.dirname(d)
        if parent == d:
            break
        d = parent
    return out


def _marker_in(folder: str) -> str | None:
    if os.path.exists(os.path.join(folder, GIT_MARKER)):
        return "git"
    if any(os.path.isfile(os.path.join(folder, n)) for n in CONFIG_MARKERS):
        return "config"
    return None


def project_root(path: str) -> str:
    """The project root of a file: the closest folder above it holding ``.git`` (the checkout), else
    the closest holding md5lint.toml, .md5lint.toml or pyproject.toml, else MAX_ANCESTORS levels up."""
    chain = ancestors(path, MAX_ROOT_SEARCH)
    config = None
    for d in chain:
        found = _marker_in(d)
        if found == "git":
            return d
        if found == "config" and config is None:
            config = d
    return config or chain[min(MAX_ANCESTORS, len(chain) - 1)]


def find_ci(base: str, rel: str) -> str | None:
    """``base/rel`` on disk, matching each component case-insensitively (as md5lint resolves decl
    paths, docs/engine.md §6.3). A leading '/' is ignored and a '..' component never resolves."""
    cur = base
    parts = [p for p in rel.replace("\\", "/").split("/") if p and p != "."]
    if not parts or ".." in parts:
        return None
    for part in parts:
        cand = os.path.join(cur, part)
        if os.path.exists(cand):
            cur = cand
            continue
        try:
            names = os.listdir(cur)
        except (OSError, ValueError):
            return None
        low = part.lower()
        hit = next((n for n in sorted(names) if n.lower() == low), None)
        if hit is None:
            return None
        cur = os.path.join(cur, hit)
    return cur if os.path.isfile(cur) else None


# the body of an md5anim hierarchy block up to its closing brace, skipping strings and comments the
# way the lexer does (possessive, so a block that is not closed yet fails fast)
_HIERARCHY_BODY = re.compile(rb'(?:[^"/}]++|"[^"\n]*+"|//[^\n]*+|/\*.*?\*/|/(?![/*]))*+}', re.S)


def _prefix_end(data: bytes) -> int | None:
    """Offset just after the ``}`` that closes the md5anim hierarchy block (a brace in a comment or
    a joint name does not count); None when ``data`` does not hold it (yet), -1 when no
    ``hierarchy {`` follows the header's few tokens (not a plain md5anim)."""
    from schemas.lexer import EOF, NAME, PUNCT, Lexer
    lx = Lexer(data, record=False)
    for _ in range(HEADER_TOKENS):
        t = lx.next()
        if t.kind == EOF:
            return None
        if t.kind == NAME and t.text == "hierarchy":
            brace = lx.next()
            if brace.kind == EOF:
                return None
            if not (brace.kind == PUNCT and brace.text == "{"):
                return -1
            m = _HIERARCHY_BODY.match(data, brace.end)
            return m.end() if m else None
    return -1


def _header_ok(doc, cut: int) -> bool:
    """The prefix read holds the whole hierarchy, without a reader issue before its end."""
    h, n = doc.hierarchy, doc.num_joints
    if h is None or n is None or n.int_value is None or len(h) != n.int_value:
        return False
    return all(i.start >= cut - 1 for i in doc.issues)


class Disk:
    """The disk reads of one check (pairing's), each file at most once, inside the project roots.

    ``whole_anims``: read anims on disk whole (for the bounds check against them), not just their
    header and hierarchy."""

    def __init__(self, *, whole_anims: bool = False):
        self.whole_anims = whole_anims
        self.roots: set[str] = set()
        self.bytes_read = 0
        self._docs: dict[tuple[str, str], object] = {}
        self._heads: dict[str, object] = {}
        self._lists: dict[str, list[str]] = {}
        self._roots_of: dict[str, str] = {}
        self._searched: dict[str, list[str]] = {}
        self._real: dict[str, str] = {}

    # ---- where reads may go -----------------------------------------------------------------
    def root_of(self, path: str) -> str:
        folder = os.path.dirname(os.path.abspath(path))
        if folder not in self._roots_of:
            self._roots_of[folder] = project_root(path)
        return self._roots_of[folder]

    def add_roots(self, paths) -> None:
        """Allow reads inside the project roots of these (input) paths."""
        folders = {os.path.dirname(os.path.abspath(p)): p for p in paths}
        for p in folders.values():
            self.roots.add(os.path.realpath(self.root_of(p)))

    def real(self, path: str) -> str:
        """``os.path.realpath(path)``, once per path."""
        if path not in self._real:
            self._real[path] = os.path.realpath(path)
        return self._real[path]

    def allowed(self, path: str) -> bool:
        """Pairing may read ``path``: a .md5mesh/.md5anim/.def name inside a project root."""
        if not path.lower().endswith(PAIRING_SUFFIXES):
            return False
        real = self.real(path)
        return any(real == r or real.startswith(r.rstrip(os.sep) + os.sep) for r in self.roots)

    def search_folders(self, path: str) -> list[str]:
        """The folder of ``path`` and those above it, up to its project root."""
        folder = os.path.dirname(os.path.abspath(path))
        if folder not in self._searched:
            root = os.path.realpath(self.root_of(path))
            out = []
            for d in ancestors(path, MAX_ROOT_SEARCH):
                out.append(d)
                if os.path.realpath(d) == root:
                    break
            self._searched[folder] = out
        return self._searched[folder]

    def files(self, folder: str, suffix: str) -> list[str]:
        """Regular files (symlinks followed) in ``folder`` whose names end in ``suffix`` (any case),
        sorted, as paths joined to ``folder``."""
        key = os.path.abspath(folder or ".")
        if key not in self._lists:
            names: list[str] = []
            try:
                with os.scandir(key) as it:
                    for e in it:
                        try:
                            if e.is_file():
                                names.append(e.name)
                        except OSError:
                            continue
            except OSError:
                pass
            self._lists[key] = sorted(names)
        low = suffix.lower()
        return [os.path.join(folder, n) for n in self._lists[key] if n.lower().endswith(low)]

    # ---- reads ------------------------------------------------------------------------------
    def _read(self, path: str, limit: int) -> bytes | None:
        if not self.allowed(path):
            return None
        try:
            data = read_regular(path, limit)
        except Unreadable:
            return None
        self.bytes_read += len(data)
        return data

    def document(self, path: str, kind: str):
        """The Document of a file on disk (None when it may not or cannot be read)."""
        key = (os.path.realpath(path), kind)
        if key not in self._docs:
            limit = MAX_DEF_BYTES if kind == "def" else MAX_MODEL_BYTES
            data = self._read(path, limit)
            doc = None
            if data is not None:
                from schemas.reader import read
                doc = read(data, kind)
            self._docs[key] = doc
        return self._docs[key]

    def anim_header(self, path: str):
        """An md5anim's Document read from the prefix up to the end of its hierarchy (the whole file
        with ``whole_anims``, or when the prefix does not read cleanly). None when unreadable."""
        real = os.path.realpath(path)
        if self.whole_anims or (real, "md5anim") in self._docs:
            return self.document(path, "md5anim")
        if real not in self._heads:
            self._heads[real] = self._head(path)
        return self._heads[real]

    def _head(self, path: str):
        from schemas.reader import read
        if not self.allowed(path):
            return None
        try:
            fh = open_regular(path, MAX_MODEL_BYTES)
        except Unreadable:
            return None
        data, cut, want = b"", None, FIRST_CHUNK
        with fh:
            while cut is None and len(data) < MAX_HEADER_BYTES:
                try:
                    more = fh.read(want)
                except OSError:
                    return None
                if not more:
                    break
                data += more
                cut = _prefix_end(data)
                want = len(data)
        self.bytes_read += len(data)
        if cut is not None and cut > 0:
            doc = read(data[:cut], "md5anim")
            if _header_ok(doc, cut):
                return doc
        return self.document(path, "md5anim")   # no clean prefix: read (and cache) the whole file

    def defs_near(self, paths: list[str], known: set[str]) -> list[tuple[str, object]]:
        """(path, DefDocument) of the ``*.def`` files in the folders of ``paths`` and the folders above
        them up to their project roots, and those folders' ``def/`` folders (at most MAX_DEF_FILES,
        each at most MAX_DEF_BYTES)."""
        dirs: dict[str, None] = {}
        folders = {os.path.dirname(os.path.abspath(p)): p for p in paths}
        for p in folders.values():
            for d in self.search_folders(p):
                dirs.setdefault(d, None)
        seen = set(known)
        found: list[tuple[str, object]] = []
        for d in dirs:
            for pattern in (os.path.join(glob.escape(d), "*.def"), os.path.join(glob.escape(d), "def", "*.def")):
                for p in sorted(glob.glob(pattern)):
                    rp = os.path.realpath(p)
                    if rp in seen:
                        continue
                    seen.add(rp)
                    if len(found) >= MAX_DEF_FILES:
                        return found
                    doc = self.document(p, "def")
                    if doc is not None:
                        found.append((p, doc))
        return found
