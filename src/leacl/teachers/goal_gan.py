"""GoalGAN (Florensa, Held, Geng & Abbeel, ICML 2018): a generator of goals of intermediate
difficulty, trained as a least-squares GAN on the tasks the learner sometimes, but not always,
solves.

Every ``update_every`` reports the teacher labels the last ``window`` tasks: a task's success
rate is the mean performance of its ``k_neighbours`` nearest tasks in the window (itself
included; with one episode per task this is how "the goal's success rate" is estimated on a
continuous space), and a task is a *goal of intermediate difficulty* (GOID) when that rate lies
in ``[r_min, r_max]``. The discriminator D learns D ≈ 1 on GOIDs and D ≈ -1 on the other
tasks and on generated ones; the generator G learns D(G(z)) ≈ 0 (LSGAN with a = -1, b = 1,
c = 0, as in the paper). Tasks: with probability ``random_prob`` uniform (the paper replays old
goals for the same purpose: keep exploring), else G(z), z ~ N(0, I); before the first fit,
around the easy point (uniform when the space has none). docs/teachers.md, "GoalGAN".
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from leacl.teachers._generative import GenerativeTeacher
from leacl.teachers.space import TaskSpace


def neighbour_rates(points: np.ndarray, performance: np.ndarray, k: int) -> np.ndarray:
    """Per point, the mean performance of its ``k`` nearest points (itself included)."""
    k = min(k, len(points))
    dist = np.sum((points[:, None, :] - points[None, :, :]) ** 2, axis=2)
    nearest = np.argsort(dist, axis=1, kind="stable")[:, :k]
    return performance[nearest].mean(axis=1)


class GoalGANTeacher(GenerativeTeacher):
    """Generates tasks the learner solves between ``r_min`` and ``r_max`` of the time.

    :param noise_dim: size of the generator's noise input.
    :param hidden: width of the two hidden layers of G and D.
    :param update_every: reports between GAN fits.
    :param window: most recent tasks labelled at each fit.
    :param k_neighbours: tasks averaged to estimate a task's success rate.
    :param r_min: lowest success rate of a goal of intermediate difficulty (paper: 0.1).
    :param r_max: highest (paper: 0.9).
    :param gan_steps: optimiser steps per fit (D and G alternately).
    :param batch_size: tasks and noise samples per step.
    :param lr: Adam learning rate (a fresh optimiser at every fit).
    :param random_prob: share of uniform tasks once the GAN is fitted.
    :param init_std: spread of the tasks around the easy point before the first fit.
    """

    name = "goal-gan"
    description = ("GoalGAN: a least-squares GAN generating tasks of intermediate difficulty "
                   "(success rate in [0.1, 0.9]; Florensa et al. 2018).")
    default_signal = "success"

    def __init__(self, space: TaskSpace, *, noise_dim: int = 4, hidden: int = 64,
                 update_every: int = 100, window: int = 500, k_neighbours: int = 10,
                 r_min: float = 0.1, r_max: float = 0.9, gan_steps: int = 100,
                 batch_size: int = 64, lr: float = 1e-3, random_prob: float = 0.2,
                 init_std: float = 0.05, **kwargs: Any) -> None:
        if not 0.0 <= r_min < r_max <= 1.0:
            raise ValueError(f"goal-gan: need 0 <= r_min < r_max <= 1, got {r_min}, {r_max}")
        if not 0.0 <= random_prob <= 1.0:
            raise ValueError(f"goal-gan: random_prob must be in [0, 1], got {random_prob}")
        for key, value in (("noise_dim", noise_dim), ("hidden", hidden),
                           ("update_every", update_every), ("window", window),
                           ("k_neighbours", k_neighbours), ("gan_steps", gan_steps),
                           ("batch_size", batch_size)):
            if value < 1:
                raise ValueError(f"goal-gan: {key} must be >= 1, got {value}")
        super().__init__(space, **kwargs)
        self.config = {"noise_dim": noise_dim, "hidden": hidden, "update_every": update_every,
                       "window": window, "k_neighbours": k_neighbours, "r_min": r_min,
                       "r_max": r_max, "gan_steps": gan_steps, "batch_size": batch_size,
                       "lr": lr, "random_prob": random_prob, "init_std": init_std}
        from torch import nn

        from leacl.teachers import _nets

        d = space.ndim
        self._generator = _nets.mlp([noise_dim, hidden, hidden, d], self._rng,
                                    out_act=nn.Sigmoid())
        self._discriminator = _nets.mlp([d, hidden, hidden, 1], self._rng)
        self._goid_share = 0.0

    def _generate(self) -> tuple[np.ndarray, dict[str, Any]]:
        cfg = self.config
        if self._rng.random() < cfg["random_prob"]:
            return self._rng.random(self.space.ndim), {"source": "uniform"}
        import torch

        from leacl.teachers._nets import tensor

        z = self._rng.standard_normal((1, cfg["noise_dim"]))
        with torch.no_grad():
            goal = self._generator(tensor(z))[0].numpy().astype(float)
        return np.clip(goal, 0.0, 1.0), {"source": "generator"}

    def _fit(self) -> bool:
        import torch

        from leacl.teachers._nets import tensor

        cfg = self.config
        points, performance = self.window()
        rates = neighbour_rates(points, performance, cfg["k_neighbours"])
        labels = ((rates >= cfg["r_min"]) & (rates <= cfg["r_max"])).astype(float)
        self._goid_share = float(labels.mean())
        if not labels.any():
            return False  # nothing of intermediate difficulty yet: keep the current tasks
        g_opt = torch.optim.Adam(self._generator.parameters(), lr=cfg["lr"], betas=(0.5, 0.999))
        d_opt = torch.optim.Adam(self._discriminator.parameters(), lr=cfg["lr"],
                                 betas=(0.5, 0.999))
        n, batch = len(points), cfg["batch_size"]
        for _ in range(cfg["gan_steps"]):
            idx = self._rng.integers(n, size=batch)
            real, y = tensor(points[idx]), tensor(labels[idx])
            z = tensor(self._rng.standard_normal((batch, cfg["noise_dim"])))
            fake = self._generator(z)
            d_real = self._discriminator(real)[:, 0]
            d_fake = self._discriminator(fake.detach())[:, 0]
            d_loss = (y * (d_real - 1.0) ** 2 + (1.0 - y) * (d_real + 1.0) ** 2).mean() \
                + ((d_fake + 1.0) ** 2).mean()
            d_opt.zero_grad()
            d_loss.backward()
            d_opt.step()
            g_loss = (self._discriminator(fake)[:, 0] ** 2).mean()
            g_opt.zero_grad()
            g_loss.backward()
            g_opt.step()
        return True

    def _metrics(self) -> dict[str, float]:
        return {"goal_gan/fits": float(self._fits), "goal_gan/goid_share": self._goid_share}

    def _model_state(self) -> dict[str, Any]:
        from leacl.teachers._nets import weights_to_plain

        return {"generator": weights_to_plain(self._generator),
                "discriminator": weights_to_plain(self._discriminator),
                "goid_share": self._goid_share}

    def _load_model_state(self, state: Mapping[str, Any]) -> None:
        from leacl.teachers._nets import load_plain_weights

        load_plain_weights(self._generator, state["generator"])
        load_plain_weights(self._discriminator, state["discriminator"])
        self._goid_share = float(state["goid_share"])
