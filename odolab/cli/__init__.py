"""The command line: ``odolab …`` or ``python -m odolab …``.

Each experiment runs headless and prints the paper's tables (mm, degrees, %),
or with ``--json`` one JSON object (the keys are documented per command).
Bad input ends with a one-line message and exit status 2, never a traceback.
The options are declared in :mod:`odolab.cli.parser`; what each subcommand does
is in :mod:`odolab.cli.commands`.
"""
from __future__ import annotations

import json
import os
import sys

from odolab.cli.parser import build_parser

__all__ = ["build_parser", "main"]


def main(argv=None):
    """Run the command line; return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        out = args.run(args)
    except ValueError as err:
        parser.exit(2, f"odolab: error: {err}\n")
    try:
        print(json.dumps(out, indent=2) if args.json else out, flush=True)
    except BrokenPipeError:                        # `odolab … | head`: the reader has all it wanted
        sys.stdout = open(os.devnull, "w")         # (Python's advice: no second error at exit)
    return 1 if getattr(args, "failed", False) else 0
