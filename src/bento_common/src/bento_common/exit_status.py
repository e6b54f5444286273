"""Exit statuses of the stack's nodes and offline checks, so a script can tell why a start failed.

roslaunch itself exits 0 when a required node dies; its log names the node's status
("process has died [pid ..., exit code 2, ...]"), and an offline check gives the same answer.
"""

EXIT_BAD_CONFIG = 2  # the configuration is invalid: fix the file (every problem is listed)
EXIT_STARTUP_FAILED = 3  # the configuration is valid but the hardware is not there as configured
