"""The one door to a language model: ask for a schema-valid JSON object, get it or a typed error.

Prompt code (decomposition, PDDL, meta-tasks) calls `LLMClient.complete_json` and never sees HTTP.
Behind it: any OpenAI-compatible server (OpenAI, vLLM, Ollama, llama.cpp) through the official
`openai` package; structured output with automatic fallback for servers that lack it; our own
retries, so each one is logged and testable; the answer cache with replay; and the call log.
"""

from __future__ import annotations

import json
import logging
import random
import re
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import openai

from leacl.author.llm.cache import CacheEntry, ResponseCache, Usage, cache_key, sha256_hex
from leacl.author.llm.calllog import CallLog, CallRecord, Outcome
from leacl.author.llm.config import ENV_API_KEY, ENV_BASE_URL, ENV_MODEL, LLMConfig
from leacl.author.llm.errors import (
    CacheMissError,
    LLMAuthError,
    LLMConfigError,
    LLMError,
    LLMNotFoundError,
    LLMOutputError,
    LLMRequestError,
    LLMUnavailableError,
)
from leacl.author.llm.jsonout import (
    JSONExtractionError,
    check_schema,
    extract_json_object,
    validate,
)
from leacl.author.llm.manual import ManualRequest, Responder
from leacl.author.llm.pricing import PRICES_PER_MTOK, estimate_cost_usd
from leacl.author.llm.retry import backoff_delay, retry_after_s

logger = logging.getLogger(__name__)

Message = Mapping[str, str]
"""A chat message: `{"role": "system" | "user" | "assistant", "content": "..."}`."""

FORMAT_KINDS = ("json_schema", "json_object", "prompt")
"""Ways to ask for JSON, strongest first; a client steps down when a server refuses one."""

_REQUESTED_FORMAT = FORMAT_KINDS[0]
_NO_KEY = "no-key"
"""Sent when no key is configured: the openai package requires one, local servers ignore it."""
_SCHEMA_NAME = re.compile(r"^[A-Za-z0-9_-]{1,64}$")
_FORMAT_REJECTION = re.compile(r"response_format|json_schema|json_object|structured output", re.I)
_UNSUPPORTED = re.compile(r"unsupported|not supported|unknown field|unrecognized", re.I)
_OTHER_PARAMETER = re.compile(r"temperature|seed|max_tokens|messages|model", re.I)


@dataclass(frozen=True)
class LLMResult:
    """A validated answer. `data` and `text` are identical whether served live or from the cache."""

    data: dict[str, Any]
    """The JSON object, already checked against the schema."""
    text: str
    """The model's reply verbatim (it may contain prose or fences around `data`)."""
    cached: bool
    """True when served from the cache without contacting the server."""
    usage: Usage
    """Tokens it took to obtain this answer (all repair rounds), as first reported by the server."""
    model: str
    cache_key: str
    """Content address of the request; names the cache file and the call-log lines."""


@dataclass
class _Round:
    """One model call (all its HTTP attempts) of a `complete_json`, as the call log records it."""

    index: int
    conversation: list[dict[str, str]]
    started: float
    attempts: int = 0
    response_format: str | None = None
    usage: Usage = field(default_factory=Usage)
    finish_reason: str | None = None


