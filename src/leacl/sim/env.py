"""``leacl/LIBERO-v0``: a Gymnasium env over a fast LIBERO :class:`~leacl.sim.scene.Scene`.

Physics and control are stock LIBERO (robosuite 1.4 OSC_POSE, 20 Hz, 25 × 2 ms substeps); what
differs is speed (one forward pass per substep, soft resets) and the observation (one flat float32
vector, see :mod:`leacl.sim.observation`). Reward is sparse: 1 on success, which terminates.

Version history:
    v0: initial version.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from leacl.sim import register_envs, state
from leacl.sim.actions import (
    Wrist,
    action_size,
    bend_elbow_stop,
    checked_control,
    pose_action,
)
from leacl.sim.names import checked_grasp_rule
from leacl.sim.observation import ObservationLayout, fill_observation
from leacl.sim.robot import DEFAULT_STOPS, ArmStops
from leacl.sim.scene import Scene, load_init_states
from leacl.sim.shaping import GAMMA
from leacl.spec.instance import Instance

GoalFn = Callable[[Scene], bool]
"""Success test on the current scene state; the predicates engineer provides fast ones."""

RESET_OPTIONS = frozenset({"sim_state", "instance", "goal_fn", "goal_encoding", "shaping",
                           "gripper_closed"})


def stock_goal(scene: Scene) -> bool:
    """LIBERO's own goal, through the stock problem's predicate functions (correct but slow)."""
    return scene.check_goal()


class LiberoEnv(gym.Env[np.ndarray, np.ndarray]):
    """One LIBERO task as a Gymnasium env.

    :param bddl: BDDL path, path under LIBERO's ``bddl_files/``, or a benchmark key (``drawer``).
    :param horizon: steps before ``truncated`` (LIBERO's default is 1000).
    :param goal_dim: width of the ``goal`` observation slot the trainer fills
        (:meth:`set_goal_encoding` or ``options["goal_encoding"]``); 0 means no slot.
    :param goal_fn: success test ``goal_fn(scene) -> bool``; default: the task's LIBERO goal,
        compiled (:mod:`leacl.sim.predicates`; same answers as :func:`stock_goal`, faster).
    :param observed_bodies: bodies whose pose relative to the end effector is observed; default
        the BDDL ``obj_of_interest`` (see :func:`~leacl.sim.observation.default_observed_bodies`).
    :param use_init_states: start episodes from LIBERO's shipped initial states (drawn with
        ``self.np_random``); if False, or if the task has none, from the state at build time.
    :param settle_init_states: let each initial state's objects come to rest under the zero
        action first (:func:`leacl.sim.state.settle`, done once at construction): LIBERO's
        states leave objects floating, or sunk into a table and launched, and stock
        evaluations step dummy actions before the policy starts for that reason.
    :param render_mode: ``None`` or ``"rgb_array"`` (offscreen, see :mod:`leacl.sim.render`).
    :param grasp_rule: what "x is grasped" means in goals and init literals: ``"contact"``
        (LIBERO+) or ``"pinch"`` (:data:`~leacl.sim.names.GRASP_RULES`).
    :param control: what an action means: ``"pose"`` (LIBERO's 7-number OSC_POSE) or
        ``"top-down"`` (5 numbers: position, yaw, gripper; the gripper kept pointing down;
        :mod:`leacl.sim.actions`).
    :param stops: ``top-down`` only: how far the yaw keeps the wrist from its stops and how
        far in from straight the elbow's stop is moved (`leacl.sim.robot.ArmStops`; None: not
        kept, LIBERO's stop).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(
        self,
        bddl: str | Path,
        horizon: int = 1000,
        goal_dim: int = 0,
        goal_fn: GoalFn | None = None,
        observed_bodies: Sequence[str] | None = None,
        use_init_states: bool = True,
        settle_init_states: bool = True,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (256, 256),
        camera: str = "agentview",
        grasp_rule: str = "contact",
        control: str = "pose",
        stops: ArmStops = DEFAULT_STOPS,
    ):
        if horizon < 1:
            raise ValueError(f"horizon must be >= 1, got {horizon}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        checked_grasp_rule(grasp_rule)  # before the costly build
        self.control = checked_control(control)
        self.scene = Scene.build(bddl)
        self.scene.grasp_rule = grasp_rule
        joints = self.scene.index.arm_joint_names
        self.wrist = Wrist.of(self.scene.model, joints[-1], stops.wrist)
        """The joint a ``top-down`` yaw turns, and the margin kept from its stops."""
        if self.control == "top-down":
            bend_elbow_stop(self.scene.model, joints[3], stops.elbow)
        self.horizon = horizon
        self.render_mode = render_mode
        self._render_size = render_size
        self._camera = camera
        self._renderer: Any = None
        self._instances: Any = None  # InstanceApplier, built on first use
        self.default_goal_fn: GoalFn = goal_fn or self._target_goal()
        self.goal_fn: GoalFn = self.default_goal_fn
        self._obs_layout = ObservationLayout(self.scene.index, observed_bodies, goal_dim)
        self.layout: dict[str, slice] = dict(self._obs_layout.slices)
        self._obs = np.zeros(self._obs_layout.size, dtype=np.float32)
        self._goal_encoding = np.zeros(goal_dim, dtype=np.float32)
        self._build_state = state.get_flat_state(self.scene)
        self.init_states = self._load_init_states() if use_init_states else None
        if self.init_states is not None and settle_init_states:
            self.init_states = self._settled(self.init_states)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(action_size(control),),
                                           dtype=np.float32)
        self.observation_space = gym.spaces.Box(
            -np.inf, np.inf, shape=(self._obs_layout.size,), dtype=np.float32
        )
        self._steps = 0
        self._shaping: tuple[float, Any] | None = None  # (weight, potential) of this episode
        self.gripper_closed = False
        """Whether each step commands the gripper closed, whatever the action's last number
        (a plan's ``gripper: closed``; :meth:`set_gripper_closed`)."""

    # ----------------------------------------------------------------------------- gym API
    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Soft reset (state writes + ``mj_forward``; no XML reload).

        ``options`` (all optional):
            ``sim_state``: flat LIBERO state ``[time, qpos, qvel]`` to start from, or a
            :meth:`get_start_state` (the same plus the finger command).
            ``instance``: a task instance (goal formula + init overrides); see
            :meth:`_apply_instance`.
            ``goal_fn``: success test for this episode (else the constructor's).
            ``goal_encoding``: values for the ``goal`` observation slot.
            ``shaping``: weight w of LEAGUE's dense reward for the instance's goal (0: off):
            each step then pays ``success + w·(1 − γ)·φ(s')`` (:mod:`leacl.sim.shaping`).
            ``gripper_closed``: whether this episode's steps command the gripper closed
            (default False); :meth:`set_gripper_closed` changes it mid-episode.

        The info holds ``is_success`` (the goal already holds) and, with an ``instance``,
        ``start_constructed``: how many of its init literals had to be built (0: the start
        state already satisfied them).
        """
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - RESET_OPTIONS
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}; "
                             f"known: {sorted(RESET_OPTIONS)}")
        self.goal_fn = options.get("goal_fn") or self.default_goal_fn
        flat = options.get("sim_state")
        if flat is None:
            flat = self._draw_init_state()
        size = self.scene.index.state_size
        if len(flat) not in (size, size + 2):
            raise ValueError(f"sim_state has {len(flat)} values; expected {size} (a LIBERO state) "
                             f"or {size + 2} (get_start_state)")
        state.soft_reset(self.scene, flat[:size])
        if len(flat) == size + 2:
            self.scene.controller.gripper_command[:] = flat[size:]
        built = None
        if options.get("instance") is not None:
            built = self._apply_instance(options["instance"])
        self._shaping = None
        weight = float(options.get("shaping") or 0.0)
        if weight:
            if options.get("instance") is None:
                raise ValueError("reset option 'shaping' needs an 'instance' (its goal is shaped)")
            self._shaping = (weight, self._applier().potential(options["instance"].goal))
        if "goal_encoding" in options:
            self.set_goal_encoding(options["goal_encoding"])
        self.set_gripper_closed(bool(options.get("gripper_closed", False)))
        self._steps = 0
        info: dict[str, Any] = {"is_success": bool(self.goal_fn(self.scene))}
        if built is not None:
            info["start_constructed"] = built
        return self._observe(), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        action = np.asarray(action, dtype=np.float64)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape} under control "
                             f"{self.control!r}, got {action.shape}")
        if not np.all(np.isfinite(action)):
            raise ValueError(f"action contains NaN or inf: {action}")
        if self.gripper_closed:
            action = action.copy()
            action[-1] = 1.0
        data = self.scene.data
        action = pose_action(self.control, action, data.site_xmat[self.scene.index.eef_site_id],
                             self.wrist.yaw_room(data))
        warnings_before = self.scene.warning_count()
        self.scene.step(action)
        self._steps += 1
        obs = self._observe()
        if self.scene.warning_count() > warnings_before or not np.all(np.isfinite(obs)):
            # MuJoCo reset the data itself (bad qpos/qvel/qacc) or the state diverged: end the
            # episode without reward; the next reset() restores a clean state.
            return obs, 0.0, False, True, {"is_success": False, "sim_unstable": True}
        success = bool(self.goal_fn(self.scene))
        truncated = self._steps >= self.horizon and not success
        info = {"is_success": success, "sim_unstable": False}
        reward = float(success)
        if self._shaping is not None:
            weight, potential = self._shaping
            reward += weight * (1.0 - GAMMA) * potential(self.scene.data)
        return obs, reward, success, truncated, info

    def render(self) -> np.ndarray | None:
        """An RGB frame of ``camera`` (only with ``render_mode="rgb_array"``; never per step)."""
        if self.render_mode is None:
            return None
        if self._renderer is None:
            from leacl.sim.render import FrameRenderer

            self._renderer = FrameRenderer(self.scene.model, *self._render_size)
        return self._renderer.render(self.scene.data, self._camera)

    def close(self) -> None:
        """Release the renderer and the scene; the env cannot be stepped afterwards."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.scene.close()

    # ------------------------------------------------------------------------- extensions
    def set_goal_encoding(self, values: np.ndarray) -> None:
        """Fill the ``goal`` observation slot (kept until changed; width ``goal_dim``)."""
        values = np.asarray(values, dtype=np.float32).reshape(-1)
        if values.shape != self._goal_encoding.shape:
            raise ValueError(
                f"goal encoding must have {self._goal_encoding.size} values, got {values.size}"
            )
        self._goal_encoding[:] = values

    def set_gripper_closed(self, closed: bool) -> None:
        """From the next step on, command the gripper closed whatever the action's last number
        says (True), or as the action says (False). A subtask that carries a held object and
        must not let go of it (docs/plans.md, "Gripper closed") runs with True."""
        self.gripper_closed = closed

    def set_goal_fn(self, goal_fn: GoalFn | None) -> None:
        """Replace the default success test (``None`` restores the task's own goal)."""
        self.default_goal_fn = goal_fn or self._target_goal()
        self.goal_fn = self.default_goal_fn

    def get_sim_state(self) -> np.ndarray:
        """Flat LIBERO state ``[time, qpos, qvel]`` of the current state."""
        return state.get_flat_state(self.scene)

    def get_start_state(self) -> np.ndarray:
        """The current state as a later episode's start (``options["sim_state"]``): the flat
        LIBERO state plus the controller's two finger commands, so an object held now is
        still held when an episode starts here (a flat state alone resets the command, and
        the fingers open)."""
        return np.concatenate([state.get_flat_state(self.scene),
                               self.scene.controller.gripper_command])

    def _apply_instance(self, instance: Instance) -> int:
        """Construct the instance's init literals on the restored state and make its goal this
        episode's success test (see :mod:`leacl.sim.instances`); return how many literals had
        to be constructed."""
        if not isinstance(instance, Instance):
            raise TypeError(f"options['instance'] must be a leacl Instance, got {type(instance)}")
        self.goal_fn, built = self._applier().apply(instance, self.np_random)
        return built

    def _applier(self) -> Any:
        if self._instances is None:
            from leacl.sim.instances import InstanceApplier

            self._instances = InstanceApplier(self.scene)
        return self._instances

    def _target_goal(self) -> GoalFn:
        """The task's LIBERO goal compiled to the fast predicates (tested to agree with LIBERO's
        own evaluation); :func:`stock_goal` remains available as the slow reference."""
        applier = self._applier()
        return applier.goal_fn(applier.problem.goal)

    # --------------------------------------------------------------------------- internals
    def _observe(self) -> np.ndarray:
        d, lay = self.scene.data, self._obs_layout
        fill_observation(self._obs, d.qpos, d.qvel, d.xquat, d.xpos, d.site_xpos, lay.ids,
                         lay.n_bodies)
        self._obs[lay.goal_slice] = self._goal_encoding
        return self._obs.copy()

    def _load_init_states(self) -> np.ndarray | None:
        try:
            states = load_init_states(self.scene.index.bddl_path)
        except FileNotFoundError:
            return None
        if states.ndim != 2 or states.shape[1] != self.scene.index.state_size:
            raise ValueError(
                f"LIBERO init states for {self.scene.index.bddl_path.name} have shape "
                f"{states.shape}, expected (n, {self.scene.index.state_size})"
            )
        return states

    def _settled(self, states: np.ndarray) -> np.ndarray:
        """Each initial state after its objects came to rest under the zero action."""
        out = np.empty_like(states)
        for i, flat in enumerate(states):
            state.soft_reset(self.scene, flat)
            state.settle(self.scene)
            out[i] = state.get_flat_state(self.scene)
        state.soft_reset(self.scene, self._build_state)
        return out

    def _draw_init_state(self) -> np.ndarray:
        if self.init_states is None or len(self.init_states) == 0:
            return self._build_state
        return self.init_states[int(self.np_random.integers(len(self.init_states)))]


register_envs()
