"""The reflection loop: ask, check the answer, quote the findings back verbatim, ask again.

Every authoring stage (task planner, spec writer, meta-task generator) goes through
`Reflector.ask`. Its check is ordinary code (the task-language validator, an optional simulator
hook, the plan loader), never anything the model wrote. Each round (prompt, reply, findings) is
recorded in a `Transcript`, so a failed or surprising plan can be read back step by step.

Two kinds of repair are distinguished: an answer that is not schema-valid JSON is re-asked by the
LLM client itself (`repair_rounds`), so that the final valid answer is cached under the original
request and a replayed run needs no server; an answer that is valid JSON but fails a check is a
reflection round here, recorded in the transcript.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from leacl.author.llm import LLMClient, LLMOutputError, with_feedback
from leacl.author.prompts import Prompt
from leacl.fileio import atomic_write_text

Check = Callable[[dict[str, Any]], list[str]]
"""Findings about an answer, one line each (diagnostics formatted verbatim); [] accepts it."""


class AuthoringError(RuntimeError):
    """A stage's answer was still unusable after every allowed round.

    `subject` names what failed (`decomposition`, or `subtask 2 'grasp_bowl'`), `problems` are
    the last round's findings verbatim, and `rounds` how many reflection rounds were spent.
    """

    def __init__(self, stage: str, subject: str, problems: Sequence[str], rounds: int,
                 reason: str = "") -> None:
        self.stage = stage
        self.subject = subject
        self.problems = list(problems)
        self.rounds = rounds
        head = reason or (f"the {stage} answer for {subject} still fails its checks after "
                          f"{rounds} reflection round(s)")
        super().__init__(f"{head}; last diagnostics:\n"
                         + "\n".join(f"  {p}" for p in self.problems))


@dataclass(frozen=True)
class Round:
    """One model call of the authoring run and what the checks said about its answer."""

    stage: str
    subject: str
    index: int
    """0 for the first ask, 1.. for reflection rounds."""
    sent: tuple[Mapping[str, str], ...]
    """The messages this round added: the whole prompt for round 0, else reply + critique."""
    reply: str
    cached: bool
    problems: tuple[str, ...]


@dataclass
class Transcript:
    """Every round of an authoring run, in order, renderable as Markdown."""

    title: str
    header: dict[str, str] = field(default_factory=dict)
    rounds: list[Round] = field(default_factory=list)

    def reflection_rounds(self, stage: str | None = None) -> int:
        """Rounds beyond the first ask, over all subjects (of one stage if given)."""
        return sum(1 for r in self.rounds if r.index > 0 and stage in (None, r.stage))

    def to_markdown(self) -> str:
        """Every round with its messages, reply and findings.

        A message identical to one shown earlier (the spec writer's system prompt is the same
        for every subtask) is written as a reference to its first occurrence, which loses
        nothing and keeps transcripts readable.
        """
        lines = [f"# {self.title}", ""]
        lines += [f"- {key}: {value}" for key, value in self.header.items()]
        first_seen: dict[tuple[str, str], str] = {}
        for r in self.rounds:
            verdict = ("accepted" if not r.problems
                       else f"{len(r.problems)} problem(s)")
            heading = f"{r.stage}: {r.subject}, round {r.index}"
            lines += ["", f"## {heading} — {verdict}"
                      + (" (cached answer)" if r.cached else ""), ""]
            for message in r.sent:
                key = (message["role"], message["content"])
                lines += [f"### {message['role']}", ""]
                if key in first_seen:
                    lines += [f"(identical to the {message['role']} message of "
                              f"\"{first_seen[key]}\")", ""]
                    continue
                first_seen[key] = heading
                lines += [_fence(message["content"]), ""]
            lines += ["### reply", "", _fence(r.reply)]
            if r.problems:
                lines += ["", "### diagnostics", ""] + [f"- {p}" for p in r.problems]
        return "\n".join(lines) + "\n"

    def write(self, path: str | Path) -> Path:
        return atomic_write_text(path, self.to_markdown())


def _fence(text: str) -> str:
    """A code fence longer than any backtick run inside `text` (prompts contain fences)."""
    longest = max((len(run) for run in re.findall(r"`+", text)), default=0)
    ticks = "`" * max(3, longest + 1)
    return f"{ticks}text\n{text}\n{ticks}"


class Reflector:
    """Runs checked, reflected calls for one authoring run and records them in `transcript`.

    :param prompt: the critique template (`prompts/reflection.v<N>.md`).
    :param rounds: reflection rounds allowed per answer after the first ask (so up to
        `rounds + 1` calls); the same number of JSON repair re-asks is allowed per call.
    """

    def __init__(self, client: LLMClient, transcript: Transcript, *, prompt: Prompt,
                 rounds: int = 3) -> None:
        if rounds < 0:
            raise ValueError(f"rounds must be >= 0, got {rounds}")
        self.client = client
        self.transcript = transcript
        self.rounds = rounds
        self.prompt = prompt

    def ask(self, messages: Sequence[Mapping[str, str]], schema: Mapping[str, Any],
            schema_name: str, check: Check, *, stage: str, subject: str,
            what: str) -> dict[str, Any]:
        """The first answer that passes `check`, or `AuthoringError` after `rounds` rounds.

        `what` names the answer in the critique ("specification of subtask 2 (grasp_bowl)").
        """
        conversation = [dict(m) for m in messages]
        sent: list[dict[str, str]] = list(conversation)
        index = 0
        while True:
            purpose = f"author:{stage}:{subject}:r{index}"
            try:
                result = self.client.complete_json(conversation, schema, schema_name,
                                                   purpose=purpose, repair_rounds=self.rounds)
            except LLMOutputError as err:
                self.transcript.rounds.append(Round(stage, subject, index, tuple(sent),
                                                    err.raw_text, False, (err.reason,)))
                raise AuthoringError(
                    stage, subject, [err.reason], index,
                    reason=f"the model's {stage} answer for {subject} was not usable JSON "
                           f"after {self.rounds} repair re-ask(s)") from err
            problems = check(result.data)
            self.transcript.rounds.append(Round(stage, subject, index, tuple(sent),
                                                result.text, result.cached, tuple(problems)))
            if not problems:
                return result.data
            if index == self.rounds:
                raise AuthoringError(stage, subject, problems, index)
            critique = self.prompt.render(what=what, count=len(problems),
                                          problems="\n".join(f"- {p}" for p in problems),
                                          schema_name=schema_name)[0]["content"]
            conversation = with_feedback(conversation, result.text, critique)
            sent = conversation[-2:]
            index += 1
