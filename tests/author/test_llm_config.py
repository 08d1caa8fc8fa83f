"""LLMConfig resolution (arguments over environment over defaults) and validation."""

from __future__ import annotations

from pathlib import Path

import pytest

from leacl.author.llm import LLMClient, LLMConfig, LLMConfigError

ENV = {
    "LEACL_LLM_BASE_URL": "http://localhost:8000/v1/",
    "LEACL_LLM_MODEL": "Qwen/Qwen2.5-7B-Instruct",
    "OPENAI_API_KEY": "sk-env",
    "LEACL_LLM_CACHE": "/tmp/leacl-cache",
    "LEACL_LLM_CACHE_MODE": "replay",
}


def test_from_env_reads_every_variable():
    config = LLMConfig.from_env(ENV)
    assert config.base_url == "http://localhost:8000/v1"
    assert config.model == "Qwen/Qwen2.5-7B-Instruct"
    assert config.api_key == "sk-env"
    assert config.cache_dir == Path("/tmp/leacl-cache")
    assert config.cache_mode == "replay"
    assert config.is_configured


def test_explicit_arguments_beat_the_environment_and_none_means_not_given():
    config = LLMConfig.from_env(ENV, model="gpt-4o-mini", base_url=None, temperature=0.2)
    assert config.model == "gpt-4o-mini"
    assert config.base_url == "http://localhost:8000/v1"
    assert config.temperature == 0.2


def test_defaults_with_empty_environment():
    config = LLMConfig.from_env({})
    assert not config.is_configured
    assert (config.temperature, config.seed) == (0.0, 0)
    assert (config.timeout_s, config.max_retries) == (60, 5)
    assert config.cache_dir == Path("~/.cache/leacl/llm").expanduser()
    assert config.cache_mode == "use"


@pytest.mark.parametrize("bad", [{"cache_mode": "sometimes"}, {"temperature": -1},
                                 {"timeout_s": 0}, {"max_retries": -1}])
def test_invalid_values_fail_at_construction(bad):
    with pytest.raises(LLMConfigError):
        LLMConfig(base_url="http://x/v1", model="m", **bad)


def test_unknown_override_is_an_error():
    with pytest.raises(LLMConfigError, match="modle"):
        LLMConfig.from_env({}, modle="gpt-4o")


def test_api_key_is_never_shown_or_saved():
    config = LLMConfig.from_env(ENV)
    assert "sk-env" not in repr(config)
    record = config.as_record()
    assert "api_key" not in record and record["model"] == ENV["LEACL_LLM_MODEL"]


def test_client_needs_an_endpoint_except_in_replay(tmp_path):
    with pytest.raises(LLMConfigError, match="LEACL_LLM_BASE_URL"):
        LLMClient(LLMConfig(model="m", cache_dir=tmp_path))
    with pytest.raises(LLMConfigError, match="LEACL_LLM_MODEL"):
        LLMClient(LLMConfig(base_url="http://x/v1", cache_dir=tmp_path))
    LLMClient(LLMConfig(model="m", cache_mode="replay", cache_dir=tmp_path)).close()
