"""Paste mode: a person carries each request to a chat UI and brings the answer back.

`LLMClient(config, responder=...)` sends every model call to a responder instead of an HTTP
endpoint; the answer then goes through the same parsing, schema check, repair rounds, cache,
call log and (in the author) validation and reflection as a served one. Two responders:

- `StdinResponder`: prints the request (system and user text, the JSON Schema) and reads the
  answer from stdin, up to a line ``END`` or the end of the input;
- `ExchangeResponder`: writes ``req-NNN.md`` into a folder and waits for ``resp-NNN.txt``
  there (for a person, a script or another agent that answers through files).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from leacl.author.llm.errors import LLMError
from leacl.fileio import atomic_write_text

END_MARK = "END"
"""A line holding only this ends a pasted answer."""


class NoAnswerError(LLMError):
    """The person gave no answer: the input ended, or the exchange folder timed out."""


@dataclass(frozen=True)
class ManualRequest:
    """One model call, as a person sees it."""

    number: int
    """1-based, in the order the author asks (repair and reflection rounds included)."""
    purpose: str
    conversation: list[dict[str, str]]
    """The chat so far, the answer format spelled out in its system message."""
    schema: Mapping[str, Any]
    schema_name: str

    def markdown(self) -> str:
        parts = [f"# Request {self.number}: {self.purpose}", "",
                 "Paste everything below into a chat with the model (a new chat for request 1; "
                 "later requests of one subtask continue its chat), then bring back its whole "
                 "reply.", ""]
        for message in self.conversation:
            parts += [f"## {message['role']}", "", message["content"], ""]
        parts += [f"(The reply must be one JSON object conforming to the {self.schema_name} "
                  "schema given in the system message.)", ""]
        return "\n".join(parts)


Responder = Callable[[ManualRequest], str]
"""Returns the model's reply text for one request (or raises `NoAnswerError`)."""


class StdinResponder:
    """Prints each request to ``output`` and reads the answer from ``input``."""

    def __init__(self, input: TextIO | None = None, output: TextIO | None = None):
        self._input = input if input is not None else sys.stdin
        self._output = output if output is not None else sys.stdout

    def __call__(self, request: ManualRequest) -> str:
        out = self._output
        out.write(request.markdown())
        out.write(f"\n>>> Paste the reply to request {request.number}, then a line {END_MARK} "
                  "(or end the input):\n")
        out.flush()
        lines: list[str] = []
        ended = False
        for line in self._input:
            if line.strip() == END_MARK:
                ended = True
                break
            lines.append(line)
        if not ended and not "".join(lines).strip():
            raise NoAnswerError(f"no answer to request {request.number} ({request.purpose}): "
                                "the input ended first; run again and paste each reply, then a "
                                f"line {END_MARK}")
        return "".join(lines)


class ExchangeResponder:
    """Writes ``req-NNN.md`` into ``folder`` and waits for ``resp-NNN.txt`` beside it.

    Numbers continue after the highest request already in the folder, so a rerun never
    overwrites an earlier exchange (its answers come from the cache). A reply file is read once
    its size has stayed the same for one poll, so a file still being written is not cut short.
    """

    def __init__(self, folder: Path, *, poll_s: float = 1.0, timeout_s: float | None = None,
                 announce: Callable[[str], None] | None = None,
                 sleep: Callable[[float], None] = time.sleep,
                 clock: Callable[[], float] = time.monotonic):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self._poll_s = poll_s
        self._timeout_s = timeout_s
        self._announce = announce or (lambda text: print(text, flush=True))
        self._sleep = sleep
        self._clock = clock
        taken = [int(p.stem.split("-")[1]) for p in self.folder.glob("req-*.md")
                 if p.stem.split("-")[1].isdigit()]
        self._offset = max(taken, default=0)

    def __call__(self, request: ManualRequest) -> str:
        number = self._offset + request.number
        req = self.folder / f"req-{number:03d}.md"
        resp = self.folder / f"resp-{number:03d}.txt"
        atomic_write_text(req, request.markdown())
        self._announce(f"wrote {req}; waiting for {resp}")
        start = self._clock()
        size = -1
        while True:
            if resp.is_file():
                now = resp.stat().st_size
                if now == size:
                    return resp.read_text(encoding="utf-8")
                size = now
            elif self._timeout_s is not None and self._clock() - start > self._timeout_s:
                raise NoAnswerError(f"no {resp} after {self._timeout_s:g} s; write the reply "
                                    "there and run the same command again (answers so far are "
                                    "cached)")
            self._sleep(self._poll_s)
