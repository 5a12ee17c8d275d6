"""`python -m copwalk` is the `copwalk` command."""

from copwalk.cli import main

main()
