"""Validity rate and reflection rounds of LLM curriculum authoring on LIBERO goals.

For the five LEACL benchmark tasks and ten other LIBERO tasks, runs `author_plan` against the
endpoint configured in the environment (docs/llm.md) and prints one row per task: whether a
valid plan came out, its subtask count, and the reflection rounds each stage needed. Plans,
transcripts and the call log go to `--out` so every number can be traced to the model's words.

    export LEACL_LLM_BASE_URL=https://api.openai.com/v1 LEACL_LLM_MODEL=gpt-4o-mini
    export OPENAI_API_KEY=sk-...
    python3 benchmarks/llm_authoring.py --rounds 3

Answers are cached (LEACL_LLM_CACHE); `LEACL_LLM_CACHE_MODE=replay` reproduces a recorded run
without a server, `refresh` re-asks the model.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from leacl.author.llm import LLMClient, LLMConfig, LLMError
from leacl.author.llm.config import ENV_BASE_URL, ENV_MODEL
from leacl.author.llm_author import AuthoringError, Transcript, author_plan
from leacl.plan import save_plan
from leacl.spec.catalogue import catalogue

BENCHMARK_TASKS = (
    "libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl",
    "libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl",
    "libero_90/LIVING_ROOM_SCENE1_pick_up_the_ketchup_and_put_it_in_the_basket.bddl",
    "libero_10/KITCHEN_SCENE3_turn_on_the_stove_and_put_the_moka_pot_on_it.bddl",
    "libero_10/KITCHEN_SCENE6_put_the_yellow_and_white_mug_in_the_microwave_and_close_it.bddl",
)
"""The paper's five evaluation tasks (as in tests/spec/test_catalogue.py)."""

OTHER_TASKS = (
    "libero_goal/open_the_middle_drawer_of_the_cabinet.bddl",
    "libero_goal/open_the_top_drawer_and_put_the_bowl_inside.bddl",
    "libero_goal/put_the_bowl_on_the_stove.bddl",
    "libero_goal/put_the_wine_bottle_on_the_rack.bddl",
    "libero_goal/turn_on_the_stove.bddl",
    "libero_10/KITCHEN_SCENE4_put_the_black_bowl_in_the_bottom_drawer_of_the_cabinet_and_close_it"
    ".bddl",
    "libero_10/KITCHEN_SCENE8_put_both_moka_pots_on_the_stove.bddl",
    "libero_10/LIVING_ROOM_SCENE2_put_both_the_alphabet_soup_and_the_tomato_sauce_in_the_basket"
    ".bddl",
    "libero_10/LIVING_ROOM_SCENE6_put_the_white_mug_on_the_plate_and_put_the_chocolate_pudding_to"
    "_the_right_of_the_plate.bddl",
    "libero_10/STUDY_SCENE1_pick_up_the_book_and_place_it_in_the_back_compartment_of_the_caddy"
    ".bddl",
)
"""Ten more LIBERO tasks: other scenes, articulations and multi-object goals."""

STAGES = ("planner", "spec", "metatask")


@dataclass(frozen=True)
class Row:
    key: str
    goal: str
    valid: bool
    subtasks: int
    rounds: dict[str, int]
    """Reflection rounds spent per stage (0 = every answer passed at the first ask)."""
    first_try_specs: tuple[int, int]
    """(specs accepted at the first ask, specs asked for)."""
    seconds: float
    failure: str


def run_task(key: str, client: LLMClient, rounds: int, out: Path) -> Row:
    entry = catalogue().resolve(key)
    if entry is None:
        raise SystemExit(f"{key} is not in the installed LIBERO catalogue")
    stem = out / entry.path.stem
    transcript = Transcript(title="")
    start = time.perf_counter()
    failure, subtasks = "", 0
    try:
        plan = author_plan(entry.language, key, client, rounds=rounds, transcript=transcript,
                           transcript_path=stem.with_suffix(".transcript.md"))
        save_plan(plan, stem.with_suffix(".yaml"))
        subtasks = len(plan.subtasks)
    except AuthoringError as err:
        failure = f"{err.stage}: {err.subject}"
    specs = [r for r in transcript.rounds if r.stage == "spec"]
    first_try = sum(1 for r in specs if r.index == 0 and not r.problems)
    asked = sum(1 for r in specs if r.index == 0)
    return Row(key, entry.language, not failure, subtasks,
               {stage: transcript.reflection_rounds(stage) for stage in STAGES},
               (first_try, asked), time.perf_counter() - start, failure)


def print_table(rows: list[Row]) -> None:
    print("| task | valid | K | planner | spec | meta-task | specs ok first try | s | failed at |")
    print("|---|:-:|--:|--:|--:|--:|--:|--:|---|")
    for r in rows:
        ok, asked = r.first_try_specs
        print(f"| {r.goal} | {'yes' if r.valid else 'no'} | {r.subtasks or '-'} | "
              f"{r.rounds['planner']} | {r.rounds['spec']} | {r.rounds['metatask']} | "
              f"{ok}/{asked} | {r.seconds:.1f} | {r.failure or '-'} |")
    valid = sum(r.valid for r in rows)
    ok = sum(r.first_try_specs[0] for r in rows)
    asked = sum(r.first_try_specs[1] for r in rows)
    spent = sum(sum(r.rounds.values()) for r in rows)
    print(f"\nvalid plans: {valid}/{len(rows)} ({100 * valid / len(rows):.0f}%); specs valid at "
          f"the first ask: {ok}/{asked}; reflection rounds: {spent} in all, "
          f"{spent / len(rows):.2f} per task")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3, help="reflection rounds per answer")
    parser.add_argument("--tasks", choices=("all", "benchmark", "other"), default="all")
    parser.add_argument("--out", type=Path, default=None,
                        help="folder for plans, transcripts and the call log (default: "
                             "benchmarks/results/llm_authoring/<model>-<UTC time>)")
    args = parser.parse_args()

    config = LLMConfig.from_env()
    if not config.model or (config.cache_mode != "replay" and not config.is_configured):
        sys.exit(f"no LLM endpoint configured: set {ENV_BASE_URL} and {ENV_MODEL} (and "
                 "OPENAI_API_KEY if the server needs one), or LEACL_LLM_CACHE_MODE=replay with "
                 f"{ENV_MODEL} to replay a recorded cache; see docs/llm.md")
    keys = {"all": BENCHMARK_TASKS + OTHER_TASKS, "benchmark": BENCHMARK_TASKS,
            "other": OTHER_TASKS}[args.tasks]
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    safe_model = "".join(c if c.isalnum() or c in "-_." else "_" for c in config.model)
    out = args.out or Path(__file__).parent / "results" / "llm_authoring" / f"{safe_model}-{stamp}"
    out.mkdir(parents=True, exist_ok=True)
    print(f"model {config.model} at {config.base_url or '(replay)'}, cache {config.cache_dir} "
          f"({config.cache_mode}), {args.rounds} reflection rounds, python "
          f"{platform.python_version()}; outputs in {out}\n")
    rows = []
    with LLMClient(config, call_log=out / "llm_calls.jsonl") as client:
        for key in keys:
            try:
                rows.append(run_task(key, client, args.rounds, out))
            except LLMError as err:  # the endpoint, not the model's answer: stop, say why
                sys.exit(f"{key}: {err}")
    print_table(rows)


if __name__ == "__main__":
    main()
