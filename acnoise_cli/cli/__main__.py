"""`python -m acnoise_cli.cli`: the same entry point as the `acnoise` script."""

from acnoise_cli.cli import main

main()
