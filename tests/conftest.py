"""Suite-wide setup."""
from __future__ import annotations

import signal

# A suite started in the background by a shell without job control inherits SIGINT ignored,
# and so would every command the interrupt tests start: restore Python's handler, so those
# tests test the commands, not the way the suite was launched.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
