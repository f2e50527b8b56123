"""Job functions for tests/service/test_pool.py: top level, so a spawned worker can import them."""
from __future__ import annotations

import os
import time
from pathlib import Path

MIB = 1024 * 1024


def pid() -> int:
    return os.getpid()


def sleep_then(seconds: float, value: str = "done") -> str:
    time.sleep(seconds)
    return value


def record_then_sleep(path: str, seconds: float) -> int:
    """Write this worker's pid to ``path`` (atomically), then sleep: the side effect proves it ran."""
    tmp = Path(path + ".tmp")
    tmp.write_text(str(os.getpid()))
    os.replace(tmp, path)
    time.sleep(seconds)
    return os.getpid()


def burn_cpu(seconds: float) -> float:
    """Spin until this process has used ``seconds`` more CPU time."""
    t = os.times()
    end = t.user + t.system + seconds
    x = 0
    while True:
        for _ in range(10_000):
            x += 1
        t = os.times()
        if t.user + t.system >= end:
            return t.user + t.system


def allocate(mb: int) -> int:
    block = bytearray(mb * MIB)          # zero pages: address space, little RSS
    return len(block)


def total_bytes(files: list[tuple[str, bytes, str | None]]) -> int:
    return sum(len(data) for _, data, _ in files)


def echo(value):
    return value


def fail(message: str) -> None:
    raise ValueError(message)


def exit_now(code: int) -> None:
    os._exit(code)


def warm_up() -> bool:
    """A quick stand-in for app.api.work.warm_up, so each test's pool starts fast."""
    return True


def unpicklable_result():
    return lambda: None
