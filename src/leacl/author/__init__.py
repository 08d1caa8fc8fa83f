"""LLM authoring of curricula: decomposition, PDDL and meta-task generation (paper §III-A, §III-B).

Everything that talks to a language model lives here, behind the narrow client in
`leacl.author.llm`, so that prompts can be replayed from a cache and every answer is checked
before it is used.
"""
