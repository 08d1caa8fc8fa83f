"""leacl: LLM-enhanced automatic curriculum learning for LIBERO manipulation tasks."""

__version__ = "0.1.0"

from leacl.sim import register_envs as _register_envs  # noqa: E402  (cheap: no simulator import)

_register_envs()
