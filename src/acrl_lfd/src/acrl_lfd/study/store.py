"""Finished cells on disk: one JSON file per cell and seed, under the cell's key, so a sweep resumes.

``<out>/cells/<key>/cell.json`` says what the cell is (its setting, preset, data, minutes) and
``<out>/cells/<key>/seed_<n>.json`` holds one seed's result. A result is written to a temporary file
and renamed, so a sweep stopped at any moment leaves only whole results behind.
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
from typing import Any, Mapping


def digest(value: Any) -> str:
    """A stable hash of a JSON-able value (keys sorted), 16 hex digits."""
    text = json.dumps(value, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def file_digest(path: str) -> str:
    """sha256 of a file's bytes: a bag is known by its content, not its name or place."""
    h = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _write(path: str, value: Any) -> None:
    partial = path + ".partial"
    with open(partial, "w") as stream:
        json.dump(value, stream, indent=1, sort_keys=True)
        stream.write("\n")
    os.replace(partial, path)


class CellStore:
    def __init__(self, out_dir: str) -> None:
        self.root = os.path.join(out_dir, "cells")
        os.makedirs(self.root, exist_ok=True)

    def _dir(self, key: str) -> str:
        return os.path.join(self.root, key)

    def describe(self, key: str, cell: Mapping[str, Any]) -> None:
        os.makedirs(self._dir(key), exist_ok=True)
        path = os.path.join(self._dir(key), "cell.json")
        if not os.path.exists(path):
            _write(path, dict(cell))

    def finished(self, key: str, seed: int) -> dict | None:
        """The stored result of ``seed`` in cell ``key``, or None (an unreadable file counts as missing)."""
        path = os.path.join(self._dir(key), f"seed_{int(seed)}.json")
        try:
            with open(path) as stream:
                result = json.load(stream)
        except (OSError, ValueError):
            return None
        return result if isinstance(result, dict) and result.get("seed") == int(seed) else None

    def save(self, key: str, result: Mapping[str, Any]) -> None:
        os.makedirs(self._dir(key), exist_ok=True)
        _write(os.path.join(self._dir(key), f"seed_{int(result['seed'])}.json"), dict(result))


def read_cells(out_dir: str) -> list[tuple[dict, list[dict]]]:
    """Every cell described under ``out_dir`` (in key order) with its finished seeds' results (in file
    order): what the read-outs of a sweep, finished or still running, are computed from."""
    cells = []
    for cell_path in sorted(glob.glob(os.path.join(out_dir, "cells", "*", "cell.json"))):
        with open(cell_path) as stream:
            cell = json.load(stream)
        results = []
        for path in sorted(glob.glob(os.path.join(os.path.dirname(cell_path), "seed_*.json"))):
            with open(path) as stream:
                result = json.load(stream)
            results.append(result.get("result", result))  # a result stored inside its seed's record
        cells.append((cell, results))
    return cells