class LLMClient:
    """Structured-output calls to one OpenAI-compatible endpoint, cached, retried and logged.

    :param config: endpoint, model, sampling and cache settings.
    :param call_log: the run's `llm_calls.jsonl`; None writes no log.
    :param sleep: waits between retries; tests pass a recorder.
    :param clock: monotonic seconds, for latencies.
    :param rng: jitter source for backoff.
    :param prices: USD per million (input, output) tokens by model, see `pricing`.
    :param responder: paste mode (`manual.py`): each call goes to this responder (a person)
        instead of an endpoint, which is then not needed.

    The client remembers which structured-output kind the server accepted, so a server without
    `json_schema` support costs one rejected request per client, not per call.
    """

    def __init__(
        self,
        config: LLMConfig,
        *,
        call_log: Path | None = None,
        sleep: Callable[[float], None] = time.sleep,
        clock: Callable[[], float] = time.monotonic,
        rng: random.Random | None = None,
        prices: Mapping[str, tuple[float, float]] = PRICES_PER_MTOK,
        responder: Responder | None = None,
    ) -> None:
        if not config.model:
            raise LLMConfigError(f"no model configured: set {ENV_MODEL} or pass model=...")
        if responder is None and config.cache_mode != "replay" and not config.is_configured:
            raise LLMConfigError(
                f"no LLM endpoint configured: set {ENV_BASE_URL} (e.g. https://api.openai.com/v1 "
                "or http://localhost:11434/v1) or pass base_url=...; only cache_mode='replay' "
                "works without one"
            )
        self.config = config
        self.cache = ResponseCache(config.cache_dir)
        self._model: str = config.model
        self._call_log = CallLog(call_log) if call_log is not None else None
        self._sleep = sleep
        self._clock = clock
        self._rng = rng if rng is not None else random.Random()
        self._prices = prices
        self._format_index = 0
        self._responder = responder
        self._manual_requests = 0
        self._openai = (
            openai.OpenAI(base_url=config.base_url, api_key=config.api_key or _NO_KEY,
                          max_retries=0, timeout=config.timeout_s)
            if config.base_url else None
        )

    @property
    def response_format(self) -> str:
        """The structured-output kind the next request will try first."""
        return FORMAT_KINDS[self._format_index]

    def close(self) -> None:
        """Release the HTTP connection pool."""
        if self._openai is not None:
            self._openai.close()

    def __enter__(self) -> LLMClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def complete_json(
        self,
        messages: Sequence[Message],
        schema: Mapping[str, Any],
        schema_name: str,
        *,
        purpose: str,
        repair_rounds: int = 0,
    ) -> LLMResult:
        """Ask for one JSON object satisfying `schema`; return it validated.

        :param messages: the chat so far; not modified.
        :param schema: JSON Schema of the answer (subset in `jsonout.SUPPORTED_KEYWORDS`).
        :param schema_name: short identifier sent to the server (letters, digits, `_`, `-`).
        :param purpose: what the call is for (e.g. `"decompose:T3"`); appears in logs and errors.
        :param repair_rounds: re-asks, quoting the problem, allowed after an unusable answer.
        :raises LLMOutputError: the answer is still unusable after `repair_rounds` re-asks.
        :raises CacheMissError: replay mode and the answer is not cached.
        :raises LLMAuthError, LLMNotFoundError, LLMRequestError: the server refused the request.
        :raises LLMUnavailableError: transient failures outlasted `max_retries`.
        """
        if not _SCHEMA_NAME.match(schema_name):
            raise ValueError(f"schema_name must match {_SCHEMA_NAME.pattern}, got {schema_name!r}")
        if repair_rounds < 0:
            raise ValueError(f"repair_rounds must be >= 0, got {repair_rounds}")
        check_schema(schema)
        conversation = _normalise(messages)
        key = cache_key(model=self._model, messages=conversation,
                        temperature=self.config.temperature, seed=self.config.seed,
                        schema_name=schema_name, schema=schema, response_format=_REQUESTED_FORMAT)

        if self.config.cache_mode != "refresh":
            lookup = _Round(0, conversation, self._clock())
            entry = self.cache.get(key)
            if entry is not None:
                self._log(purpose, key, lookup, "cache_hit")
                return _result(entry, cached=True)
            if self.config.cache_mode == "replay":
                miss = CacheMissError(key, purpose, str(self.cache.root))
                self._log(purpose, key, lookup, "cache_miss", miss)
                raise miss

        total = Usage()
        round_ = _Round(0, conversation, self._clock())
        while True:
            try:
                text = self._call(round_, schema, schema_name, purpose)
                data = _parse(text, round_.finish_reason, schema, purpose)
            except LLMOutputError as err:
                total += round_.usage
                self._log(purpose, key, round_, "output_error", err)
                if round_.index >= repair_rounds:
                    raise
                repaired = _repair_messages(round_.conversation, err, schema_name)
                round_ = _Round(round_.index + 1, repaired, self._clock())
                continue
            except LLMError as err:
                self._log(purpose, key, round_, _outcome(err), err)
                raise
            total += round_.usage
            entry = CacheEntry(key=key, model=self._model, purpose=purpose, text=text, data=data,
                               usage=total, response_format_used=round_.response_format or "")
            self.cache.put(entry)
            self._log(purpose, key, round_, "ok")
            # Hand back what a later cache hit will hand back, down to the JSON round trip.
            return _result(CacheEntry.from_json(entry.to_json()), cached=False)

    def list_models(self) -> list[str]:
        """Model ids the server offers (`GET /models`), for diagnostics."""
        client = self._require_openai()
        try:
            return sorted(model.id for model in client.models.list())
        except openai.APIError as err:
            raise LLMRequestError(f"GET {self.config.base_url}/models failed: {err}") from err

    def _require_openai(self) -> openai.OpenAI:
        if self._openai is None:
            raise LLMConfigError(f"no endpoint configured ({ENV_BASE_URL} is unset)")
        return self._openai

    def _call(self, round_: _Round, schema: Mapping[str, Any], schema_name: str,
              purpose: str) -> str:
        """Send one round, retrying transient failures and stepping down format kinds (paste
        mode: hand it to the responder, the answer format spelled out)."""
        if self._responder is not None:
            self._manual_requests += 1
            round_.attempts += 1
            round_.response_format = "manual"
            return self._responder(ManualRequest(
                self._manual_requests, purpose,
                _with_format_instructions(round_.conversation, schema, schema_name), schema,
                schema_name))
        client = self._require_openai()
        retries = 0
        while True:
            kind = self.response_format
            round_.attempts += 1
            round_.response_format = kind
            try:
                completion = client.chat.completions.create(
                    **self._request(round_.conversation, schema, schema_name, kind))
            except (openai.BadRequestError, openai.UnprocessableEntityError) as err:
                if _rejects_response_format(err) and self._format_index + 1 < len(FORMAT_KINDS):
                    self._format_index += 1
                    logger.warning("%s rejected response_format %s (%s); using %s from now on",
                                   self.config.base_url, kind, err.message, self.response_format)
                    continue
                raise LLMRequestError(self._describe(err, purpose), status=err.status_code) from err
            except (openai.AuthenticationError, openai.PermissionDeniedError) as err:
                raise LLMAuthError(self._auth_message(err), status=err.status_code) from err
            except openai.NotFoundError as err:
                raise LLMNotFoundError(self._not_found_message(err), status=404) from err
            except (openai.APIStatusError, openai.APIConnectionError) as err:
                if not _is_transient(err):
                    status = getattr(err, "status_code", None)
                    quota = getattr(err, "code", None) == "insufficient_quota"
                    hint = ("; the account's quota is exhausted, so retrying cannot help: "
                            "check its plan and billing") if quota else ""
                    message = self._describe(err, purpose) + hint
                    raise LLMRequestError(message, status=status) from err
                if retries >= self.config.max_retries:
                    raise LLMUnavailableError(
                        f"{self._describe(err, purpose)}; gave up after {round_.attempts} attempts "
                        f"(max_retries={self.config.max_retries}). The server may be overloaded "
                        "or down: try later, or raise max_retries / timeout_s",
                        attempts=round_.attempts,
                    ) from err
                headers = err.response.headers if isinstance(err, openai.APIStatusError) else {}
                requested = retry_after_s(headers)
                delay = requested if requested is not None else backoff_delay(retries, self._rng)
                logger.warning("%s; retry %d/%d in %.2f s", self._describe(err, purpose),
                               retries + 1, self.config.max_retries, delay)
                self._sleep(delay)
                retries += 1
                continue
            except openai.APIError as err:
                raise LLMRequestError(self._describe(err, purpose)) from err
            return _unpack(completion, round_, purpose, self.config.max_reply_chars)

    def _request(self, conversation: list[dict[str, str]], schema: Mapping[str, Any],
                 schema_name: str, kind: str) -> dict[str, Any]:
        request: dict[str, Any] = {
            "model": self._model,
            "messages": conversation if kind == "json_schema"
            else _with_format_instructions(conversation, schema, schema_name),
            "temperature": self.config.temperature,
        }
        if self.config.seed is not None:
            request["seed"] = self.config.seed
        if kind == "json_schema":
            request["response_format"] = {"type": "json_schema", "json_schema": {
                "name": schema_name, "schema": dict(schema), "strict": False}}
        elif kind == "json_object":
            request["response_format"] = {"type": "json_object"}
        return request

    def _describe(self, err: openai.APIError, purpose: str) -> str:
        status = getattr(err, "status_code", None)
        what = f"HTTP {status}" if status is not None else type(err).__name__
        where = f"{self.config.base_url} ({self._model})"
        return f"LLM call {purpose!r} to {where}: {what}: {err.message}"

    def _auth_message(self, err: openai.APIStatusError) -> str:
        if err.status_code == 403:
            problem = f"the API key is not allowed to use model {self._model!r}"
        elif self.config.api_key:
            problem = "the API key was rejected"
        else:
            problem = "no API key is set"
        return (f"HTTP {err.status_code} from {self.config.base_url}: {problem} ({err.message}). "
                f"Set {ENV_API_KEY} (or LLMConfig(api_key=...)) to a key valid for this server.")

    def _not_found_message(self, err: openai.APIStatusError) -> str:
        base = (f"HTTP 404 from {self.config.base_url} for model {self._model!r} ({err.message}).")
        try:
            available = self.list_models()
        except LLMRequestError:
            return (f"{base} GET /models fails too, so the base URL is probably wrong: check "
                    f"{ENV_BASE_URL}={self.config.base_url!r} (it usually ends in /v1).")
        if self._model not in available:
            return (f"{base} The server does not offer this model; check {ENV_MODEL}. "
                    f"Models it offers: {', '.join(available) or '(none)'}.")
        return (f"{base} The server lists this model, so check that {ENV_BASE_URL} points at its "
                "OpenAI-compatible API root.")

    def _log(self, purpose: str, key: str, round_: _Round, outcome: Outcome,
             error: LLMError | None = None) -> None:
        if self._call_log is None:
            return
        live = outcome not in ("cache_hit", "cache_miss")
        usage = round_.usage
        self._call_log.append(CallRecord(
            timestamp=datetime.now(timezone.utc).isoformat(timespec="milliseconds"),
            purpose=purpose,
            model=self._model,
            cache_key=key,
            prompt_hash=sha256_hex(round_.conversation),
            round=round_.index,
            latency_s=round(self._clock() - round_.started, 6),
            prompt_tokens=usage.prompt_tokens,
            completion_tokens=usage.completion_tokens,
            cost_usd=estimate_cost_usd(self._model, usage.prompt_tokens, usage.completion_tokens,
                                       self._prices) if live else 0.0,
            cache_hit=outcome == "cache_hit",
            attempts=round_.attempts,
            response_format=round_.response_format,
            outcome=outcome,
            error=None if error is None else str(error).splitlines()[0],
        ))


