"""Subcommands of `milabot`, one module each; see milabot.cli."""
