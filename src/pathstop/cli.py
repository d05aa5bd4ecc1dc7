"""Command line: ``pathstop demo`` and the other subcommands.

Each subcommand lives in its own module and registers itself in :data:`SUBCOMMANDS`: a function
that adds its parser to the subparsers and sets ``func`` to its handler.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

__all__ = ["main", "build_parser"]


def _add_demo(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from pathstop import demo

    demo.add_parser(subparsers)


def _add_map(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from pathstop import cli_map

    cli_map.add_parser(subparsers)


SUBCOMMANDS: list[Callable[[argparse._SubParsersAction[argparse.ArgumentParser]], None]] = [
    _add_demo,
    _add_map,
]


def build_parser() -> argparse.ArgumentParser:
    """The ``pathstop`` argument parser with every subcommand."""
    parser = argparse.ArgumentParser(
        prog="pathstop",
        description="Path-accurate, jerk-limited stopping of industrial robots.",
    )
    subparsers = parser.add_subparsers(dest="command", required=True)
    for add in SUBCOMMANDS:
        add(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    result: int = args.func(args)
    return result


if __name__ == "__main__":
    sys.exit(main())