def _normalise(messages: Sequence[Message]) -> list[dict[str, str]]:
    conversation = []
    for index, message in enumerate(messages):
        if not isinstance(message.get("role"), str) or not isinstance(message.get("content"), str):
            raise ValueError(
                f"messages[{index}] needs string 'role' and 'content', got {message!r}")
        conversation.append(dict(message))
    if not conversation:
        raise ValueError("messages is empty")
    return conversation


def _with_format_instructions(conversation: list[dict[str, str]], schema: Mapping[str, Any],
                              schema_name: str) -> list[dict[str, str]]:
    """The schema spelled out in the system prompt, for servers that cannot enforce it."""
    instructions = (f"Answer with exactly one JSON object and nothing else. It must conform to "
                    f"this JSON Schema ({schema_name}):\n{json.dumps(schema, indent=2)}")
    if conversation[0]["role"] == "system":
        first = {**conversation[0], "content": f"{conversation[0]['content']}\n\n{instructions}"}
        return [first, *conversation[1:]]
    return [{"role": "system", "content": instructions}, *conversation]


def _unpack(completion: Any, round_: _Round, purpose: str, max_chars: int) -> str:
    if not hasattr(completion, "choices"):  # the body was not a chat completion (HTML, text)
        shown = str(completion)[:120].replace("\n", " ")
        raise LLMRequestError(f"{purpose}: the server's answer is not an OpenAI chat "
                              f"completion (it began {shown!r}); check the base URL (it must "
                              "end at the API root, e.g. .../v1)")
    if completion.usage is not None:
        round_.usage = Usage(completion.usage.prompt_tokens or 0,
                            completion.usage.completion_tokens or 0)
    if not completion.choices:
        raise LLMOutputError("the server returned no choices", raw_text="", purpose=purpose)
    choice = completion.choices[0]
    round_.finish_reason = choice.finish_reason
    content = choice.message.content
    if content is None:
        refusal = getattr(choice.message, "refusal", None)
        reason = f"the model refused: {refusal}" if refusal else "the reply has no content"
        raise LLMOutputError(reason, raw_text="", purpose=purpose)
    if len(content) > max_chars:
        raise LLMOutputError(f"the reply is {len(content):,} characters, more than "
                             f"max_reply_chars={max_chars:,} (LEACL_LLM_MAX_REPLY_CHARS); it was "
                             "not parsed", raw_text="", purpose=purpose)
    return content


