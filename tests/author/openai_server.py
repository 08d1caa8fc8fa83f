"""A real OpenAI-compatible HTTP server on loopback that plays a script, for tests only.

Mocking the `openai` package would test our assumptions about it; this server makes the official
client do real HTTP, so status codes, headers, timeouts and request bodies behave as they do
against OpenAI, vLLM, Ollama or llama.cpp. Each chat request consumes the next script entry, and
every request is recorded so tests can assert what actually reached the server.
"""

from __future__ import annotations

import json
import threading
from collections import deque
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any


@dataclass(frozen=True)
class Reply:
    """Answer 200 with `content` as the assistant message (use this for malformed text)."""

    content: str
    finish_reason: str = "stop"


@dataclass(frozen=True)
class Status:
    """Answer with an HTTP error status and an OpenAI-style error body."""

    code: int
    message: str = "scripted error"
    headers: dict[str, str] = field(default_factory=dict)
    error_code: str | None = None
    """The `error.code` field of the body, e.g. OpenAI's `insufficient_quota`."""


@dataclass(frozen=True)
class Delay:
    """Wait `seconds` (longer than the client's timeout) before answering with `then`."""

    seconds: float
    then: Entry = field(default_factory=lambda: Reply("{}"))


@dataclass(frozen=True)
class RawBody:
    """Answer 200 with this body verbatim (e.g. a proxy's HTML page instead of JSON)."""

    body: str
    content_type: str = "text/html"


Entry = dict | Reply | Status | Delay | RawBody
"""A dict is returned as the assistant's content, serialised as JSON."""


def rate_limited(retry_after_s: float) -> Status:
    return Status(429, "Rate limit reached", {"Retry-After": str(retry_after_s)})


def response_format_rejected(kind: str = "json_schema") -> Status:
    """What vLLM / llama.cpp builds without structured output say to `response_format`."""
    return Status(400, f"response_format type '{kind}' is not supported by this server")


@dataclass(frozen=True)
class RecordedRequest:
    method: str
    path: str
    headers: dict[str, str]
    body: dict[str, Any] | None


class ScriptedOpenAIServer:
    """`POST /v1/chat/completions` and `GET /v1/models` on 127.0.0.1, on a free port.

    Use as a context manager or call `start()` / `stop()`. `base_url` is what the client needs.
    """

    def __init__(self, models: tuple[str, ...] = ("test-model",)) -> None:
        self.models = models
        self.requests: list[RecordedRequest] = []
        self._script: deque[Entry] = deque()
        self._lock = threading.Lock()
        self._stopping = threading.Event()
        self._httpd = ThreadingHTTPServer(("127.0.0.1", 0), _handler_for(self))
        self._httpd.daemon_threads = True
        self._thread = threading.Thread(target=self._httpd.serve_forever, args=(0.02,), daemon=True)

    @property
    def base_url(self) -> str:
        host, port = self._httpd.server_address[:2]
        return f"http://{host}:{port}/v1"

    def script(self, *entries: Entry) -> None:
        """Append answers; chat requests consume them in order."""
        with self._lock:
            self._script.extend(entries)

    @property
    def chat_requests(self) -> list[dict[str, Any]]:
        """Bodies of the chat-completion requests received so far, in order."""
        return [r.body or {} for r in self.requests if r.path.endswith("/chat/completions")]

    @property
    def remaining(self) -> int:
        return len(self._script)

    def start(self) -> ScriptedOpenAIServer:
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stopping.set()
        self._httpd.shutdown()
        self._httpd.server_close()
        self._thread.join(timeout=5)

    def __enter__(self) -> ScriptedOpenAIServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def _record(self, request: RecordedRequest) -> None:
        with self._lock:
            self.requests.append(request)

    def _next(self) -> Entry | None:
        with self._lock:
            return self._script.popleft() if self._script else None


def _handler_for(server: ScriptedOpenAIServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"

        def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - stdlib signature
            """Keep test output clean."""

        def do_GET(self) -> None:  # noqa: N802 - stdlib naming
            server._record(RecordedRequest("GET", self.path, dict(self.headers), None))
            if self.path.rstrip("/") == "/v1/models":
                data = [{"id": m, "object": "model", "created": 0, "owned_by": "test"}
                        for m in server.models]
                self._send_json(200, {"object": "list", "data": data})
            else:
                self._send_error(Status(404, f"no route {self.path}"))

        def do_POST(self) -> None:  # noqa: N802 - stdlib naming
            length = int(self.headers.get("Content-Length", 0))
            body = json.loads(self.rfile.read(length) or b"null")
            server._record(RecordedRequest("POST", self.path, dict(self.headers), body))
            if self.path.rstrip("/") != "/v1/chat/completions":
                self._send_error(Status(404, f"no route {self.path}"))
                return
            if body.get("model") not in server.models:
                self._send_error(Status(404, f"The model `{body.get('model')}` does not exist"))
                return
            entry = server._next()
            if entry is None:
                self._send_error(Status(418, "scripted server: script exhausted"))
                return
            self._answer(entry, body)

        def _answer(self, entry: Entry, body: dict[str, Any]) -> None:
            if isinstance(entry, Delay):
                if server._stopping.wait(entry.seconds):
                    return
                entry = entry.then
            if isinstance(entry, Status):
                self._send_error(entry)
                return
            if isinstance(entry, RawBody):
                data = entry.body.encode()
                self.send_response(200)
                self.send_header("Content-Type", entry.content_type)
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)
                return
            reply = entry if isinstance(entry, Reply) else Reply(json.dumps(entry))
            prompt_words = sum(len(str(m.get("content", "")).split()) for m in body["messages"])
            completion_words = len(reply.content.split())
            self._send_json(200, {
                "id": f"chatcmpl-{len(server.requests)}",
                "object": "chat.completion",
                "created": 0,
                "model": body["model"],
                "choices": [{
                    "index": 0,
                    "message": {"role": "assistant", "content": reply.content},
                    "finish_reason": reply.finish_reason,
                    "logprobs": None,
                }],
                "usage": {
                    "prompt_tokens": prompt_words,
                    "completion_tokens": completion_words,
                    "total_tokens": prompt_words + completion_words,
                },
            })

        def _send_error(self, status: Status) -> None:
            error = {"message": status.message, "type": "invalid_request_error",
                     "code": status.error_code,
                     "param": None}
            self._send_json(status.code, {"error": error}, status.headers)

        def _send_json(self, code: int, payload: dict[str, Any],
                       headers: dict[str, str] | None = None) -> None:
            data = json.dumps(payload).encode()
            try:
                self.send_response(code)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                for name, value in (headers or {}).items():
                    self.send_header(name, value)
                self.end_headers()
                self.wfile.write(data)
            except (BrokenPipeError, ConnectionResetError):
                pass  # the client gave up (timeout test); nothing to deliver

    return Handler
