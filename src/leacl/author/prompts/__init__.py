"""Versioned prompt templates (`<name>.v<N>.md`) and the one way to fill them.

A prompt file holds documentation first, then sections introduced by `<!-- role: system -->`,
`<!-- role: user -->` or `<!-- role: assistant -->`; each section becomes one chat message.
Placeholders are `{{name}}`. Filling is strict in both directions: a placeholder without a
value, or a value without a placeholder, is an error, so a prompt edit cannot silently drop an
input. Published prompts are never edited in place: a change is a new version file, because
cached answers and transcripts are tied to the exact text (docs/prompts.md).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from importlib.resources import files

_ROLE = re.compile(r"^<!-- role: (system|user|assistant) -->[ \t]*$", re.MULTILINE)
_PLACEHOLDER = re.compile(r"\{\{([a-z_]+)\}\}")


@dataclass(frozen=True)
class Prompt:
    """A parsed prompt file: its name, version and (role, template) sections in order."""

    name: str
    version: int
    sections: tuple[tuple[str, str], ...]

    @property
    def ref(self) -> str:
        """`name.vN`, as written in transcripts."""
        return f"{self.name}.v{self.version}"

    @property
    def placeholders(self) -> set[str]:
        return {m for _, text in self.sections for m in _PLACEHOLDER.findall(text)}

    def render(self, **values: object) -> list[dict[str, str]]:
        """The chat messages with every `{{placeholder}}` replaced by `str(value)`."""
        wanted = self.placeholders
        missing, unused = sorted(wanted - set(values)), sorted(set(values) - wanted)
        if missing or unused:
            raise KeyError(f"prompt {self.ref}: missing values {missing}, unused values {unused}")
        return [{"role": role, "content": _PLACEHOLDER.sub(lambda m: str(values[m.group(1)]),
                                                           text)}
                for role, text in self.sections]


def load_prompt(name: str, version: int = 1) -> Prompt:
    """The packaged prompt `name.v<version>.md`; FileNotFoundError lists the ones that exist."""
    resource = files(__name__) / f"{name}.v{version}.md"
    if not resource.is_file():
        known = sorted(p.name for p in files(__name__).iterdir() if p.name.endswith(".md"))
        raise FileNotFoundError(f"no prompt {name}.v{version}.md; packaged: {', '.join(known)}")
    return parse_prompt(name, version, resource.read_text(encoding="utf-8"))


def parse_prompt(name: str, version: int, text: str) -> Prompt:
    """Split a prompt file into role sections; the text before the first marker is dropped."""
    markers = list(_ROLE.finditer(text))
    if not markers:
        raise ValueError(f"prompt {name}.v{version} has no '<!-- role: ... -->' section")
    sections = []
    for i, marker in enumerate(markers):
        end = markers[i + 1].start() if i + 1 < len(markers) else len(text)
        sections.append((marker.group(1), text[marker.end():end].strip()))
    return Prompt(name, version, tuple(sections))
