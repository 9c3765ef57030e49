"""The one place a command's outcome becomes an exit code (standard library only).

=====  ==========================================================================
code   meaning
=====  ==========================================================================
0      ok
1      an unexpected exception: one line naming it, with a bug-report hint
2      bad input (:class:`~rrs.core.errors.RainError`), or a failed ``rrs validate`` check
3      the run worked but produced nothing (:class:`~rrs.core.errors.EmptyOutputError`)
130    SIGINT (Ctrl-C); the temporary output was removed
143    SIGTERM (``timeout``, SLURM, ``docker stop``); the temporary output was removed
=====  ==========================================================================

No traceback is printed unless ``RRS_TRACEBACK=1`` is set.
"""

from __future__ import annotations

import os
import sys
import traceback
from collections.abc import Callable
from typing import Any

from rrs.cli.signals import interrupts_as_exceptions
from rrs.core.errors import EmptyOutputError, Interrupted, RainError

OK, UNEXPECTED, BAD_INPUT, EMPTY_OUTPUT, SIGINT, SIGTERM = 0, 1, 2, 3, 130, 143
BUG_HINT = (
    "this is a bug in rrs: please report it with the command line "
    "(RRS_TRACEBACK=1 shows the traceback)"
)


def _say(command: str, text: str) -> None:
    print(f"rrs {command}: {text}", file=sys.stderr, flush=True)


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return f"{type(exc).__name__}: {text.splitlines()[0]}" if text else type(exc).__name__


def run_command(command: str, call: Callable[[], Any]) -> tuple[int, Any]:
    """Run ``call()`` with SIGINT/SIGTERM as exceptions; returns (exit code, its result)."""
    with interrupts_as_exceptions():
        try:
            return OK, call()
        except EmptyOutputError as exc:
            _say(command, f"nothing written: {exc}")
            return EMPTY_OUTPUT, None
        except RainError as exc:
            _say(command, f"error: {exc}")
            return BAD_INPUT, None
        except Interrupted as exc:
            _say(command, f"interrupted by {exc.name}; temporary output removed")
            return exc.exit_code, None
        except KeyboardInterrupt:
            _say(command, "interrupted by SIGINT; temporary output removed")
            return SIGINT, None
        except Exception as exc:  # the top-level handler: every other failure is a bug
            if os.environ.get("RRS_TRACEBACK"):
                traceback.print_exc()
            if isinstance(exc, OSError):
                _say(command, f"error: {_first_line(exc)}")
            else:
                _say(command, f"internal error: {_first_line(exc)}; {BUG_HINT}")
            return UNEXPECTED, None
