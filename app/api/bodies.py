"""Request bodies kept within bounds: a little in memory, the rest in temporary files.

Every upload (a raw body, or each ``file`` part of a multipart form) is written into a
:class:`Spool`. A spool keeps its bytes in memory only while both budgets allow it:

* the request's own share, ``MD5LINT_SPOOL_THRESHOLD_BYTES`` (1 MiB) for all its files together;
* the server-wide :class:`BodyMemory`, ``MD5LINT_BODY_MEMORY_BYTES`` (256 MiB) for every request.

Past either, the spool moves to a temporary file in a private folder (``MD5LINT_SPOOL_DIR``,
else the system's temp dir) and every further byte is written there from a worker thread (the
event loop never writes to a file; it only deletes them). The validation worker is then given the
file's *path* (:class:`app.api.work.OnDisk`) and reads it itself, so a large upload is neither copied nor
pickled by the event-loop process; small ones go as ``bytes``.

:class:`RequestBodies` owns one request's spools; the route closes it when the request ends,
however it ends (report, error, client gone, budget exceeded): each temporary file is deleted then,
and the request's memory is given back. The folder itself is removed at shutdown
(:class:`SpoolFolder`); folders left by a server that was killed are removed at the next start.

:class:`SpoolingMultiPartParser` is Starlette's multipart parser writing file parts into spools
(python-multipart itself bounds the part headers: 8 per part, about 4 KB each).
"""
from __future__ import annotations

import os
import re
import shutil
import tempfile
import threading
from contextlib import suppress
from pathlib import Path

import anyio.to_thread
from starlette.datastructures import Headers, UploadFile
from starlette.formparsers import MultiPartParser

from app.api.work import OnDisk

FOLDER_PREFIX = "md5lint-uploads-"
WRITE_BATCH = 64 * 1024               # bytes gathered per write to a spooled file


class BodyMemory:
    """The server-wide budget of request-body bytes held in memory (event loop only)."""

    def __init__(self, limit: int):
        self.limit = max(0, limit)
        self.held = 0
        self.peak = 0

    def take(self, n: int) -> bool:
        if self.held + n > self.limit:
            return False
        self.held += n
        self.peak = max(self.peak, self.held)
        return True

    def give(self, n: int) -> None:
        self.held -= n


class SpoolFolder:
    """The private folder of one server process's temporary files."""

    def __init__(self, parent: str | None = None):
        self.parent = Path(parent or tempfile.gettempdir())
        self.path: Path | None = None
        self._lock = threading.Lock()

    def open(self) -> Path:
        """The folder (created on first use; the lifespan opens it at start-up)."""
        with self._lock:
            if self.path is None:
                self.parent.mkdir(parents=True, exist_ok=True)
                _remove_stale(self.parent)
                self.path = Path(tempfile.mkdtemp(prefix=f"{FOLDER_PREFIX}{os.getpid()}-",
                                                  dir=self.parent))
            return self.path

    def close(self) -> None:
        with self._lock:
            if self.path is not None:
                shutil.rmtree(self.path, ignore_errors=True)
                self.path = None


_STALE = re.compile(re.escape(FOLDER_PREFIX) + r"(\d+)-[A-Za-z0-9_]+")


def _remove_stale(parent: Path) -> None:
    """Remove folders of ours whose server process no longer exists (it was killed)."""
    with suppress(OSError):
        for d in parent.iterdir():
            m = _STALE.fullmatch(d.name)
            if m is None or int(m.group(1)) == os.getpid():
                continue
            try:
                if d.is_symlink() or not d.is_dir() or d.stat().st_uid != os.getuid():
                    continue
                os.kill(int(m.group(1)), 0)
            except ProcessLookupError:
                shutil.rmtree(d, ignore_errors=True)
            except OSError:
                continue


