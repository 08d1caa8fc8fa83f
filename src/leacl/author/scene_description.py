"""The target scene as Markdown for the authoring prompts, built from the parsed `Problem`.

The paper's constraint that all subtasks share the scene's objects, fixtures and regions only
holds if the model sees exactly those names; so the prompts get this description, generated
from the BDDL file, never a hand-written one. Every name listed here is one the task-language
validator accepts in a spec for this scene (`validate.SceneNames`), with its LIBERO spelling.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from leacl.spec.catalogue import catalogue
from leacl.spec.model import Problem
from leacl.spec.printer import format_formula
from leacl.spec.reader import load
from leacl.spec.validate import SceneNames
from leacl.spec.vocabulary import ARTICULATIONS, EFFECTOR_NAMES, virtual_sites_for


def load_scene(ref: str | Path) -> tuple[str, Problem]:
    """The plan's ``target.bddl`` for ``ref`` (its catalogue key when it has one, else the
    file's absolute path) and the parsed scene; FileNotFoundError with a hint otherwise."""
    entry = catalogue().resolve(str(ref))
    path = entry.path if entry is not None else Path(ref)
    if not path.is_file():
        raise FileNotFoundError(f"no LIBERO task or BDDL file {str(ref)!r}; "
                                "see `leacl tasks --search`")
    return (entry.key if entry is not None else str(path.resolve())), load(path).unwrap()


def describe_scene(problem: Problem) -> str:
    """Objects, fixtures, articulated joints, regions, named sites, start state and target goal.

    Sections are always present (with "none" when empty) so a model never has to guess whether
    a kind of name was left out.
    """
    names = SceneNames.of(problem)
    parts = [
        "#### Movable objects (`:objects`)",
        _bullets(f"`{name}` ({category})" for name, category in names.objects.items()),
        "#### Fixtures (`:fixtures`)",
        _bullets(_fixture_line(name, category) for name, category in names.fixtures.items()),
        "#### Articulated fixtures and their joints",
        _bullets(_articulation_lines(problem, names)),
        "#### Regions (`<target>_<region>`, usable wherever a region or place is expected)",
        _bullets(f"`{full}` (on `{target}`)" for full, target in names.regions.items()),
        "#### Named sites (handles, knobs; usable as places, e.g. for Reach and Grasp)",
        _bullets(_site_lines(names)),
        "#### End effector",
        f"`{EFFECTOR_NAMES[0]}` (optional first argument of Reach)",
        "#### Initial state (`:init`, holds at every reset before subtask-specific init)",
        _bullets(f"`{format_formula(lit)}`" for lit in problem.init),
        "#### Target task",
        f"Language: {problem.language or '(none)'}",
        "Success condition of the BDDL file: "
        + (f"`{format_formula(problem.goal)}`" if problem.goal is not None else "(none)"),
    ]
    return "\n\n".join(parts)


def _bullets(lines: Iterable[str]) -> str:
    items = [f"- {line}" for line in lines]
    return "\n".join(items) if items else "- none"


def _fixture_line(name: str, category: str) -> str:
    art = ARTICULATIONS.get(category)
    if art is None:
        return f"`{name}` ({category})"
    return f"`{name}` ({category}, articulated: {' / '.join(art.predicates)})"


def _articulation_lines(problem: Problem, names: SceneNames) -> list[str]:
    lines = []
    for name, category in names.fixtures.items():
        art = ARTICULATIONS.get(category)
        if art is None:
            continue
        regions = [r.full_name for r in problem.regions if r.target == name]
        active, rest = art.predicates
        where = (f"; its regions, where {active}/{rest} judge only the joint of the part that "
                 f"carries the region: {', '.join(f'`{r}`' for r in regions)}" if regions else "")
        lines.append(
            f"`{name}` ({category}): ({active} {name} [f]) and ({rest} {name} [f]); joint "
            f"{'open' if art.mode == 'open_close' else 'on'} range "
            f"[{art.active_range[0]:g}, {art.active_range[1]:g}], "
            f"{'closed' if art.mode == 'open_close' else 'off'} range "
            f"[{art.rest_range[0]:g}, {art.rest_range[1]:g}]{where}")
    return lines


def _site_lines(names: SceneNames) -> list[str]:
    lines = []
    for owner, category in (*names.fixtures.items(), *names.objects.items()):
        for site in virtual_sites_for(category):
            lines.append(f"`{owner}_{site.name}` ({site.name.replace('_', ' ')} of `{owner}`)")
    return lines
