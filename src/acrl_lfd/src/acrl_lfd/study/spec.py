"""What a parameter study runs: its spec (YAML and/or command line), checked, and expanded into cells.

A spec names a base preset of ``config/learning.yaml``, the parameters to vary (dotted paths into the
preset, ``acrl.alpha_mu`` or ``tiles.levels``) with their values (grid) or distributions (random search),
the seeds, the training bags (each entry one training set: a bag or a list of bags played in order), an
optional held-out bag and the simulated minutes. A *cell* is one setting of the parameters on one training
set; every cell runs all the seeds. Each cell is keyed by a hash of everything that decides its result
(the resolved preset, the data's content, the pipeline configuration, the minutes), so a re-run finds the
cells it has already finished whatever order or spec produced them.
"""

from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass, field
from typing import Any, Iterator, Mapping, Sequence

import numpy as np

from acrl_lfd.config import check_config
from acrl_lfd.learning.presets import load_preset
from acrl_lfd.schemas import PRESET_SCHEMA
from bento_common.validation import (
    NAME,
    NON_NEGATIVE_INT,
    POSITIVE,
    POSITIVE_INT,
    ConfigError,
    Problem,
    check,
    read_yaml_mapping,
)

SEARCHES = ("grid", "random")
DISTRIBUTIONS = ("uniform", "log_uniform", "choice")

_BAGS = {"anyOf": [NAME, {"type": "array", "items": NAME, "minItems": 1}],
         "message": "must be a bag path or a list of bag paths, got {value!r}"}
_DISTRIBUTION = {
    "type": "object", "minProperties": 1, "maxProperties": 1,
    "properties": {
        "uniform": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
        "log_uniform": {"type": "array", "items": POSITIVE, "minItems": 2, "maxItems": 2},
        "choice": {"type": "array", "minItems": 1},
    },
    "additionalProperties": False,
    "message": "must be one of {{uniform: [lo, hi]}}, {{log_uniform: [lo, hi]}}, {{choice: [...]}}, "
               "got {value!r}",
}

SPEC_SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "required": ["preset", "train", "parameters"],
    "properties": {
        "preset": NAME,
        "parameters": {
            "type": "object",
            "minProperties": 1,
            "additionalProperties": {
                "anyOf": [{"type": "array", "minItems": 1}, _DISTRIBUTION],
                "message": "must be a list of values or a distribution, got {value!r}",
            },
        },
        "search": {"enum": list(SEARCHES)},
        "samples": POSITIVE_INT,
        "sampler_seed": NON_NEGATIVE_INT,
        "seeds": {"anyOf": [POSITIVE_INT, {"type": "array", "items": NON_NEGATIVE_INT,
                                           "minItems": 1, "uniqueItems": True}],
                  "message": "must be a count or a list of distinct seeds, got {value!r}"},
        "first_seed": NON_NEGATIVE_INT,
        "train": {"type": "array", "items": _BAGS, "minItems": 1},
        "test": {"anyOf": [NAME, {"type": "null"}]},
        "minutes": POSITIVE,
        "config": {"anyOf": [NAME, {"type": "null"}]},
        "batch": POSITIVE_INT,
    },
}

DEFAULTS = {"search": "grid", "seeds": 10, "first_seed": 0, "sampler_seed": 0, "test": None,
            "minutes": 45.0, "config": None, "batch": 10}


def _lookup(preset: Mapping[str, Any], path: str) -> tuple[bool, Any]:
    node: Any = preset
    for part in path.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return False, None
        node = node[part]
    return True, node


def _settable(preset: Mapping[str, Any]) -> list[str]:
    """The preset's own keys and the optional ones its sections may take (a step-size schedule on study 1)."""
    keys = set()
    for section in ("tiles", "acrl"):
        if section in preset:
            known = PRESET_SCHEMA["properties"][section]["properties"]
            keys.update(f"{section}.{key}" for key in (*preset[section], *known))
    return sorted(keys)


def _spec_rules(base: Mapping[str, Any] | None) -> Any:
    def rules(data: Any) -> Iterator[Problem]:
        if not isinstance(data, Mapping):
            return
        search = data.get("search", DEFAULTS["search"])
        for name, values in (data.get("parameters") or {}).items():
            where = ("parameters", name)
            settable = base is None or name in _settable(base) or _lookup(base, name)[0]
            if not settable or not name.startswith(("tiles.", "acrl.")):
                known = ", ".join(_settable(base)) if base is not None else "tiles.* and acrl.* keys"
                yield Problem(where, f"{name!r} is not a parameter of the preset (known: {known})")
            if search == "grid" and isinstance(values, Mapping):
                yield Problem(where, "a grid takes a list of values; distributions are for search: random")
            if isinstance(values, Mapping):
                lo_hi = values.get("uniform") or values.get("log_uniform")
                if isinstance(lo_hi, list) and len(lo_hi) == 2 and not lo_hi[0] < lo_hi[1]:
                    yield Problem(where, f"the low end must be below the high end, got {lo_hi!r}")
        if search == "random" and "samples" not in data:
            yield Problem(("samples",), "a random search needs samples (how many settings to draw)")
        if search == "grid" and "samples" in data:
            yield Problem(("samples",), "samples is for search: random")

    return rules


