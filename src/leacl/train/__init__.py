"""Curriculum RL training: one goal-conditioned SB3 PPO policy through a plan's subtasks.

`train(config)` runs (or resumes) a run directory; `evaluate_run(run_dir, ...)` chains the
subtasks on the target task. The curriculum enters SB3 only through a VecEnv wrapper (which
hands each finished episode to the teacher and queues the next) and a callback (logging,
subtask completion, checkpoints), so PPO itself is unmodified.
"""
