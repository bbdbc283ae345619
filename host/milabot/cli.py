"""The `milabot` command. Each subcommand lives in its own module in `milabot.commands`.

A command module defines `register(subparsers)` that adds its parser and sets `func`; adding a
command never touches this file (Klipper's extras pattern).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from . import __version__, commands
from .errors import MilabotError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="milabot",
        description="MILAbot: voxelize meshes into interlocking lattice blocks, plan the build for "
        "inchworm robots, and run it on real or software robots.",
    )
    parser.add_argument("--version", action="version", version=f"milabot {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return int(args.func(args) or 0)
    except MilabotError as error:
        print(f"milabot {args.command}: error: {error}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print(f"milabot {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
