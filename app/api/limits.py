"""ASGI middleware that caps the request body size while it streams in.

uvicorn has no body-size option and Starlette's multipart parser does not bound file parts, so
this middleware sits in front of the app:

* a ``Content-Length`` above the limit is answered with 413 at once, before any body is read;
* otherwise every ``http.request`` message is counted as it is received (this also covers chunked
  bodies that have no ``Content-Length``). Once the count passes the limit the app's next
  ``receive()`` raises, and whatever the app would have answered is replaced by a 413.

The body is never buffered here: the app reads it chunk by chunk, and it can hold at most
``limit`` bytes of it.
"""
from __future__ import annotations

import json

from starlette.types import ASGIApp, Message, Receive, Scope, Send

from app.api.problems import PROBLEM_TYPE, problem_body


class BodyTooLarge(Exception):
    """Raised inside the app by ``receive()`` when the body passes the limit."""


class UploadLimitMiddleware:
    def __init__(self, app: ASGIApp, max_bytes: int):
        self.app = app
        self.max_bytes = max_bytes

    async def _reject(self, scope: Scope, send: Send) -> None:
        body = json.dumps(problem_body(
            413, f"The request body is larger than the limit of {self.max_bytes} bytes.",
            instance=scope.get("path"), limit=self.max_bytes)).encode()
        await send({"type": "http.response.start", "status": 413,
                    "headers": [(b"content-type", PROBLEM_TYPE.encode()),
                                (b"content-length", str(len(body)).encode()),
                                (b"connection", b"close")]})
        await send({"type": "http.response.body", "body": body})

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        for name, value in scope.get("headers", ()):
            if name == b"content-length":
                try:
                    declared = int(value)
                except ValueError:
                    declared = -1
                if declared < 0:
                    await _send_bad_length(scope, send)
                    return
                if declared > self.max_bytes:
                    await self._reject(scope, send)
                    return

        received = 0
        exceeded = False
        started = False

        async def limited_receive() -> Message:
            nonlocal received, exceeded
            if exceeded:
                raise BodyTooLarge()
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > self.max_bytes:
                    exceeded = True
                    raise BodyTooLarge()
            return message

        async def guarded_send(message: Message) -> None:
            nonlocal started
            if exceeded:
                # the app answered something after its receive() failed: swallow it
                return
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, limited_receive, guarded_send)
        except BodyTooLarge:
            pass
        except Exception:
            if not exceeded:
                raise
        if exceeded and not started:
            await self._reject(scope, send)


async def _send_bad_length(scope: Scope, send: Send) -> None:
    body = json.dumps(problem_body(400, "The Content-Length header is not a valid number.",
                                   instance=scope.get("path"))).encode()
    await send({"type": "http.response.start", "status": 400,
                "headers": [(b"content-type", PROBLEM_TYPE.encode()),
                            (b"content-length", str(len(body)).encode()),
                            (b"connection", b"close")]})
    await send({"type": "http.response.body", "body": body})
