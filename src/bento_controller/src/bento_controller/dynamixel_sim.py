"""The emulator's command line under the name the docs have always given.

    python -m bento_controller.dynamixel_sim --config ... --link ...


The emulator itself is :mod:`bento_controller.emulator.dynamixel_sim`.
"""

from bento_controller.emulator.dynamixel_sim import main

if __name__ == "__main__":
    raise SystemExit(main())
