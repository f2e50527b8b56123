"""Admission: how many ``POST /validate`` requests the server holds at once, whatever they are doing.

A request takes a slot *before* its body is read and keeps it until its response: while the body
is received (its bytes are in memory or spooled), while the job waits for a worker, while it runs.
So memory, temporary files and queue time are all bounded by ``capacity`` (``MD5LINT_MAX_CONCURRENT_
VALIDATIONS + MD5LINT_QUEUE_SIZE``): when every slot is taken the request is refused at once with
503 + Retry-After, its body unread. ``/readyz`` reports the counts.

Only the event loop touches it (no locks).
"""
from __future__ import annotations

RECEIVING = "receiving"
VALIDATING = "validating"
DONE = "done"


class Slot:
    """One admitted request. ``received()`` once its body is in; ``release()`` when it ends."""

    __slots__ = ("_admission", "state")

    def __init__(self, admission: "Admission"):
        self._admission = admission
        self.state = RECEIVING

    def received(self) -> None:
        if self.state == RECEIVING:
            self._admission.receiving -= 1
            self._admission.validating += 1
            self.state = VALIDATING

    def release(self) -> None:
        if self.state == RECEIVING:
            self._admission.receiving -= 1
        elif self.state == VALIDATING:
            self._admission.validating -= 1
        self.state = DONE

    def __enter__(self) -> "Slot":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


class Admission:
    def __init__(self, capacity: int):
        self.capacity = max(1, capacity)
        self.receiving = 0      # admitted, body still being read
        self.validating = 0     # body read: cache lookup, queued or running in the pool
        self.refused = 0        # requests answered 503 (since start)

    @property
    def in_flight(self) -> int:
        return self.receiving + self.validating

    @property
    def full(self) -> bool:
        return self.in_flight >= self.capacity

    def enter(self) -> Slot | None:
        """A slot, or ``None`` when all are taken (the caller answers 503 without reading)."""
        if self.full:
            self.refused += 1
            return None
        self.receiving += 1
        return Slot(self)
