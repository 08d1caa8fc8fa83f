"""Small torch MLPs for the teachers that learn a generator (GoalGAN, Setter-Solver).

Everything random comes from the teacher's numpy generator (initial weights, noise, minibatch
indices), never from torch's global RNG, so a teacher is deterministic under its seed and a
resumed one continues exactly. Weights travel in ``state_dict`` as nested lists of floats.
torch is imported here, and only these teachers import this module.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from torch import nn


def mlp(sizes: list[int], rng: np.random.Generator, *, out_act: nn.Module | None = None
        ) -> nn.Sequential:
    """Linear layers of ``sizes`` with LeakyReLU between them, weights drawn from ``rng``
    (uniform ±1/sqrt(fan_in), torch's default range)."""
    layers: list[nn.Module] = []
    for i, (fan_in, fan_out) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        layer = nn.Linear(fan_in, fan_out)
        bound = 1.0 / np.sqrt(fan_in)
        with torch.no_grad():
            layer.weight.copy_(torch.from_numpy(rng.uniform(-bound, bound, (fan_out, fan_in))))
            layer.bias.copy_(torch.from_numpy(rng.uniform(-bound, bound, fan_out)))
        layers.append(layer)
        if i < len(sizes) - 2:
            layers.append(nn.LeakyReLU(0.2))
    if out_act is not None:
        layers.append(out_act)
    return nn.Sequential(*layers)


def weights_to_plain(net: nn.Module) -> dict[str, Any]:
    return {k: v.detach().cpu().tolist() for k, v in net.state_dict().items()}


def load_plain_weights(net: nn.Module, plain: dict[str, Any]) -> None:
    net.load_state_dict({k: torch.tensor(v, dtype=torch.float32) for k, v in plain.items()})


def tensor(array: np.ndarray) -> torch.Tensor:
    return torch.as_tensor(np.asarray(array, dtype=np.float32))
