"""bento_launch: roslaunch that exits with the status of the required node that ended the launch.

roslaunch exits 0 when a required node dies, so a script cannot see a driver that refused to start.
``bento_launch PKG FILE [args...]`` runs ``roslaunch PKG FILE [args...]`` with its output passed
through, and exits with the required node's exit status when one ended the launch (2: a bad
configuration, 3: the hardware is not there as configured; 128+N: killed by signal N), naming the node
on stderr; otherwise with roslaunch's own status. SIGINT and SIGTERM stop the launch as Ctrl-C does.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from typing import Sequence

from bento_common.launcher import RequiredWatcher, exit_status_of

USAGE = "usage: bento_launch PACKAGE FILE.launch [arg:=value ...]   (roslaunch's arguments and options)"


def run(args: Sequence[str], out=None, err=None) -> int:
    out = out or sys.stdout.buffer
    err = err or sys.stderr
    env = dict(os.environ, PYTHONUNBUFFERED="1")  # roslaunch's lines as they come, not at its end
    # roslaunch in a session of its own: a Ctrl-C in the terminal reaches it once, through stop()
    proc = subprocess.Popen(["roslaunch", *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                            start_new_session=True)

    def stop(_signum: int, _frame: object) -> None:
        proc.send_signal(signal.SIGINT)  # roslaunch's clean shutdown

    previous = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    watcher = RequiredWatcher()
    try:
        assert proc.stdout is not None
        for raw in iter(proc.stdout.readline, b""):
            out.write(raw)
            out.flush()
            watcher.feed(raw.decode(errors="replace"))
        status = proc.wait()
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    if watcher.ended is None:
        return status
    node, pid, code = watcher.ended
    print(f"bento_launch: required node {node} (pid {pid}) ended the launch with exit code {code}",
          file=err)
    return exit_status_of(code)


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        print(USAGE, file=sys.stderr if not args else sys.stdout)
        return 0 if args else 2
    return run(args)
