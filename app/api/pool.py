"""A bounded pool for the CPU-bound validation jobs, with an admission queue.

At most ``max_concurrent`` jobs run at once; at most ``queue_size`` more wait for a slot. A job
that finds both full is refused with :class:`QueueFull` (the route answers 503 + Retry-After)
instead of piling up memory.

Two backends (setting ``executor``):

* ``process`` (default): a ``ProcessPoolExecutor`` (spawn context) with ``max_concurrent``
  workers. Validation is mostly Python code that holds the GIL; in a separate process it cannot
  stall the event loop, so ``/healthz`` and uploads stay prompt while a large file is checked.
  The cost is pickling the upload to the worker and the JSON back (about 1 ms per MB).
* ``thread``: ``anyio.to_thread.run_sync`` with a ``CapacityLimiter``. Lower overhead per
  request, but a long validation competes with the event loop for the GIL. See
  ``bench/bench_service.py --probe-large`` for the measurement behind the default.
"""
from __future__ import annotations

import asyncio
import logging
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Callable

import anyio
import anyio.to_thread

from app.api import work

log = logging.getLogger("md5lint.api")


class QueueFull(Exception):
    """No slot and no room in the queue."""


class WorkerCrashed(Exception):
    """A pool process died while running the job (the pool is rebuilt)."""


class ValidationPool:
    def __init__(self, mode: str = "process", max_concurrent: int = 1, queue_size: int = 0):
        self.mode = mode
        self.max_concurrent = max(1, max_concurrent)
        self.queue_size = max(0, queue_size)
        self.in_flight = 0          # running + waiting; only touched from the event loop
        self.ready = False
        self._executor: ProcessPoolExecutor | None = None
        self._limiter: anyio.CapacityLimiter | None = None
        self._sem: asyncio.Semaphore | None = None

    @property
    def capacity(self) -> int:
        return self.max_concurrent + self.queue_size

    @property
    def full(self) -> bool:
        return self.in_flight >= self.capacity

    def _new_executor(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=self.max_concurrent,
                                   mp_context=multiprocessing.get_context("spawn"),
                                   initializer=work.worker_init, initargs=(os.getpid(),))

    async def start(self) -> None:
        if self.mode == "process":
            self._executor = self._new_executor()
            # two jobs per worker in the executor: the next one is already there when a worker frees up
            self._sem = asyncio.Semaphore(2 * self.max_concurrent)
            loop = asyncio.get_running_loop()
            # one warm-up job per worker so every process has imported the engine
            await asyncio.gather(*(loop.run_in_executor(self._executor, work.warm_up)
                                   for _ in range(self.max_concurrent)))
        else:
            self._limiter = anyio.CapacityLimiter(self.max_concurrent)
            await anyio.to_thread.run_sync(work.warm_up, limiter=self._limiter)
        self.ready = True

    async def stop(self) -> None:
        self.ready = False
        executor, self._executor = self._executor, None
        if executor is not None:
            await anyio.to_thread.run_sync(_stop_executor, executor)

    async def run(self, fn: Callable[..., Any], *args: Any) -> Any:
        if self.full:
            raise QueueFull()
        self.in_flight += 1
        try:
            if self.mode == "process":
                return await self._run_process(fn, *args)
            if self._limiter is None:
                self._limiter = anyio.CapacityLimiter(self.max_concurrent)
            return await anyio.to_thread.run_sync(lambda: fn(*args), limiter=self._limiter)
        finally:
            self.in_flight -= 1

    async def _run_process(self, fn: Callable[..., Any], *args: Any) -> Any:
        if self._executor is None:
            self._executor = self._new_executor()
        if self._sem is None:
            # two jobs per worker in the executor: the next one is already there when a worker frees up
            self._sem = asyncio.Semaphore(2 * self.max_concurrent)
        # The semaphore keeps waiting jobs (and their uploads) here rather than in the executor's
        # queue, so a job whose client gave up is dropped before it costs any CPU.
        async with self._sem:
            executor = self._executor
            try:
                return await asyncio.get_running_loop().run_in_executor(executor, fn, *args)
            except BrokenProcessPool:
                log.error("a validation worker died; restarting the pool")
                if self._executor is executor:
                    self._executor = self._new_executor()
                    await anyio.to_thread.run_sync(_stop_executor, executor)
                raise WorkerCrashed() from None


def _stop_executor(executor: ProcessPoolExecutor, grace: float = 5.0) -> None:
    """Shut the pool down without leaving workers behind: a job still running is not waited for."""
    procs = list((getattr(executor, "_processes", None) or {}).values())
    executor.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(grace)
        if p.is_alive():
            p.kill()
            p.join(grace)
