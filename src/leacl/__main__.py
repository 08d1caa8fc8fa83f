"""`python -m leacl` is the `leacl` command."""

from leacl.cli import main

main()
