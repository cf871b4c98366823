"""Errors and exit codes shared by the library and the command line.

The library raises these; only the CLI (trisect.cli) turns them into messages and exit codes.
"""
from __future__ import annotations

EXIT_OK, EXIT_FAILURE, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130
# A benchmark that ran and wrote its report, but missed one of its targets (not a failure of
# the run: scripts such as tools/reproduce.sh go on).
EXIT_TARGET_MISSED = 3


class UserError(Exception):
    """A problem with the user's input or environment: printed as one clear line, exit 2."""


class ToolFailed(RuntimeError):
    """An external tool (Yosys, nextpnr, OpenSTA, Verilator, a harness) exited with an error;
    the message has the tail of its log. Exit 1."""


class Interrupted(Exception):
    """The run was stopped (Ctrl-C, SIGTERM) while a tool ran or before it started. Exit 130."""
