"""Figures of the paper, one module each; `milabot eval NAME` runs one (see commands/eval.py).

A figure module defines NAME (the subcommand), HELP, `add_arguments(parser)` and `run(args)`.
"""
