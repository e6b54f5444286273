"""The emulator's documented command ``python -m delsys_trigno.trigno_sim`` (now delsys_trigno.emulator)."""

import sys

from delsys_trigno.emulator.cli import main

if __name__ == "__main__":
    sys.exit(main())
