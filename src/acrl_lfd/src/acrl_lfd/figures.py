"""Writing PNG figures without a display: matplotlib on the Agg backend, imported only when a figure is made
(training, sweeps and predictions load no plotting library until they draw)."""

from __future__ import annotations

import os
from typing import Any


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, plt: Any, path: str, dpi: int = 110) -> str:
    """Write ``fig`` to ``path`` (its folder made first), close it, and return ``path``."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path
