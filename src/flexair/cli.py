"""flexair's command line: thin, it parses, calls the library and prints.

Each subcommand lives in ``flexair.commands.<name>`` and exposes ``register(subparsers)``, which
adds its parser and sets ``func`` to a handler ``(args) -> int``.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from flexair import __version__
from flexair.errors import FlexairError

COMMAND_MODULES = (
    "flexair.commands.model",
    "flexair.commands.allocate",
    "flexair.commands.sim",
    "flexair.commands.reproduce",
    "flexair.commands.design",
    "flexair.commands.bench",
    "flexair.commands.export",
    "flexair.commands.analyze",
    "flexair.commands.animate",
    "flexair.commands.sweep",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="flexair",
        description="Morphing aerial robots with thruster-integrated flexible links.",
    )
    parser.add_argument("--version", action="version", version=f"flexair {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module_name in COMMAND_MODULES:
        importlib.import_module(module_name).register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except FlexairError as error:
        print(f"flexair: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("flexair: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
