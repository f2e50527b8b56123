"""A bounded, isolated pool for the CPU-bound validation jobs, with an admission queue and budgets.

At most ``max_concurrent`` jobs run at once; at most ``queue_size`` more wait for a worker. A job
that finds both full is refused at once with :class:`QueueFull` (the route answers 503 +
Retry-After) instead of piling up memory.

Two backends (setting ``executor``):

``process`` (default): one process per slot
    Each of the ``max_concurrent`` slots is its own ``multiprocessing`` *spawn* process with its
    own ``Pipe``; the parent hands a job to an idle worker and nothing else ever shares it. So a
    worker that dies (killed, segfault, ``os._exit``, a budget) fails only the job it was
    running (:class:`WorkerCrashed` or :class:`BudgetExceeded`); unlike a
    ``ProcessPoolExecutor``, nothing else in flight is touched. The dead worker is replaced at
    once in the background (spawned, ``work.worker_init`` and ``work.warm_up``); jobs that arrive
    meanwhile wait in the queue for it instead of getting a 503. A worker that dies while idle is
    noticed through its process sentinel (``loop.add_reader``) and replaced the same way; a job
    sent to a worker that died before acknowledging it is re-dispatched (it never ran). An
    exception raised by a job is re-raised in the caller, with the worker's traceback as its
    ``__cause__``, and the worker carries on. ``warm_up=`` replaces ``work.warm_up`` (tests).

    Each job occupies one thread of a small private thread pool for its whole round trip (send
    the job, wait for the acknowledgement and the reply): the event loop never blocks on a pipe.
    Large ``bytes`` arguments and results (the uploads) are sent *out of band*: the pickle only
    holds a reference and the buffer itself goes straight from the caller's object to the pipe
    (``os.write`` releases the GIL), so a 60 MB upload costs the event loop no copy at all.
    (The service sends uploads past ``MD5LINT_SPOOL_THRESHOLD_BYTES`` as the path of the file
    they were spooled to, ``work.OnDisk``, which the worker reads itself: app/api/bodies.py.)

    Budgets (:class:`Budget`, from ``MD5LINT_JOB_TIMEOUT_SECONDS``, ``MD5LINT_JOB_CPU_SECONDS``
    and ``MD5LINT_WORKER_MEMORY_MB``; 0 turns one off):

    * **wall clock**, enforced in the parent: the time from dispatch to reply (time spent
      waiting in the queue does not count). When it runs out the worker is killed (SIGKILL) and
      replaced, and the caller gets ``BudgetExceeded("wall")``.
    * **CPU**, enforced by the kernel: before each job the worker sets its soft ``RLIMIT_CPU``
      to its CPU time so far plus the budget (rounded up to a whole second, the granularity of
      the limit) and clears it afterwards. Past it the kernel sends SIGXCPU, whose default
      action ends the worker (``RLIMIT_CORE`` is 0, so no core file); the parent sees the signal
      in the exit code: ``BudgetExceeded("cpu")``.
    * **memory**, enforced by the kernel: each worker runs under ``RLIMIT_AS`` (address space,
      which includes the upload it receives). An allocation past it raises ``MemoryError`` in
      the job; the worker reports ``BudgetExceeded("memory")`` and exits, since a process that
      ran out of memory is not trusted with the next job; it is replaced like any other.

    Cancellation: when the task awaiting :meth:`ValidationPool.run` is cancelled (the route does
    so when the client disconnects), a job still in the queue is dropped without ever being
    sent, and a running job's worker is killed and replaced, so an abandoned job costs no more
    CPU. Cancelling a job never affects another one.

    The budgets and the sentinel watch need a POSIX system (Linux: the Docker image).

``thread``
    ``anyio.to_thread.run_sync`` with a ``CapacityLimiter`` (used by the in-process TestClient
    tests). Same admission queue and :class:`QueueFull`, but a thread cannot be killed: there are
    no budgets and cancelling a running job only abandons its result.
"""
from __future__ import annotations

import asyncio
import io
import logging
import math
import multiprocessing
import os
import pickle
import signal
import time
import traceback
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from contextlib import suppress
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any, Callable

import anyio
import anyio.to_thread

from app.api import work

try:
    import resource
except ImportError:  # pragma: no cover - not POSIX: no kernel limits (CPU and memory budgets)
    resource = None

log = logging.getLogger("md5lint.api")

