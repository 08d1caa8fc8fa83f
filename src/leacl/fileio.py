"""Files in and out: atomic writes and bounded YAML reads.

Every artefact leacl writes (plans, checkpoints, caches, configs) goes through
:func:`atomic_write_bytes`, so a run killed at any instant leaves only complete files behind; a
written file gets the mode a plain ``open()`` would give it (the user's umask, or the mode of
the file it replaces), and a symlink stays a symlink (its target is replaced). Every YAML file
leacl reads (plans, run configs) goes through :func:`read_yaml`: bounded in size and in what
its aliases expand to.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import yaml

MAX_YAML_BYTES = 1 << 20
"""Largest plan or config file read (1 MiB; real ones are a few KB)."""


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write `data` to `path` via a temporary file in the same folder, fsync, then rename."""
    target = Path(os.path.realpath(path))
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        os.fchmod(fd, _mode_for(target))
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp_name, target)
    except BaseException:
        Path(tmp_name).unlink(missing_ok=True)
        raise
    return target


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """UTF-8 text version of :func:`atomic_write_bytes`."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def _mode_for(target: Path) -> int:
    """The replaced file's permission bits, else what the umask leaves of 0o666."""
    try:
        return target.stat().st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


MAX_YAML_VALUES = 100_000
"""Most values a YAML file may stand for once its aliases (``*name``) are expanded: a real plan
has a few hundred; an alias bomb of 2 KB stands for billions."""


def _expanded_size(node: yaml.Node, memo: dict[int, int]) -> int:
    """Values ``node`` stands for with every alias expanded (aliases share their node)."""
    known = memo.get(id(node))
    if known is not None:
        return known
    memo[id(node)] = 1  # a recursive alias counts once rather than looping
    if isinstance(node, yaml.SequenceNode):
        size = 1 + sum(_expanded_size(child, memo) for child in node.value)
    elif isinstance(node, yaml.MappingNode):
        size = 1 + sum(_expanded_size(k, memo) + _expanded_size(v, memo) for k, v in node.value)
    else:
        size = 1
    memo[id(node)] = min(size, MAX_YAML_VALUES + 1)
    return memo[id(node)]


def read_yaml(path: str | os.PathLike[str], *, max_bytes: int = MAX_YAML_BYTES) -> Any:
    """The YAML document in ``path`` (a UTF-8 byte-order mark is accepted), or a ValueError
    naming the file and the problem: larger than ``max_bytes``, not UTF-8, aliases that expand
    to more than ``MAX_YAML_VALUES`` values, or a syntax error (with its line and column)."""
    source = Path(path)
    with open(source, "rb") as handle:
        data = handle.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise ValueError(f"{source}: larger than {max_bytes:,} bytes; a plan or config is a few "
                         "KB, is this the right file?")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{source}: not UTF-8 text (byte {exc.start})") from None
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        if _expanded_size(node, {}) > MAX_YAML_VALUES:
            raise ValueError(f"{source}: its aliases (*name) expand to more than "
                             f"{MAX_YAML_VALUES:,} values; write the values out")
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        raise ValueError(f"{source}: {exc}") from None
    finally:
        loader.dispose()
