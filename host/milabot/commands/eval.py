"""`milabot eval FIGURE ...`: reproduce one of the paper's figures (PNG and a printed table)."""

from __future__ import annotations

import importlib
import pkgutil

from .. import evals


def register(subparsers) -> None:
    parser = subparsers.add_parser("eval", help="reproduce a figure of the paper (PNG and table)")
    figures = parser.add_subparsers(dest="figure", metavar="FIGURE", required=True)
    for info in sorted(pkgutil.iter_modules(evals.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{evals.__name__}.{info.name}")
        if not hasattr(module, "NAME"):
            continue
        sub = figures.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(sub)
        sub.set_defaults(func=module.run)
