"""leacl: LLM-enhanced automatic curriculum learning for LIBERO manipulation tasks."""

__version__ = "0.1.0"
