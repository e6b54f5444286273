"""A mapping's channels as dynamic_reconfigure slots: parameter ``ch<i>_<setting>`` is channel i's setting.

Both mappings are tuned online the same way. The preset gives the start values, not the generated
defaults; a request that would make a channel invalid is refused for that channel alone, and the values
really in force are written back into the request, so rqt_reconfigure shows what drives the arm.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Mapping, MutableMapping

from bento_common.validation import ConfigError


@dataclass(frozen=True)
class ChannelSlots:
    """The tunable settings of one channel, and how the mapping names and retunes a channel.

    ``settings`` pairs each parameter suffix with the channel attribute it holds, which is also the
    keyword of the mapping's ``set_channel(index, **values)``; ``label`` is the attribute that names a
    channel in a refusal.
    """

    settings: tuple[tuple[str, str], ...]
    label: str

    def count(self, defaults: Mapping[str, Any]) -> int:
        """How many slots the generated config has (one more than the highest ``ch<i>_`` parameter)."""
        suffixes = "|".join(re.escape(suffix) for suffix, _ in self.settings)
        pattern = re.compile(rf"^ch(\d+)_({suffixes})$")
        slots = {int(m.group(1)) for m in (pattern.match(k) for k in defaults) if m}
        return max(slots) + 1 if slots else 0

    def values(self, mapping: Any, slots: int) -> dict[str, float]:
        """The mapping's current channel settings as parameters, e.g. ``ch0_gain``."""
        return {f"ch{i}_{suffix}": getattr(channel, attribute)
                for i, channel in enumerate(mapping.channels[:slots]) for suffix, attribute in self.settings}

    def apply(self, mapping: Any, config: MutableMapping[str, Any],
              slots: int) -> tuple[MutableMapping[str, Any], list[str]]:
        """Apply a request to ``mapping``: (the request, updated in place with what is in force, refusals)."""
        errors = []
        for i, channel in enumerate(mapping.channels[:slots]):
            keys = {attribute: f"ch{i}_{suffix}" for suffix, attribute in self.settings}
            if not all(key in config for key in keys.values()):
                continue
            try:
                mapping.set_channel(i, **{attribute: float(config[key]) for attribute, key in keys.items()})
            except ConfigError as error:
                errors.append(f"slot {i} ({getattr(channel, self.label)}): {error}; kept the previous values")
            current = mapping.channels[i]
            for attribute, key in keys.items():
                config[key] = getattr(current, attribute)
        return config, errors
