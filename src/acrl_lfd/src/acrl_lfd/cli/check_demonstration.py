"""check_demonstration: right after recording, per topic the rate and gaps, and whether train can use it.

    check_demonstration BAG [BAG ...] [--config lfd.yaml]

The bags are the chunks of a split recording (``NAME_0.bag NAME_1.bag ...``, read together) or separate
recordings. Exit status 0 when ``train`` can learn from them, 1 when it cannot (the reasons are printed),
2 when a bag cannot be opened at all.
"""

from __future__ import annotations

import argparse
import sys

from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.bags import BagError
from acrl_lfd.demonstrations.check import check_demonstration


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="check_demonstration", description=__doc__.split("\n\n")[0])
    parser.add_argument("bags", nargs="+", help="demonstration bag(s) or the chunks of one recording")
    parser.add_argument("--config", help="YAML merged over config/lfd.yaml (topics, alignment.max_gap)")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        config = load_config("lfd.yaml", args.config)
        result = check_demonstration(args.bags, config)
    except (BagError, ValueError, OSError) as error:  # ConfigError is a ValueError
        print(f"check_demonstration: {error}", file=sys.stderr)
        return 2
    print("\n".join(result.lines()))
    return 0 if result.usable else 1


if __name__ == "__main__":
    sys.exit(main())
