"""Run as ``python -m simcat``."""
import sys

from .app.cli import main

sys.exit(main())