@dataclass
class Spec:
    """A checked spec with its defaults filled in."""

    preset: str
    parameters: dict
    train: list  # of lists of bag paths
    search: str = "grid"
    samples: int | None = None
    sampler_seed: int = 0
    seeds: list = field(default_factory=list)
    test: str | None = None
    minutes: float = 45.0
    config: str | None = None
    batch: int = 10

    def to_dict(self) -> dict:
        return {"preset": self.preset, "parameters": copy.deepcopy(self.parameters), "train": self.train,
                "search": self.search, "samples": self.samples, "sampler_seed": self.sampler_seed,
                "seeds": self.seeds, "test": self.test, "minutes": self.minutes, "config": self.config,
                "batch": self.batch}


def check_spec(data: Mapping[str, Any], source: str = "sweep spec") -> Spec:
    """The spec, or a ConfigError that lists every problem (key by key) of ``data``."""
    check(data, SPEC_SCHEMA, [_spec_rules(None)], source=source, what="sweep spec")
    try:
        base = load_preset(str(data["preset"]))
    except KeyError as error:
        raise ConfigError([f"preset: {error.args[0]}"], source, "sweep spec") from error
    check(data, SPEC_SCHEMA, [_spec_rules(base)], source=source, what="sweep spec")
    merged = {**DEFAULTS, **data}
    seeds = merged["seeds"]
    seeds = list(range(merged["first_seed"], merged["first_seed"] + seeds)) if isinstance(seeds, int) \
        else [int(s) for s in seeds]
    train = [[bags] if isinstance(bags, str) else list(bags) for bags in merged["train"]]
    spec = Spec(preset=str(merged["preset"]), parameters=dict(merged["parameters"]), train=train,
                search=merged["search"], samples=merged.get("samples"),
                sampler_seed=int(merged["sampler_seed"]), seeds=seeds, test=merged["test"],
                minutes=float(merged["minutes"]), config=merged["config"], batch=int(merged["batch"]))
    # every setting must make a valid preset: check them all now, not when a worker builds it
    problems = []
    for setting in settings(spec):
        try:
            resolved_preset(spec.preset, setting)
        except ConfigError as error:
            problems.extend(f"{describe_setting(setting)}: {p}" for p in error.problems)
    if problems:
        raise ConfigError(problems, source, "sweep spec")
    return spec


def read_spec(path: str, overrides: Mapping[str, Any] | None = None) -> Spec:
    """A spec file with ``overrides`` (from the command line) merged over it, checked."""
    data = read_yaml_mapping(path, "sweep spec") if path else {}
    merged = dict(data)
    for key, value in (overrides or {}).items():
        if key == "parameters":
            merged["parameters"] = {**(merged.get("parameters") or {}), **value}
        else:
            merged[key] = value
    return check_spec(merged, path or "the command line")


def _draw(rng: np.random.Generator, distribution: Any) -> Any:
    if not isinstance(distribution, Mapping):  # a list: one of its values
        return copy.deepcopy(distribution[int(rng.integers(len(distribution)))])
    (kind, arg), = distribution.items()
    if kind == "uniform":
        return float(rng.uniform(arg[0], arg[1]))
    if kind == "log_uniform":
        return float(math.exp(rng.uniform(math.log(arg[0]), math.log(arg[1]))))
    return copy.deepcopy(arg[int(rng.integers(len(arg)))])


def settings(spec: Spec) -> list[dict]:
    """Every setting of the parameters: the grid's product, or ``samples`` random draws, in order."""
    names = list(spec.parameters)
    if spec.search == "grid":
        return [dict(zip(names, copy.deepcopy(values)))
                for values in itertools.product(*(spec.parameters[n] for n in names))]
    rng = np.random.default_rng(spec.sampler_seed)
    return [{n: _draw(rng, spec.parameters[n]) for n in names} for _ in range(int(spec.samples or 0))]


def resolved_preset(name: str, setting: Mapping[str, Any]) -> dict:
    """Preset ``name`` with ``setting``'s values at their dotted paths, checked like learning.yaml's."""
    preset = load_preset(name)
    for path, value in setting.items():
        *parents, leaf = path.split(".")
        node = preset
        for part in parents:
            node = node[part]
        node[leaf] = copy.deepcopy(value)
    stored = {k: v for k, v in preset.items() if k != "name"}
    check_config("learning.yaml", {name: stored}, f"preset {name} with {describe_setting(setting)}")
    return preset


def describe_setting(setting: Mapping[str, Any]) -> str:
    return ", ".join(f"{k}={v!r}" for k, v in setting.items())


def batches(seeds: Sequence[int], size: int) -> list[list[int]]:
    """The seeds in lockstep batches of at most ``size``."""
    return [list(seeds[i : i + size]) for i in range(0, len(seeds), max(1, int(size)))]
