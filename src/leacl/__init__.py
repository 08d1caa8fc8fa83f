"""leacl: LLM-enhanced automatic curriculum learning for LIBERO manipulation tasks.

Importing ``leacl`` (or its numpy-only stages ``leacl.spec``, ``leacl.plan``, ``leacl.teachers``,
``leacl.author``) loads no simulator, Gymnasium or torch. The Gymnasium env ``leacl/LIBERO-v0``
is registered when :mod:`leacl.sim.env` is imported, e.g. by
``gymnasium.make("leacl.sim.env:leacl/LIBERO-v0", bddl=...)``.
"""

__version__ = "0.1.0"
