"""The one ``main()`` of every node: start, build the node, refuse to start with one exit status per cause.

A launch file tells its user why a required node died only through roslaunch's log, so a node that
cannot start says it once (one FATAL line naming the node) and exits with the status of the cause
(``bento_common.errors``): ``EXIT_BAD_CONFIG`` when the configuration must be fixed,
``EXIT_STARTUP_FAILED`` when it is valid but the hardware it names is not there. Anything else is a bug
and keeps its traceback.
"""

from __future__ import annotations

from typing import Any, Callable, Iterable

import rospy

from bento_common.errors import exit_status


def run_node(name: str, factory: Callable[[], Any], errors: Iterable[type] = (),
             startup_errors: Iterable[type] = ()) -> None:
    """``rospy.init_node(name)``, ``factory()``, then spin until shutdown.

    ``errors`` and ``startup_errors`` name the node's own exception types for each cause, as
    :func:`bento_common.errors.exit_status` reads them.
    """
    errors, startup_errors = tuple(errors), tuple(startup_errors)
    rospy.init_node(name)
    try:
        factory()
    except Exception as error:
        status = exit_status(error, errors, startup_errors)
        if status is None:
            raise
        rospy.logfatal("%s: refusing to start: %s", name, error)
        raise SystemExit(status) from None
    rospy.spin()
