"""The command line, ``python -m nonholonomic``: parses its arguments before importing anything heavy.

``--help`` and argument errors answer at once; only ``reproduce`` imports the simulations
(:mod:`nonholonomic.book.reproduce`) and matplotlib.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["build_parser", "main"]

DESCRIPTION = "the seed's Chapter 4 without Jupyter: scenarios, figures and a summary"


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m nonholonomic``.

    Returns
    -------
    argparse.ArgumentParser

    Examples
    --------
    >>> build_parser().parse_args(["reproduce", "--out", "here"]).out
    'here'
    """
    parser = argparse.ArgumentParser(prog="python -m nonholonomic", description=DESCRIPTION)
    commands = parser.add_subparsers(dest="command", required=True)
    rep = commands.add_parser(
        "reproduce", help="run scenarios A, B, C, D; write figures 4.1-4.34 and summary.json"
    )
    rep.add_argument("--out", default="reproduce-output", help="output folder (default: reproduce-output)")
    rep.add_argument("--quiet", action="store_true", help="no progress lines")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point (``python -m nonholonomic``).

    ``--out`` is checked before anything is simulated; an error (an ``--out`` that is an existing file
    or cannot be written, a figure that cannot be saved) is printed as one line on stderr, without a
    traceback, and the exit status is 2.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status.

    Examples
    --------
    >>> main(["--help"])  # doctest: +SKIP
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "reproduce":
        from .book.reproduce import reproduce
        from .core.errors import NonholonomicError

        try:
            reproduce(args.out, quiet=args.quiet)
        except (NonholonomicError, OSError) as error:  # one line, no traceback (bugs keep theirs)
            print(f"{parser.prog} reproduce: error: {error}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            print(f"{parser.prog} reproduce: interrupted", file=sys.stderr)
            return 130
    return 0
