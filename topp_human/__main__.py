"""Command line entry point: ``topp-human`` (or ``python -m topp_human``).

The parser and the subcommands are in :mod:`topp_human.cli`; ``topp-human --help`` lists them
with their options, units and exit codes.
"""

from __future__ import annotations

import sys

from .cli import main

__all__ = ["main"]

if __name__ == "__main__":
    sys.exit(main())
