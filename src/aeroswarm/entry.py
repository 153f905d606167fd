"""The ``aeroswarm`` console script's first lines: a Ctrl-C from the very start ends the
command quietly.

Python turns a Ctrl-C into a ``KeyboardInterrupt`` traceback wherever it lands, and the
command's own handlers (see ``cli_run``) exist only once its imports are done. Until a
command installs them, and in the commands that install none, Ctrl-C ends the process
with exit code 130 and no traceback. SIGTERM needs nothing here: its default ends the
process without a word (143).
"""

from __future__ import annotations

import signal


def _exit_quietly(signum: int, frame: object) -> None:
    raise SystemExit(128 + signum)


def main() -> None:
    """Install the quiet Ctrl-C, then import and run the command line."""
    signal.signal(signal.SIGINT, _exit_quietly)
    from aeroswarm.cli import main as cli_main

    cli_main()
