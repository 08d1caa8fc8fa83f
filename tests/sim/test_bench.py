"""Benchmark plumbing: the report shows every scene side by side; a tiny real run works."""

from __future__ import annotations

import pytest

from leacl.sim.bench import (
    BenchConfig,
    BenchResult,
    SceneResult,
    VecResult,
    bench_scene,
    format_markdown,
)


def _fake(scene: str, ours: float) -> SceneResult:
    return SceneResult(scene=scene, ours_env_sps=ours, ours_env_nogoal_sps=ours + 10,
                       stock_sps=100.0, ceiling_sps=800.0, ours_reset_ms=0.1,
                       stock_reset_ms=300.0, stock_soft_reset_ms=2.0)


def test_markdown_puts_scenes_side_by_side_with_ratios() -> None:
    result = BenchResult(BenchConfig(scenes=("drawer", "mug")),
                         [_fake("drawer", 700.0), _fake("mug", 600.0)],
                         VecResult("drawer", 650.0, 600.0, 1140.0))
    text = format_markdown(result)
    assert text.splitlines()[0] == "| | drawer | mug |"
    assert "| ours / stock | 7.00x | 6.00x |" in text
    assert "| ours / ceiling | 88% | 75% |" in text
    assert "1.90x with 2 workers vs 1" in text
    data = result.to_dict()
    assert data["scenes"][0]["speedup"] == 7.0 and data["vec"]["scaling"] == 1.9


@pytest.mark.slow
@pytest.mark.sim
def test_tiny_real_bench_run_is_consistent() -> None:
    r = bench_scene("moka", BenchConfig(scenes=("moka",), steps=40, rounds=1, resets=3))
    assert r.ours_env_sps > r.stock_sps > 0
    assert 0 < r.ours_reset_ms < r.stock_reset_ms