MIB = 1024 * 1024
OUT_OF_BAND_MIN = 64 * 1024   # bytes objects at least this large bypass the pickle
EXIT_MEMORY = 86              # a worker's exit code after a MemoryError (if its report is lost)
READY_TIMEOUT = 120.0         # seconds a new worker may take to start and warm up
STOP_GRACE = 5.0              # seconds between SIGTERM and SIGKILL when the pool stops
DISPATCH_TRIES = 3            # attempts for a job whose worker died before accepting it
ACCEPTED = b""                # the worker's acknowledgement that it has read a job


class QueueFull(Exception):
    """No free worker and no room in the queue."""


class WorkerCrashed(Exception):
    """The worker running the job died (it is replaced; no other job is affected)."""


class BudgetExceeded(Exception):
    """The job went over one of its budgets and was stopped (its worker is replaced).

    ``kind`` is ``"wall"`` (seconds), ``"cpu"`` (CPU seconds) or ``"memory"`` (MB); ``limit`` is
    the budget and ``used`` what the job had used when it was stopped (``None`` if unknown).
    """

    _WHAT = {"wall": ("wall-clock time", "s"), "cpu": ("CPU time", "s"), "memory": ("memory", "MB")}

    def __init__(self, kind: str, limit: float | None, used: float | None = None):
        self.kind, self.limit, self.used = kind, limit, used
        what, unit = self._WHAT[kind]
        msg = f"the validation exceeded its {what} budget"
        if limit:
            msg += f" of {limit:g} {unit}"
        if used is not None:
            msg += f" (stopped after {used:.1f} {unit})" if kind != "memory" else \
                f" ({used:.0f} {unit} in use when an allocation failed)"
        super().__init__(msg)


class _RemoteTraceback(Exception):
    """The worker-side traceback, attached as ``__cause__`` of a job's exception."""

    def __init__(self, tb: str):
        super().__init__(tb)

    def __str__(self) -> str:
        return f'\n"""\n{self.args[0]}"""'


class _NotAccepted(Exception):
    """The worker died before it acknowledged the job: the job never ran."""


@dataclass(frozen=True)
class Budget:
    """Limits per job (process mode only); 0 or ``None`` disables one."""

    wall_seconds: float | None = 60.0
    cpu_seconds: float | None = 60.0
    memory_mb: int | None = 2048

    @classmethod
    def from_settings(cls, settings: Any) -> "Budget":
        return cls(settings.job_timeout_seconds, settings.job_cpu_seconds, settings.worker_memory_mb)


# --- the wire: a pickle whose large bytes objects follow it as separate messages -------------

class _Pickler(pickle.Pickler):
    def __init__(self, file: io.BytesIO, buffers: list[bytes]):
        super().__init__(file, protocol=pickle.HIGHEST_PROTOCOL)
        self.buffers = buffers

    def persistent_id(self, obj: Any) -> int | None:
        if type(obj) is bytes and len(obj) >= OUT_OF_BAND_MIN:
            self.buffers.append(obj)
            return len(self.buffers) - 1
        return None


class _Unpickler(pickle.Unpickler):
    def __init__(self, data: bytes, conn: Connection):
        super().__init__(io.BytesIO(data))
        self.conn = conn

    def persistent_load(self, pid: int) -> bytes:
        return self.conn.recv_bytes()     # the buffers arrive in the order they were referenced


def _dumps(obj: Any) -> tuple[bytes, list[bytes]]:
    f = io.BytesIO()
    buffers: list[bytes] = []
    _Pickler(f, buffers).dump(obj)
    return f.getvalue(), buffers


def _send(conn: Connection, head: bytes, buffers: list[bytes]) -> None:
    conn.send_bytes(head)
    for b in buffers:
        conn.send_bytes(b)


# --- the worker process ----------------------------------------------------------------------

def _cpu_time() -> float:
    t = os.times()
    return t.user + t.system


def _set_soft_limit(name: str, soft: int | None) -> None:
    """Set the soft limit ``resource.RLIMIT_<name>`` (``None``: up to the hard limit again). The
    hard limit is left alone: an unprivileged process could never raise it back."""
    limit = getattr(resource, f"RLIMIT_{name}", None)
    if limit is None:
        return
    _, hard = resource.getrlimit(limit)
    if soft is None:
        soft = hard
    elif hard != resource.RLIM_INFINITY:
        soft = min(soft, hard)
    resource.setrlimit(limit, (soft, hard))


