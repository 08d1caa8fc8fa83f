"""One result line of a benchmark script: printed, and appended with its exact command."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path


def report(line: str, out: Path | None, script: str) -> None:
    """Print ``line``; with ``out``, append it to that file followed by the command that ran
    ``script`` (``benchmarks/<name>.py``) with this process's arguments."""
    print(line)
    if out is not None:
        command = shlex.join(["python3", script, *sys.argv[1:]])  # quoted: copy-pastable
        with out.open("a", encoding="utf-8") as stream:
            stream.write(f"{line} — `{command}`\n")
