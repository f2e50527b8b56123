"""ASGI middleware that bounds a request before the app sees it: its URL, its body size while it
streams in, and how long its body may stay silent.

uvicorn has no body-size or body-timeout option and Starlette's multipart parser does not bound
file parts, so this middleware sits in front of the app:

* a query string longer than ``max_query_bytes`` is answered with 414 at once (parsing it, and the
  selector lists in it, is work the event loop would do in proportion to its size);
* a ``Content-Length`` above the limit is answered with 413 at once, before any body is read;
* otherwise every ``http.request`` message is counted as it is received (this also covers chunked
  bodies that have no ``Content-Length``). Once the count passes the limit the app's next
  ``receive()`` raises, and whatever the app would have answered is replaced by a 413;
* while the body is incomplete, each ``receive()`` waits at most ``idle_timeout`` seconds for the
  next part of it. When the client sends nothing for that long the app's ``receive()`` raises,
  the answer is a 408 and the connection is closed (the request's admission slot, memory and
  temporary files are freed as the app unwinds). Once the body is complete ``receive()`` waits
  without a limit: the route waits on it for the client to disconnect.

The body is never buffered here: the app reads it chunk by chunk, and it can hold at most
``limit`` bytes of it.
"""
from __future__ import annotations

import json

import anyio
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from app.api.problems import PROBLEM_TYPE, BodyAborted, problem_body

MAX_QUERY_BYTES = 32 * 1024


class BodyTooLarge(BodyAborted):
    """Raised inside the app by ``receive()`` when the body passes the limit."""


class BodyIdle(BodyAborted):
    """Raised inside the app by ``receive()`` when the body stayed silent for the idle timeout."""


class UploadLimitMiddleware:
    def __init__(self, app: ASGIApp, max_bytes: int, idle_timeout: float | None = None,
                 max_query_bytes: int = MAX_QUERY_BYTES):
        self.app = app
        self.max_bytes = max_bytes
        self.idle_timeout = idle_timeout or None
        self.max_query_bytes = max_query_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        if await self._refused_at_once(scope, send):
            return
        body = _GuardedBody(receive, send, self.max_bytes, self.idle_timeout)
        try:
            await self.app(scope, body.receive, body.send)
        except Exception:       # BodyAborted included: raised by body.receive, answered below
            if body.failure is None:
                raise
        if body.failure is not None and not body.started:
            if isinstance(body.failure, BodyTooLarge):
                await self._too_large(scope, send)
            else:
                await _send_problem(scope, send, 408, f"The request body sent nothing for "
                                                      f"{body.idle:g} s; the connection is closed.",
                                    idle_timeout=body.idle)

    async def _refused_at_once(self, scope: Scope, send: Send) -> bool:
        """Answer 414 (query string), 400 (bad Content-Length) or 413 (declared too large) before
        the app runs; whether it did."""
        if len(scope.get("query_string", b"")) > self.max_query_bytes:
            await _send_problem(scope, send, 414, f"The query string is longer than the limit of "
                                                  f"{self.max_query_bytes} bytes.",
                                limit=self.max_query_bytes)
            return True
        for name, value in scope.get("headers", ()):
            if name == b"content-length":
                try:
                    declared = int(value)
                except ValueError:
                    declared = -1
                if declared < 0:
                    await _send_problem(scope, send, 400, "The Content-Length header is not a valid number.")
                    return True
                if declared > self.max_bytes:
                    await self._too_large(scope, send)
                    return True
        return False

    async def _too_large(self, scope: Scope, send: Send) -> None:
        await _send_problem(scope, send, 413, f"The request body is larger than the limit of "
                                              f"{self.max_bytes} bytes.", limit=self.max_bytes)


class _GuardedBody:
    """One request's ``receive`` and ``send`` as the app sees them: the body counted against
    ``max_bytes`` and each wait for more of it bounded by ``idle`` seconds (``failure`` says which
    limit was hit); once ``receive`` has failed, whatever the app sends is swallowed."""

    def __init__(self, receive: Receive, send: Send, max_bytes: int, idle: float | None):
        self._receive, self._send = receive, send
        self.max_bytes = max_bytes
        self.idle = idle
        self.received = 0
        self.failure: BodyAborted | None = None
        self.complete = False
        self.started = False

    async def receive(self) -> Message:
        if self.failure is not None:
            raise self.failure
        if self.complete or self.idle is None:
            message = await self._receive()
        else:
            with anyio.move_on_after(self.idle) as scope_:
                message = await self._receive()
            if scope_.cancelled_caught:
                self.failure = BodyIdle()
                raise self.failure
        if message["type"] == "http.request":
            self.received += len(message.get("body", b""))
            if not message.get("more_body", False):
                self.complete = True
            if self.received > self.max_bytes:
                self.failure = BodyTooLarge()
                raise self.failure
        return message

    async def send(self, message: Message) -> None:
        if self.failure is not None:
            # the app answered something after its receive() failed: swallow it
            return
        if message["type"] == "http.response.start":
            self.started = True
        await self._send(message)


async def _send_problem(scope: Scope, send: Send, status: int, detail: str, **extra) -> None:
    body = json.dumps(problem_body(status, detail, instance=scope.get("path"), **extra)).encode()
    await send({"type": "http.response.start", "status": status,
                "headers": [(b"content-type", PROBLEM_TYPE.encode()),
                            (b"content-length", str(len(body)).encode()),
                            (b"connection", b"close")]})
    await send({"type": "http.response.body", "body": body})
