"""Rough cost of a call, so a run's LLM spend shows up in its call log.

Prices are USD per million tokens (input, output), OpenAI list prices at the time of writing;
they change, and this table is an estimate, not a bill. Dated snapshots such as
`gpt-4o-mini-2024-07-18` use the entry of their longest matching prefix. Models not listed
(local vLLM / Ollama / llama.cpp models, other vendors) cost 0. Pass your own table to
`LLMClient(prices=...)` to override.
"""

from __future__ import annotations

from collections.abc import Mapping

PRICES_PER_MTOK: Mapping[str, tuple[float, float]] = {
    "gpt-4o-mini": (0.15, 0.60),
    "gpt-4o": (2.50, 10.00),
    "gpt-4.1-nano": (0.10, 0.40),
    "gpt-4.1-mini": (0.40, 1.60),
    "gpt-4.1": (2.00, 8.00),
    "gpt-4-turbo": (10.00, 30.00),
    "gpt-3.5-turbo": (0.50, 1.50),
    "o3-mini": (1.10, 4.40),
    "o4-mini": (1.10, 4.40),
}


def estimate_cost_usd(model: str, prompt_tokens: int, completion_tokens: int,
                      prices: Mapping[str, tuple[float, float]] = PRICES_PER_MTOK) -> float:
    """Estimated USD cost of one call; 0.0 for models without a price entry."""
    matches = [name for name in prices if model == name or model.startswith(name + "-")]
    if not matches:
        return 0.0
    per_input, per_output = prices[max(matches, key=len)]
    return (prompt_tokens * per_input + completion_tokens * per_output) / 1_000_000