def _parse(text: str, finish_reason: str | None, schema: Mapping[str, Any],
           purpose: str) -> dict[str, Any]:
    try:
        data = extract_json_object(text)
    except JSONExtractionError as err:
        reason = str(err)
        if finish_reason == "length":
            reason += "; the reply was cut off at the token limit (finish_reason=length)"
        raise LLMOutputError(reason, raw_text=text, purpose=purpose) from err
    problems = validate(data, schema)
    if problems:
        raise LLMOutputError("the JSON does not match the schema: " + "; ".join(problems),
                             raw_text=text, purpose=purpose)
    return data


def with_feedback(messages: Sequence[Message], reply_text: str,
                  feedback: str) -> list[dict[str, str]]:
    """The conversation continued with the model's reply and our critique of it.

    This is the reflection step: pass the result to `complete_json` again to get a revised
    answer. `reply_text` is `LLMResult.text` (or `LLMOutputError.raw_text`); `feedback` is, for
    example, the spec validator's formatted diagnostics.
    """
    return [*_normalise(messages), {"role": "assistant", "content": reply_text},
            {"role": "user", "content": feedback}]


def _repair_messages(conversation: list[dict[str, str]], err: LLMOutputError,
                     schema_name: str) -> list[dict[str, str]]:
    return with_feedback(conversation, err.raw_text, (
        f"Your previous reply could not be used: {err.reason}. Reply again with only one JSON "
        f"object that conforms to the {schema_name} schema, with these problems fixed."))


def _rejects_response_format(err: openai.APIStatusError) -> bool:
    """Whether a 400/422 is the server refusing structured output rather than something else."""
    message = err.message
    if _FORMAT_REJECTION.search(message):
        return True
    return bool(_UNSUPPORTED.search(message)) and not _OTHER_PARAMETER.search(message)


def _is_transient(err: openai.APIStatusError | openai.APIConnectionError) -> bool:
    """Timeouts, connection failures, 408/409/429 and 5xx may pass; an exhausted quota will not."""
    if isinstance(err, openai.APIConnectionError):
        return True
    if err.code == "insufficient_quota":
        return False
    return err.status_code in (408, 409, 429) or err.status_code >= 500


def _outcome(err: LLMError) -> Outcome:
    if isinstance(err, LLMAuthError):
        return "auth_error"
    if isinstance(err, LLMNotFoundError):
        return "not_found"
    if isinstance(err, LLMUnavailableError):
        return "unavailable"
    return "request_error"


def _result(entry: CacheEntry, *, cached: bool) -> LLMResult:
    return LLMResult(data=entry.data, text=entry.text, cached=cached, usage=entry.usage,
                     model=entry.model, cache_key=entry.key)