def _peak_mb() -> float | None:
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmPeak:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return None


def _worker_main(conn: Connection, parent_pid: int, memory_mb: int | None,
                 warm_up: Callable[[], Any] | None) -> None:
    """A worker's life: limits, warm-up, then one job at a time until told to stop."""
    _set_soft_limit("CORE", 0)
    if hasattr(signal, "SIGXCPU"):       # its default action ends the process: the CPU budget
        signal.signal(signal.SIGXCPU, signal.SIG_DFL)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGXCPU})
    if memory_mb:
        _set_soft_limit("AS", int(memory_mb * MIB))
    work.worker_init(parent_pid)
    try:
        (warm_up or work.warm_up)()
        _send(conn, *_dumps(("ready", _cpu_time())))
        _serve(conn)
        return
    except MemoryError:
        pass                    # outside the handler: the failed job's frames are freed first
    except (EOFError, OSError):
        return                  # the parent is gone
    with suppress(Exception):
        _send(conn, *_dumps(("memory", _peak_mb())))
    os._exit(EXIT_MEMORY)


def _serve(conn: Connection) -> None:
    while True:
        try:
            job = _Unpickler(conn.recv_bytes(), conn).load()
        except (EOFError, MemoryError):
            raise
        except Exception as e:      # e.g. the job's function cannot be imported in a worker
            conn.send_bytes(ACCEPTED)
            _send(conn, *_dumps_reply(("fatal", e, traceback.format_exc(), _cpu_time())))
            return                  # the rest of that message is unread: this worker is done
        if job is None:
            return
        conn.send_bytes(ACCEPTED)
        fn, args, cpu_seconds = job
        del job
        reply = _run_job(fn, args, cpu_seconds)
        del args
        _send(conn, *_dumps_reply(reply))


def _run_job(fn: Callable[..., Any], args: tuple, cpu_seconds: float | None) -> tuple:
    if cpu_seconds:
        _set_soft_limit("CPU", math.ceil(_cpu_time() + cpu_seconds))
    try:
        return ("ok", fn(*args), "", _cpu_time())
    except MemoryError:
        raise
    except BaseException as e:       # like ProcessPoolExecutor: the caller gets the exception
        return ("error", e, traceback.format_exc(), _cpu_time())
    finally:
        if cpu_seconds:
            _set_soft_limit("CPU", None)


def _dumps_reply(reply: tuple) -> tuple[bytes, list[bytes]]:
    """Pickle ``(kind, value, traceback, cpu)``; a value that cannot be pickled becomes a
    RuntimeError that says so."""
    try:
        return _dumps(reply)
    except MemoryError:
        raise
    except Exception as e:
        kind, value, tb, cpu = reply
        what = "result" if kind == "ok" else f"exception {value!r}"
        err = RuntimeError(f"the job's {what} could not be sent back: {e!r}")
        return _dumps(("fatal" if kind == "fatal" else "error", err, tb, cpu))


# --- the parent: one worker and its I/O ------------------------------------------------------

@dataclass(eq=False)
class _Worker:
    proc: Any                    # multiprocessing.process.BaseProcess
    conn: Connection
    cpu: float = 0.0             # its CPU seconds after its last job (base of the next CPU limit)
    watched: bool = False

    @property
    def pid(self) -> int:
        return self.proc.pid


def _exchange(w: _Worker, job: tuple) -> tuple:
    """In an I/O thread: send ``job``, wait for the worker's reply and return it. Or
    ``("unsent", exc)`` (the job cannot be pickled), ``("dead", accepted, exitcode)`` (the
    worker's end of the pipe closed first), ``("garbled", exc)`` (the reply cannot be read)."""
    try:
        head, buffers = _dumps(job)
    except Exception as e:
        return ("unsent", e)
    accepted = False
    try:
        with suppress(OSError):      # a dead reader: its reply (if any) or EOF comes below
            _send(w.conn, head, buffers)
        del head, buffers
        first = w.conn.recv_bytes()
        if first == ACCEPTED:
            accepted = True
            first = w.conn.recv_bytes()
        return _Unpickler(first, w.conn).load()
    except (EOFError, OSError):
        w.proc.join(1.0)
        return ("dead", accepted, w.proc.exitcode)
    except Exception as e:
        return ("garbled", e)


