"""The command-line tools, one module per command; each has its script in the package's scripts/."""

from __future__ import annotations

import sys
from typing import Callable, Iterable

#: what a command's input can be refused for: a bad file or setting (ConfigError is a ValueError), a file
#: that cannot be read, a key a file lacks
REFUSALS = (ValueError, OSError, KeyError)


def print_lines(prog: str, produce: Callable[[], Iterable[str]], refusals: tuple = REFUSALS) -> int:
    """Print the lines ``produce`` gives and return 0; when it refuses its input, say why on stderr,
    naming ``prog``, and return 2."""
    try:
        lines = list(produce())
    except refusals as error:
        print(f"{prog}: {error}", file=sys.stderr)
        return 2
    for line in lines:
        print(line)
    return 0
