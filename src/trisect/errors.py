"""Errors and exit codes shared by the library and the command line.

The library raises these; only the CLI (trisect.cli) turns them into messages and exit codes.
"""
from __future__ import annotations

EXIT_OK, EXIT_FAILURE, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class UserError(Exception):
    """A problem with the user's input or environment: printed as one clear line, exit 2."""
