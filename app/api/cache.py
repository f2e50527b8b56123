"""A small in-memory cache of finished reports, keyed by a hash of everything that decides them.

Build farms and editors re-send unchanged files all the time; a report depends only on the
files' bytes and names, the rule selection, the mesh choice, ``fail_on`` and the tool version,
so a repeat request is answered from here without validating again. Only the report JSON (what
was already sent back to that client) is kept — never the uploaded bytes — for at most
``ttl`` seconds and ``max_bytes`` in total. ``MD5LINT_REPORT_CACHE_BYTES=0`` turns it off.
"""
from __future__ import annotations

import hashlib
import json
import time
from collections import OrderedDict

import anyio.to_thread

from app import __version__
from app.api.work import OnDisk

READ_CHUNK = 1024 * 1024
HASH_INLINE_BYTES = 1024 * 1024      # more bytes in memory than this: hash them in a thread


def cache_key(files: list[tuple[str, "bytes | OnDisk", str | None]], config: dict, mesh: str | None,
              fail_on: str) -> bytes:
    """The key of a request's report. It reads spooled files (``OnDisk``): call it from a thread
    when there are any, or when the bytes in memory are large (hashlib releases the GIL)."""
    h = hashlib.sha256()
    h.update(json.dumps([__version__, config, mesh, fail_on], sort_keys=True, default=list).encode())
    for name, data, kind in files:
        h.update(json.dumps([name, kind, len(data)]).encode())
        h.update(_digest(data))
    return h.digest()


def _digest(data: "bytes | OnDisk") -> bytes:
    if not isinstance(data, OnDisk):
        return hashlib.sha256(data).digest()
    d = hashlib.sha256()
    with open(data.path, "rb") as f:
        while chunk := f.read(READ_CHUNK):
            d.update(chunk)
    return d.digest()


class ReportCache:
    def __init__(self, max_bytes: int, ttl: float):
        self.max_bytes = max(0, max_bytes)
        self.ttl = ttl
        self.size = 0
        self.hits = 0
        self.misses = 0
        self._items: OrderedDict[bytes, tuple[float, bytes]] = OrderedDict()

    @property
    def enabled(self) -> bool:
        return self.max_bytes > 0 and self.ttl > 0

    async def lookup(self, files: list, config: dict, mesh: str | None,
                     fail_on: str) -> tuple[bytes | None, bytes | None]:
        """(the request's key, its cached report or None); (None, None) when the cache is off. The
        key is computed in a thread when there are spooled files or many bytes in memory."""
        if not self.enabled:
            return None, None
        if any(isinstance(d, OnDisk) for _, d, _ in files) or sum(len(d) for _, d, _ in files) > HASH_INLINE_BYTES:
            key = await anyio.to_thread.run_sync(cache_key, files, config, mesh, fail_on)
        else:
            key = cache_key(files, config, mesh, fail_on)
        return key, self.get(key)

    def get(self, key: bytes) -> bytes | None:
        item = self._items.get(key)
        if item is None or item[0] < time.monotonic():
            if item is not None:
                self._drop(key)
            self.misses += 1
            return None
        self._items.move_to_end(key)
        self.hits += 1
        return item[1]

    def put(self, key: bytes, value: bytes) -> None:
        if not self.enabled or len(value) > self.max_bytes // 4:
            return
        if key in self._items:
            self._drop(key)
        self._items[key] = (time.monotonic() + self.ttl, value)
        self.size += len(value)
        while self.size > self.max_bytes and self._items:
            self._drop(next(iter(self._items)))

    def _drop(self, key: bytes) -> None:
        _, value = self._items.pop(key)
        self.size -= len(value)
