"""Setter-Solver (Racanière, Lampinen, Santoro, Reichert, Firoiu & Lillicrap, ICLR 2020): a
setter network proposes tasks of a requested feasibility, a judge network predicts how likely
the learner (the solver) is to succeed.

The judge J(x) is a classifier of success from the last ``window`` reports (binary
cross-entropy). The setter S(z, f) maps noise and a desired feasibility f ∈ [0, 1] to a task;
it is trained so that J(S(z, f)) = f (the paper's feasibility loss, a cross-entropy against f)
and so that its tasks spread out (coverage). The paper measures coverage with the setter's own
density (an invertible network); here it is the Kozachenko–Leonenko entropy estimate of a
batch of setter outputs, the mean log distance to the nearest other output, weighted by
``coverage_weight``. The paper's third loss, validity (tasks must be achievable states), is
void on a task space whose every point is a valid task. Tasks: f ~ U(0, 1), z ~ N(0, I),
x = S(z, f); before the first fit, around the easy point (uniform when the space has none).
docs/teachers.md, "Setter-Solver".
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from leacl.teachers._generative import GenerativeTeacher
from leacl.teachers.space import TaskSpace


class SetterSolverTeacher(GenerativeTeacher):
    """Proposes tasks at a sampled feasibility through a learned setter and judge.

    :param noise_dim: size of the setter's noise input.
    :param hidden: width of the two hidden layers of setter and judge.
    :param update_every: reports between fits.
    :param window: most recent reports the judge learns from.
    :param steps: optimiser steps per fit for each network.
    :param batch_size: samples per step.
    :param lr: Adam learning rate (fresh optimisers at every fit).
    :param coverage_weight: weight of the coverage (entropy) term in the setter's loss.
    :param init_std: spread of the tasks around the easy point before the first fit.
    """

    name = "setter-solver"
    description = ("Setter-Solver: a setter network proposes tasks of sampled feasibility, a "
                   "judge network predicts success (Racanière et al. 2020).")
    default_signal = "success"

    def __init__(self, space: TaskSpace, *, noise_dim: int = 4, hidden: int = 64,
                 update_every: int = 100, window: int = 1000, steps: int = 100,
                 batch_size: int = 64, lr: float = 1e-3, coverage_weight: float = 0.1,
                 init_std: float = 0.05, **kwargs: Any) -> None:
        for key, value in (("noise_dim", noise_dim), ("hidden", hidden),
                           ("update_every", update_every), ("window", window), ("steps", steps),
                           ("batch_size", batch_size)):
            if value < 1:
                raise ValueError(f"setter-solver: {key} must be >= 1, got {value}")
        if batch_size < 2:
            raise ValueError(f"setter-solver: batch_size must be >= 2, got {batch_size}")
        super().__init__(space, **kwargs)
        self.config = {"noise_dim": noise_dim, "hidden": hidden, "update_every": update_every,
                       "window": window, "steps": steps, "batch_size": batch_size, "lr": lr,
                       "coverage_weight": coverage_weight, "init_std": init_std}
        from torch import nn

        from leacl.teachers import _nets

        d = space.ndim
        self._setter = _nets.mlp([noise_dim + 1, hidden, hidden, d], self._rng,
                                 out_act=nn.Sigmoid())
        self._judge = _nets.mlp([d, hidden, hidden, 1], self._rng)
        self._judge_loss = 0.0

    def _generate(self) -> tuple[np.ndarray, dict[str, Any]]:
        cfg = self.config
        import torch

        from leacl.teachers._nets import tensor

        f = float(self._rng.random())
        z = self._rng.standard_normal(cfg["noise_dim"])
        with torch.no_grad():
            task = self._setter(tensor(np.append(z, f)[None, :]))[0].numpy().astype(float)
        return np.clip(task, 0.0, 1.0), {"source": "setter", "feasibility": f}

    def _fit(self) -> bool:
        import torch
        import torch.nn.functional as F

        from leacl.teachers._nets import tensor

        cfg = self.config
        points, success = self.window()
        n, batch = len(points), cfg["batch_size"]
        judge_opt = torch.optim.Adam(self._judge.parameters(), lr=cfg["lr"])
        for _ in range(cfg["steps"]):
            idx = self._rng.integers(n, size=batch)
            logits = self._judge(tensor(points[idx]))[:, 0]
            loss = F.binary_cross_entropy_with_logits(logits, tensor(success[idx]))
            judge_opt.zero_grad()
            loss.backward()
            judge_opt.step()
        self._judge_loss = float(loss.detach())
        setter_opt = torch.optim.Adam(self._setter.parameters(), lr=cfg["lr"])
        for p in self._judge.parameters():
            p.requires_grad_(False)
        try:
            for _ in range(cfg["steps"]):
                f = tensor(self._rng.random((batch, 1)))
                z = tensor(self._rng.standard_normal((batch, cfg["noise_dim"])))
                tasks = self._setter(torch.cat([z, f], dim=1))
                logits = self._judge(tasks)
                feasibility = F.binary_cross_entropy_with_logits(logits, f)
                gaps = torch.cdist(tasks, tasks) + torch.eye(batch) * 1e3
                coverage = torch.log(gaps.min(dim=1).values + 1e-6).mean()
                loss = feasibility - cfg["coverage_weight"] * coverage
                setter_opt.zero_grad()
                loss.backward()
                setter_opt.step()
        finally:
            for p in self._judge.parameters():
                p.requires_grad_(True)
        return True

    def _metrics(self) -> dict[str, float]:
        return {"setter_solver/fits": float(self._fits),
                "setter_solver/judge_loss": self._judge_loss}

    def _model_state(self) -> dict[str, Any]:
        from leacl.teachers._nets import weights_to_plain

        return {"setter": weights_to_plain(self._setter), "judge": weights_to_plain(self._judge),
                "judge_loss": self._judge_loss}

    def _load_model_state(self, state: Mapping[str, Any]) -> None:
        from leacl.teachers._nets import load_plain_weights

        load_plain_weights(self._setter, state["setter"])
        load_plain_weights(self._judge, state["judge"])
        self._judge_loss = float(state["judge_loss"])
