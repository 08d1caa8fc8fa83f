"""Everything a training run uses, as one dataclass saved to the run's `config.yaml`."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, Literal

import yaml

from leacl.fileio import atomic_write_text, read_yaml
from leacl.sim.robot import ELBOW_MARGIN, WRIST_MARGIN, ArmStops

UNSAVED_SETTINGS: dict[str, Any] = {"wrist_margin": None, "elbow_margin": None}
"""What a run saved before these settings existed trained with: the yaw never cut, no move
kept from straightening the elbow."""

Method = Literal["leacl", "sparse", "no-acl", "league"]
METHODS: tuple[str, ...] = ("leacl", "sparse", "no-acl", "league")


@dataclass
class TrainConfig:
    """A run's settings. Defaults are the paper's PPO settings (lr 2e-4, 512 steps per update
    per env, 2x128 MLP actor and critic) and SB3's defaults otherwise."""

    plan: str
    """Plan file (YAML) or built-in plan key."""
    out: str
    """Run directory."""
    method: Method = "leacl"
    """leacl: plan subtasks with a teacher; no-acl: plan subtasks at target parameters;
    sparse: the target goal alone; league: the plan's subtasks at target parameters with
    LEAGUE's dense shaping rewards (`shaping_weight`)."""
    teacher: str = "ladder-adr"
    teacher_hp: dict[str, Any] = field(default_factory=dict)
    steps: int = 500_000
    """Total env steps over all subtasks."""
    seed: int = 0
    envs: int = 8
    """Envs stepped in lockstep; each PPO update sees ``n_steps * envs`` env steps."""
    envs_per_worker: int | None = None
    """Envs one worker process hosts and steps back to back (None: spread over the CPU cores,
    ceil(envs / cores)); rollouts are identical for any value."""
    learning_rate: float = 2e-4
    n_steps: int = 512
    batch_size: int = 64
    net_arch: list[int] = field(default_factory=lambda: [128, 128])
    log_std_init: float = 0.0
    """Initial log standard deviation of the policy's Gaussian actions (SB3's default 0: std 1
    on actions in [-1, 1]); one value for every action dimension and subtask."""
    success_threshold: float = 0.9
    """A subtask is done when held-out success at its target parameters reaches this."""
    eval_episodes: int = 20
    """Held-out episodes per completion check."""
    confirm_episodes: int = 40
    """Further held-out episodes when a check passes; the subtask is done only if all
    ``eval_episodes + confirm_episodes`` together reach `success_threshold` (0: no
    confirmation). Repeated 20-episode checks otherwise pass by luck (docs/training.md,
    "Subtask completion")."""
    chain_episodes: int = 50
    """Held-out chained episodes that must reach `success_threshold` before the last subtask
    may end training early (checked only once that subtask's own check passes; 50 so that a
    chain at 80 % passes by luck in < 5 % of checks)."""
    chain_recover_after: int = 0
    """Chained episodes (the trainer's chain check, `leacl evaluate`): steps a subtask's start
    condition must stay lost before the chain returns to the latest earlier subtask that can
    start again; 0: never return, the paper's chaining (docs/training.md, "Chained
    evaluation")."""
    eval_workers: int | None = None
    """Processes that run held-out episodes in parallel (None: one per CPU core)."""
    eval_every: int = 10_000
    """Env steps between completion checks of teachers that cannot say they are at the target."""
    shaping_weight: float = 1.0
    """league only: weight w of the dense term, reward = success + w·(1 − γ)·φ(s') per step
    (docs/training.md, "LEAGUE's dense rewards"); above 1, lingering near the goal can out-earn
    reaching it."""
    replay_fraction: float = 0.1
    """Share of resets that replay an earlier subtask at its target, against forgetting."""
    handoff_weight: float = 0.0
    """w: a replayed success of subtask k (once k+1 trains) earns w times the critic's value of
    its end state as a start of subtask k+1, clipped to [0, 1] (0: success reward only;
    docs/training.md, "Hand-off value")."""
    freeze_subtasks: bool = False
    """Keep a copy of the policy as it is when a subtask's stage ends and act with it for that
    subtask in chained episodes; the subtask is not replayed after (``replay_fraction`` and
    ``handoff_weight`` then do nothing; docs/training.md, "Frozen subtasks")."""
    revisit_stages: bool = False
    """With ``freeze_subtasks``: once the last subtask is mastered while the chain still falls
    short, train again, earliest first and with the steps left, each subtask whose stage ended
    by its budget or that the chain check passes too rarely, until it is held-out above
    ``success_threshold ** (1 / subtasks)``, then the last subtask until the chain check
    passes (docs/training.md, "Revisits")."""
    start_buffer: int = 2_000
    """End states kept per subtask to start the next subtask from."""
    start_half_life: float = 0.0
    """Age, in end states, at which a kept end state is drawn as a start half as often as the
    newest (0: all alike; docs/training.md, "Start states")."""
    wrist_margin: float | None = WRIST_MARGIN
    """``top-down`` control: closest (rad) the policy's yaw brings the wrist joint to an end of
    its range (0: up to its stop; null: the yaw is never cut and may push the wrist against its
    stop). A run directory whose ``config.yaml`` lacks the setting was trained so and loads as
    null (docs/simulator.md, "Control modes")."""
    elbow_margin: float | None = ELBOW_MARGIN
    """``top-down`` control: closest (rad) a move brings the elbow to straight, where the arm
    cannot pull the hand back in (null: no limit; a run directory lacking the setting loads as
    null; docs/simulator.md, "Control modes")."""
    checkpoint_every: int = 20_000
    """Env steps between checkpoints (a SIGKILL loses at most this much)."""
    device: str = "cpu"
    torch_threads: int = 1
    """Intra-op threads for torch: 1 is fastest for a 2x128 MLP and leaves cores to the envs."""

    def __post_init__(self) -> None:
        from leacl.teachers import available

        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        if self.teacher not in available():
            raise ValueError(f"unknown teacher {self.teacher!r}; available: "
                             f"{', '.join(sorted(available()))} (`leacl teachers list`)")
        if not isinstance(self.teacher_hp, dict):
            raise ValueError(f"teacher_hp must be a mapping, got {self.teacher_hp!r}")
        for name in ("steps", "envs", "n_steps", "batch_size", "eval_episodes", "chain_episodes",
                     "eval_every", "checkpoint_every", "start_buffer"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        for name in ("confirm_episodes", "chain_recover_after"):
            if int(getattr(self, name)) < 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        for name in ("envs_per_worker", "eval_workers"):
            value = getattr(self, name)
            if value is not None and int(value) < 1:
                raise ValueError(f"{name} must be >= 1 or null, got {value}")
        if not (self.start_half_life >= 0.0 and math.isfinite(self.start_half_life)):
            raise ValueError(f"start_half_life must be a finite number >= 0, got "
                             f"{self.start_half_life}")
        for name in ("wrist_margin", "elbow_margin"):
            value = getattr(self, name)
            if value is not None and not (value >= 0.0 and math.isfinite(value)):
                raise ValueError(f"{name} must be a finite number >= 0 or null, got {value}")
        if not math.isfinite(self.log_std_init):
            raise ValueError(f"log_std_init must be a finite number, got {self.log_std_init}")
        if not isinstance(self.freeze_subtasks, bool):
            raise ValueError(f"freeze_subtasks must be true or false, got "
                             f"{self.freeze_subtasks!r}")
        if not isinstance(self.revisit_stages, bool):
            raise ValueError(f"revisit_stages must be true or false, got {self.revisit_stages!r}")
        if self.revisit_stages and not self.freeze_subtasks:
            raise ValueError("revisit_stages needs freeze_subtasks: true (a revisited subtask "
                             "trains from its frozen copy while the others keep theirs)")
        if not self.handoff_weight >= 0.0:
            raise ValueError(f"handoff_weight must be >= 0, got {self.handoff_weight}")
        if not 0.0 <= self.replay_fraction < 1.0:
            raise ValueError(f"replay_fraction must be in [0, 1), got {self.replay_fraction}")
        if not 0.0 < self.success_threshold <= 1.0:
            raise ValueError(f"success_threshold must be in (0, 1], got {self.success_threshold}")

    @property
    def arm_stops(self) -> ArmStops:
        """The joint stops ``top-down`` control keeps the arm from in this run."""
        return ArmStops(self.wrist_margin, self.elbow_margin)

    def save(self, path: Path) -> None:
        atomic_write_text(path, yaml.safe_dump(asdict(self), sort_keys=False))

    @classmethod
    def from_overrides(cls, **values: Any) -> TrainConfig:
        """``TrainConfig(**values)`` with every value checked against its setting's type."""
        return cls(**{name: _checked(name, value) for name, value in values.items()})

    @classmethod
    def load(cls, path: Path) -> TrainConfig:
        data = read_yaml(path)
        if not isinstance(data, dict):
            raise ValueError(f"{path}: not a run config (a YAML mapping of settings)")
        known = {f.name for f in fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise ValueError(f"{path}: unknown config keys {sorted(unknown)}")
        values: dict[str, Any] = {**UNSAVED_SETTINGS, **data}
        return cls(**values)


_TYPES: dict[str, tuple[type, ...]] = {
    "int": (int,), "float": (int, float), "str": (str,), "Method": (str,),
    "dict[str, Any]": (dict,), "list[int]": (list,), "int | None": (int, type(None)),
    "float | None": (int, float, type(None)),
}


def _checked(name: str, value: Any) -> Any:
    """``value`` if setting ``name`` accepts it, else a ValueError naming the expected type."""
    by_name = {f.name: f for f in fields(TrainConfig)}
    if name not in by_name:
        raise ValueError(f"unknown setting {name!r}; settings: {', '.join(by_name)}")
    kind = str(by_name[name].type)
    if kind == "bool":
        if not isinstance(value, bool):
            raise ValueError(f"setting {name} takes true or false, got {value!r}")
        return value
    accepted = _TYPES.get(kind, (object,))
    if isinstance(value, bool) or not isinstance(value, accepted):
        raise ValueError(f"setting {name} takes {kind}, got {value!r}")
    if kind in ("float", "float | None") and isinstance(value, int | float):
        return float(value)
    return value


def parse_settings(items: list[str]) -> dict[str, Any]:
    """``["key=value", ...]`` (values read as YAML: ``5``, ``0.1``, ``[64, 64]``, ``null``) as a
    dict of checked settings; a ValueError says which item is wrong and why."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set {item!r}: write KEY=VALUE, e.g. --set replay_fraction=0.2")
        try:
            value = yaml.safe_load(text) if text.strip() else ""
        except yaml.YAMLError as exc:
            raise ValueError(f"--set {item!r}: the value is not valid YAML ({exc})") from None
        try:
            out[key.strip()] = _checked(key.strip(), value)
        except ValueError as exc:
            raise ValueError(f"--set {item!r}: {exc}") from None
    return out
