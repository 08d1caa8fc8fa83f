"""The end-to-end job behind ``leacl run``: goal → LIBERO scene → plan → trained policy →
chained evaluation.

Each step is a function the CLI commands share (``leacl plan`` finds its scene with
:func:`find_scene`, ``leacl run`` calls :func:`run_goal`). Failures a user can fix raise
:class:`PipelineError` with one line saying what to change.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

Author = Literal["auto", "team", "llm", "offline"]
AUTHORS: tuple[str, ...] = ("auto", "team", "llm", "offline")


class PipelineError(ValueError):
    """A user-fixable problem with a goal, a plan source or a setting."""


@dataclass
class RunReport:
    """What ``run_goal`` did and where it wrote it."""

    scene: str
    plan_path: Path
    author: str
    run_dir: Path
    training: Any  # leacl.train.trainer.RunResult
    evaluation: Any  # leacl.train.evaluate.EvalResult


@dataclass(frozen=True)
class SceneMatch:
    """The LIBERO task a goal names, and the other tasks with the very same language."""

    key: str
    language: str
    also: tuple[str, ...] = ()

    def note(self) -> str | None:
        """What to tell the user when the goal was ambiguous (None when it was not)."""
        if not self.also:
            return None
        return (f"{len(self.also) + 1} LIBERO tasks have this language; using {self.key} "
                f"(standard suites first). Others: {', '.join(self.also)}; give a task key "
                "instead of the goal to choose one")


def find_scene(goal: str) -> SceneMatch:
    """The LIBERO task ``goal`` names: a task key (``suite/file.bddl``) as it is, else the
    exact language match (standard suites first; the others are listed), else a convincing
    fuzzy one. No match: a PipelineError with the closest tasks as suggestions."""
    from leacl.spec.catalogue import catalogue

    cat = catalogue()
    entry = cat.resolve(goal) if goal.endswith(".bddl") or "/" in goal else None
    if entry is not None:
        return SceneMatch(entry.key, entry.language)
    found = cat.search(goal, limit=5)
    exact = [m for m in found if m.exact]
    if exact:
        return SceneMatch(exact[0].entry.key, exact[0].entry.language,
                          tuple(m.entry.key for m in exact[1:]))
    match = cat.lookup(goal)
    if match is not None:
        return SceneMatch(match.entry.key, match.entry.language)
    languages = list(dict.fromkeys(m.entry.language for m in found))[:3]
    close = "; ".join(f'"{language}"' for language in languages)
    hint = f"; closest: {close}" if close else ""
    raise PipelineError(f"no LIBERO task matches {goal!r}{hint} (`leacl tasks --search` lists "
                        "more)")


def choose_plan(goal: str, scene: str, out: Path, author: str) -> tuple[Path, str]:
    """The plan file for ``scene`` and who wrote it: the team's built-in plan (``team``), an LLM
    author's (``llm``), the offline author's (``offline``, checked in the simulator), both
    written to ``out/authored_plan.yaml``; or ``auto``: the team's plan when one ships, else
    the LLM's when an endpoint is configured, else the offline author's."""
    from leacl.author.llm import LLMConfig
    from leacl.plan import builtin_plan_for

    if author not in AUTHORS:
        raise PipelineError(f"author must be one of {', '.join(AUTHORS)}, got {author!r}")
    configured = LLMConfig.from_env().is_configured
    builtin = builtin_plan_for(scene)
    if author == "auto":
        author = "team" if builtin is not None else "llm" if configured else "offline"
    if author == "team":
        if builtin is None:
            raise PipelineError(
                f"no team-written plan for {scene}; use --author offline, configure an LLM "
                "endpoint (LEACL_LLM_BASE_URL, LEACL_LLM_MODEL; see docs/llm.md), or write a "
                "plan and use `leacl train PLAN`")
        return builtin, "team"
    from leacl.plan import save_plan

    if author == "offline":
        plan = offline_plan(goal, scene)
        out.mkdir(parents=True, exist_ok=True)
        return save_plan(plan, out / "authored_plan.yaml"), "offline"
    if not configured:
        raise PipelineError("the llm author needs LEACL_LLM_BASE_URL and LEACL_LLM_MODEL "
                            "(see docs/llm.md); --author offline needs neither")
    from leacl.author.llm import LLMClient
    from leacl.author.llm_author import author_plan

    out.mkdir(parents=True, exist_ok=True)
    with LLMClient(LLMConfig.from_env(), call_log=out / "llm_calls.jsonl") as client:
        plan = author_plan(goal, scene, client, transcript_path=out / "plan.transcript.md")
    return save_plan(plan, out / "authored_plan.yaml"), "llm"


def offline_plan(goal: str, scene: str, *, sim_check: bool = True) -> Any:
    """The offline author's plan (``leacl.plan.Plan``) for ``scene``, checked in the simulator
    unless ``sim_check`` is off; a PipelineError with every finding when it fails."""
    from leacl.author.offline import OfflineAuthorError, author_offline

    try:
        if not sim_check:
            return author_offline(goal, scene)
        from leacl.sim.plan_check import PlanChecker

        with PlanChecker(scene) as checker:
            return author_offline(goal, scene, check=checker.check_subtask)
    except OfflineAuthorError as err:
        raise PipelineError("; ".join([str(err), *err.findings])) from None


def run_goal(goal: str, *, out: Path, episodes: int, author: str = "auto",
             overrides: dict[str, Any] | None = None, console: Any = None,
             on_plan: Any = None, scene: str | None = None) -> RunReport:
    """Find the scene for ``goal`` (unless ``scene`` gives its key), take its plan, train
    (``TrainConfig`` defaults, then ``overrides``) into ``out`` and evaluate ``episodes``
    chained episodes. ``on_plan(scene, plan_path, author)`` is called once the plan is known,
    before training starts."""
    from leacl.train.config import TrainConfig
    from leacl.train.evaluate import evaluate_run
    from leacl.train.trainer import train

    if episodes < 1:
        raise PipelineError(f"episodes must be >= 1, got {episodes}")
    scene = scene or find_scene(goal).key
    plan_path, used = choose_plan(goal, scene, out, author)
    if on_plan is not None:
        on_plan(scene, plan_path, used)
    config = TrainConfig.from_overrides(plan=str(plan_path), out=str(out), **(overrides or {}))
    training = train(config, console=console)
    evaluation = evaluate_run(out, episodes, seed=config.seed)
    return RunReport(scene, plan_path, used, out, training, evaluation)
