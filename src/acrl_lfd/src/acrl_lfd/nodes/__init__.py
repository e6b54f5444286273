"""One module per ROS node of acrl_lfd: a class wiring the core to ROS, and main()."""

from __future__ import annotations

from typing import Callable

from std_srvs.srv import TriggerResponse


def save_reply(save: Callable[[], str], target: str, param: str) -> TriggerResponse:
    """The answer of a node's ~save service: where ``save`` wrote, or why nothing was written (the node's
    ``param`` naming no ``target``, or the write failed)."""
    if not target:
        return TriggerResponse(success=False, message=f"~{param} is not set")
    try:
        return TriggerResponse(success=True, message=f"saved {save()}")
    except OSError as error:
        return TriggerResponse(success=False, message=f"cannot save: {error}")