class RequestBodies:
    """One request's spools and its share of the memory budget. ``close()`` frees both."""

    def __init__(self, memory: BodyMemory, threshold: int, folder: SpoolFolder):
        self.memory = memory
        self.threshold = max(0, threshold)
        self.folder = folder
        self.in_memory = 0
        self.spools: list[Spool] = []
        self.closed = False

    def spool(self) -> "Spool":
        s = Spool(self)
        self.spools.append(s)
        return s

    def _take(self, n: int) -> bool:
        if self.closed or self.in_memory + n > self.threshold or not self.memory.take(n):
            return False
        self.in_memory += n
        return True

    def _give(self, n: int) -> None:
        self.in_memory -= n
        self.memory.give(n)

    def close(self) -> None:
        """Delete every temporary file and give the memory back (idempotent)."""
        self.closed = True
        for s in self.spools:
            s.close()
        self.spools.clear()
        if self.in_memory:
            self._give(self.in_memory)

    def __enter__(self) -> "RequestBodies":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Spool:
    """One upload's bytes: in memory while the budgets allow, else in a temporary file.

    On disk, small chunks are gathered up to ``WRITE_BATCH`` bytes per write (one thread hop per
    batch, however finely the client slices its body). The file is open only while its upload
    streams in (``complete()`` closes it), so a form with hundreds of parts does not hold
    hundreds of descriptors."""

    def __init__(self, owner: RequestBodies):
        self._owner = owner
        self._buf = bytearray()           # in memory (counted in the budgets)
        self._bytes: bytes | None = None  # the same, once handed out by content()
        self._pending = bytearray()       # on disk: not written yet (at most WRITE_BATCH)
        self._fd: int | None = None
        self.path: str | None = None
        self.size = 0

    async def write(self, data: bytes) -> None:
        if not data:
            return
        if self.path is None:
            if self._bytes is None and self._owner._take(len(data)):
                self._buf += data
            else:                               # over a budget: move to disk now
                moved = len(self._buf)
                await anyio.to_thread.run_sync(self._write_to_disk, data)
                if moved:
                    self._owner._give(moved)
        else:
            self._pending += data
            if len(self._pending) >= WRITE_BATCH:
                await self._flush()
        self.size += len(data)

    async def _flush(self) -> None:
        if self._pending:
            data, self._pending = self._pending, bytearray()
            await anyio.to_thread.run_sync(self._write_to_disk, data)

    def _write_to_disk(self, data) -> None:
        """In a worker thread: create the file on first use (with what was in memory), append."""
        if self.path is None:
            fd, path = tempfile.mkstemp(dir=self._owner.folder.open(), suffix=".upload")
            self._fd, self.path = fd, path
            if self._bytes is not None:          # written to after content(): unusual, kept exact
                self._buf, self._bytes = bytearray(self._bytes), None
            if self._buf:
                _write_all(fd, self._buf)
            self._buf = bytearray()
        elif self._fd is None:
            self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
        _write_all(self._fd, data)

    async def complete(self) -> None:
        """The upload is complete: write what is pending and close the file (its path stays
        valid until ``close()``)."""
        await self._flush()
        self._close_fd()

    def _close_fd(self) -> None:
        if self._fd is not None:
            with suppress(OSError):
                os.close(self._fd)
            self._fd = None

    def content(self) -> bytes | OnDisk:
        """What the job gets (after ``complete()``): the bytes (small uploads) or the file's path."""
        if self._pending:
            raise RuntimeError("content() before complete()")
        if self.path is not None:
            return OnDisk(self.path, self.size)
        if self._bytes is None:                  # one copy, then the buffer is let go
            self._bytes, self._buf = bytes(self._buf), bytearray()
        return self._bytes

    def close(self) -> None:
        self._close_fd()
        self._buf, self._bytes, self._pending = bytearray(), None, bytearray()
        if self.path is not None:
            with suppress(OSError):
                os.unlink(self.path)
            self.path = None


def _write_all(fd: int, data) -> None:
    view = memoryview(data)
    while view:
        n = os.write(fd, view)
        view = view[n:]


class _SpoolUpload(UploadFile):
    """An UploadFile whose data goes into a Spool (only what the parser calls is implemented)."""

    def __init__(self, spool: Spool, filename: str | None, headers: Headers):
        super().__init__(file=None, size=0, filename=filename, headers=headers)  # type: ignore[arg-type]
        self.spool = spool

    async def write(self, data: bytes) -> None:
        await self.spool.write(data)
        self.size = self.spool.size

    async def seek(self, offset: int) -> None:
        await self.spool.complete()         # the parser seeks to 0 when a part is complete

    async def read(self, size: int = -1) -> bytes:  # pragma: no cover - never used
        raise NotImplementedError("read the spool's content() instead")

    async def close(self) -> None:
        self.spool.close()


class SpoolingMultiPartParser(MultiPartParser):
    """Starlette's multipart parser, writing each file part into a spool of ``bodies``."""

    def __init__(self, headers, stream, bodies: RequestBodies, **limits):
        super().__init__(headers, stream, **limits)
        self.bodies = bodies

    def on_headers_finished(self) -> None:
        super().on_headers_finished()
        part = self._current_part
        if part.file is not None:
            part.file = _SpoolUpload(self.bodies.spool(), part.file.filename, part.file.headers)
