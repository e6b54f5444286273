import sys

from delsys_trigno.emulator.cli import main

sys.exit(main())
