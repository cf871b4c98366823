"""`python -m trisect` runs the command line (same as the `trisect` script)."""
import sys

from trisect.cli import main

sys.exit(main())