def _exit_reason(code: int | None) -> str:
    if code is None:
        return "still running"
    if code < 0:
        with suppress(ValueError):
            return f"killed by {signal.Signals(-code).name}"
        return f"killed by signal {-code}"
    return f"exit code {code}"


def _started(proc: Any) -> bool:
    try:
        return proc.pid is not None
    except ValueError:               # already closed
        return False


def _end(procs: list[tuple[Any, Connection]], grace: float = STOP_GRACE, close: bool = True) -> None:
    """Stop these processes (SIGTERM, then SIGKILL after ``grace``) and reap them; then close
    their pipes unless ``close`` is false (another thread may still be reading one)."""
    started = [p for p, _ in procs if _started(p)]
    for p in started:
        with suppress(Exception):
            p.terminate()
    deadline = time.monotonic() + grace
    for p in started:
        # ValueError: closed meanwhile by the thread that was starting it (the pool is stopping
        # while a replacement warms up; that thread reaps it itself)
        with suppress(ValueError):
            p.join(max(0.0, deadline - time.monotonic()))
            if p.exitcode is None:
                with suppress(Exception):
                    p.kill()
                p.join(grace)
    if not close:
        return
    for p, conn in procs:
        conn.close()
        with suppress(ValueError):
            p.close()


# --- the pool --------------------------------------------------------------------------------

