"""``python -m feasplan``: the command line. A stop signal (Ctrl-C, SIGTERM) while the command
line itself is being imported is one line and exit code 130, as later on."""

import signal
import sys


def _stop(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


try:
    signal.signal(signal.SIGTERM, _stop)
    signal.signal(signal.SIGINT, signal.default_int_handler)  # even if the parent left it ignored
    from .cli import main
except KeyboardInterrupt:
    sys.stderr.write("feasplan: interrupted\n")
    sys.exit(130)
sys.exit(main())