class ValidationPool:
    def __init__(self, mode: str = "process", max_concurrent: int = 1, queue_size: int = 0, *,
                 budget: Budget | None = None, warm_up: Callable[[], Any] | None = None):
        self.mode = mode
        self.max_concurrent = max(1, max_concurrent)
        self.queue_size = max(0, queue_size)
        self.budget = budget or Budget()
        self.warm_up = warm_up          # top level, run once in each new worker (work.warm_up)
        self.in_flight = 0          # running + waiting; only touched from the event loop
        self._running = 0           # process mode: jobs dispatched to a worker
        self.ready = False
        self._limiter: anyio.CapacityLimiter | None = None
        self._ctx = multiprocessing.get_context("spawn")
        self._reset()

    def _reset(self) -> None:
        self._io: ThreadPoolExecutor | None = None
        self._startup: asyncio.Future | None = None
        self._stopping = False
        self._workers: set[_Worker] = set()          # live workers (idle or busy)
        self._idle: list[_Worker] = []
        self._waiters: deque[asyncio.Future] = deque()
        self._replacing: set[asyncio.Task] = set()
        self._procs: dict[Any, Connection] = {}      # every process started and not yet reaped

    @property
    def capacity(self) -> int:
        return self.max_concurrent + self.queue_size

    @property
    def full(self) -> bool:
        return self.in_flight >= self.capacity

    @property
    def running(self) -> int:
        """Jobs running now (the rest of ``in_flight`` waits for a worker)."""
        if self.mode == "process":
            return self._running
        return int(self._limiter.borrowed_tokens) if self._limiter is not None else 0

    @property
    def queued(self) -> int:
        return max(0, self.in_flight - self.running)

    @property
    def worker_pids(self) -> list[int]:
        """The pids of the live workers (process mode)."""
        return sorted(w.pid for w in self._workers)

    # lifecycle

    async def start(self) -> None:
        if self.mode == "process":
            try:
                await self._ensure_started()
            except BaseException:
                await self.stop()        # no half-started pool left behind
                raise
        else:
            self._limiter = anyio.CapacityLimiter(self.max_concurrent)
            await anyio.to_thread.run_sync(self.warm_up or work.warm_up, limiter=self._limiter)
        self.ready = True

    async def _ensure_started(self) -> None:
        if self._startup is None:
            self._stopping = False
            self._io = ThreadPoolExecutor(2 * self.max_concurrent + 2, thread_name_prefix="md5lint-pool")
            self._startup = asyncio.ensure_future(self._spawn_all())
        await asyncio.shield(self._startup)

    async def _spawn_all(self) -> None:
        results = await asyncio.gather(*(self._spawn() for _ in range(self.max_concurrent)),
                                       return_exceptions=True)
        errors = [r for r in results if isinstance(r, BaseException)]
        for w in results:
            if isinstance(w, _Worker):
                self._add(w)
        if errors:
            raise errors[0]

    async def stop(self) -> None:
        self.ready = False
        if self.mode != "process" or self._startup is None or self._stopping:
            return
        self._stopping = True
        while self._waiters:
            fut = self._waiters.popleft()
            if not fut.done():
                fut.set_exception(WorkerCrashed("the validation pool is stopping"))
        tasks = [*self._replacing, self._startup]
        for t in tasks:
            t.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
        for w in list(self._workers):
            self._unwatch(w)
        self._workers.clear()
        self._idle.clear()
        await asyncio.get_running_loop().run_in_executor(None, self._stop_processes)
        self._reset()

    def _stop_processes(self) -> None:
        io_threads, self._io = self._io, None
        _end(list(self._procs.items()), close=False)
        if io_threads is not None:
            io_threads.shutdown(wait=True)     # the workers are gone: every blocked read ends
        _end(list(self._procs.items()))        # a worker a thread was still starting
        self._procs.clear()

    # running a job

    async def run(self, fn: Callable[..., Any], *args: Any) -> Any:
        if self.full:
            raise QueueFull()
        self.in_flight += 1
        try:
            if self.mode == "process":
                return await self._run_process(fn, args)
            if self._limiter is None:
                self._limiter = anyio.CapacityLimiter(self.max_concurrent)
            return await anyio.to_thread.run_sync(lambda: fn(*args), limiter=self._limiter)
        finally:
            self.in_flight -= 1

    async def _run_process(self, fn: Callable[..., Any], args: tuple) -> Any:
        await self._ensure_started()
        job = (fn, args, self.budget.cpu_seconds or None)
        for _ in range(DISPATCH_TRIES):
            worker = await self._acquire()
            self._running += 1
            try:
                return await self._dispatch(worker, job)
            except _NotAccepted:
                log.warning("validation worker %s died before taking a job; sending it elsewhere",
                            worker.pid)
            finally:
                self._running -= 1
        raise WorkerCrashed("no validation worker could take the job")

    async def _acquire(self) -> _Worker:
        if self._stopping:
            raise WorkerCrashed("the validation pool is stopping")
        if self._idle:
            return self._idle.pop()
        fut = asyncio.get_running_loop().create_future()
        self._waiters.append(fut)
        try:
            return await fut
        except asyncio.CancelledError:
            if fut.done() and not fut.cancelled():
                self._release(fut.result())      # handed a worker just as it was cancelled
            else:
                with suppress(ValueError):
                    self._waiters.remove(fut)
            raise

    def _release(self, worker: _Worker) -> None:
        if worker not in self._workers:
            return                      # retired, or the pool stopped meanwhile
        while self._waiters:
            fut = self._waiters.popleft()
            if not fut.done():
                fut.set_result(worker)
                return
        self._idle.append(worker)

    async def _dispatch(self, worker: _Worker, job: tuple) -> Any:
        loop = asyncio.get_running_loop()
        started = time.monotonic()
        fut = loop.run_in_executor(self._io, _exchange, worker, job)
        fut.add_done_callback(_consume)
        try:
            done, _ = await asyncio.wait({fut}, timeout=self.budget.wall_seconds or None)
        except asyncio.CancelledError:
            self._retire(worker, fut, "its job was cancelled")
            raise
        if not done:
            self._retire(worker, fut, "its job ran out of wall-clock time")
            raise BudgetExceeded("wall", self.budget.wall_seconds, time.monotonic() - started)
        return self._settle(worker, fut.result())

    def _settle(self, worker: _Worker, reply: tuple) -> Any:
        """The outcome of one job on ``worker``: its result, or the matching exception."""
        kind = reply[0]
        if kind in ("ok", "error"):
            worker.cpu = reply[3]
            self._release(worker)
            if kind == "ok":
                return reply[1]
            raise _remote(reply[1], reply[2])
        if kind == "unsent":
            self._release(worker)
            raise reply[1]
        if kind == "fatal":
            self._retire(worker, None, "it could not load a job")
            raise _remote(reply[1], reply[2])
        if kind == "memory":
            self._retire(worker, None, "it ran out of memory")
            raise BudgetExceeded("memory", self.budget.memory_mb, reply[1])
        if kind == "garbled":
            self._retire(worker, None, f"its reply could not be read ({reply[1]!r})")
            raise WorkerCrashed("the validation worker's reply could not be read") from reply[1]
        self._died(worker, *reply[1:])

    def _died(self, worker: _Worker, accepted: bool, code: int | None) -> None:
        """The worker's pipe closed during a job: say why, as an exception."""
        self._retire(worker, None, f"it died ({_exit_reason(code)})")
        limit = self.budget.cpu_seconds
        if code == -getattr(signal, "SIGXCPU", 0xFFFF):
            used = math.ceil(worker.cpu + limit) - worker.cpu if limit else None
            raise BudgetExceeded("cpu", limit, used)
        if code == EXIT_MEMORY:
            raise BudgetExceeded("memory", self.budget.memory_mb)
        if not accepted:
            raise _NotAccepted()
        raise WorkerCrashed(f"the validation worker stopped unexpectedly ({_exit_reason(code)})")

    # workers coming and going

    def _start_worker(self) -> _Worker:
        """In an I/O thread: spawn a worker and wait until it has warmed up."""
        parent, child = self._ctx.Pipe()
        proc = self._ctx.Process(target=_worker_main, name="md5lint-validate", daemon=True,
                                 args=(child, os.getpid(), self.budget.memory_mb or None,
                                       self.warm_up))
        self._procs[proc] = parent
        try:
            proc.start()
        finally:
            child.close()
        if not parent.poll(READY_TIMEOUT):
            self._procs.pop(proc, None)
            _end([(proc, parent)], grace=0)
            raise RuntimeError("a validation worker did not warm up in time")
        try:
            ready = _Unpickler(parent.recv_bytes(), parent).load()
        except EOFError:
            ready = ("dead",)
        if ready[0] != "ready":
            proc.join(1.0)
            why = "out of memory: raise MD5LINT_WORKER_MEMORY_MB" if ready[0] == "memory" \
                else _exit_reason(proc.exitcode)
            self._procs.pop(proc, None)
            _end([(proc, parent)], grace=0)
            raise RuntimeError(f"a validation worker failed to start ({why})")
        return _Worker(proc, parent, cpu=ready[1])

    async def _spawn(self) -> _Worker:
        return await asyncio.get_running_loop().run_in_executor(self._io, self._start_worker)

    def _add(self, worker: _Worker) -> None:
        if self._stopping:
            return                      # stop() ends every process it started
        self._workers.add(worker)
        with suppress(NotImplementedError):   # a loop without add_reader: found dead at dispatch
            asyncio.get_running_loop().add_reader(worker.proc.sentinel, self._on_exit, worker)
            worker.watched = True
        self._release(worker)

    def _unwatch(self, worker: _Worker) -> None:
        if worker.watched:
            worker.watched = False
            asyncio.get_running_loop().remove_reader(worker.proc.sentinel)

    def _on_exit(self, worker: _Worker) -> None:
        """The worker's sentinel: it ended. Replace it now if idle (else its job's I/O sees it)."""
        self._unwatch(worker)
        if worker in self._idle:
            self._idle.remove(worker)
            self._retire(worker, None, "it exited while idle")

    def _retire(self, worker: _Worker, io: asyncio.Future | None, why: str) -> None:
        """Kill ``worker`` (if still alive), and start its replacement in the background."""
        if worker not in self._workers:
            return
        self._workers.discard(worker)
        self._unwatch(worker)
        with suppress(Exception):
            worker.proc.kill()
        log.warning("replacing validation worker %s: %s", worker.pid, why)
        task = asyncio.ensure_future(self._replace(worker, io))
        self._replacing.add(task)
        task.add_done_callback(self._replacing.discard)

    async def _replace(self, old: _Worker, io: asyncio.Future | None) -> None:
        loop = asyncio.get_running_loop()
        if io is not None:
            await asyncio.wait({io})       # its I/O thread has let go of the pipe
        await loop.run_in_executor(self._io, self._reap, old)
        delay = 0.5
        while True:
            try:
                worker = await self._spawn()
                break
            except (RuntimeError, OSError):
                log.exception("could not start a validation worker; retrying in %.1f s", delay)
                await asyncio.sleep(delay)
                delay = min(2 * delay, 10.0)
        self._add(worker)

    def _reap(self, worker: _Worker) -> None:
        if self._procs.pop(worker.proc, None) is not None:
            _end([(worker.proc, worker.conn)], grace=1.0)


def _remote(exc: BaseException, tb: str) -> BaseException:
    """The job's exception, with the worker's traceback as its cause (as ProcessPoolExecutor)."""
    exc.__cause__ = _RemoteTraceback(tb)
    return exc


def _consume(fut: asyncio.Future) -> None:
    """Retrieve the I/O thread's outcome even when nobody awaits it (cancelled or timed-out job)."""
    if not fut.cancelled():
        fut.exception()
