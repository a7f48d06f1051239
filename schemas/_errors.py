"""The one error rule every goslam command follows (CONTRACT.md section 2).

Each package has one root error (`MapperError`, `MapstoreError`, `PlannerError`, `QuerydError`, `RasterError`), all
derived from `GoslamError`; an error caused by what the user handed us (a file, a flag, a config, a request) also derives from the marker
`UserInputError`. `exit_code` turns any exception into the exit status of the command that raised it:
0 none, 2 bad input or usage, 1 anything else (an internal fault), 130 an interrupt.
"""
from __future__ import annotations

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130


class GoslamError(Exception):
    """Base of the packages' root errors: a failure the code anticipated and can describe in one line."""


class UserInputError(Exception):
    """Marker base: the user's input is wrong, so the command exits 2 with this one-line message."""


def is_user_input_error(exc: BaseException) -> bool:
    """True for errors the user can fix by changing their input (exit 2)."""
    return isinstance(exc, UserInputError)


def exit_code(exc: BaseException | None) -> int:
    """The exit status of a command that ended with `exc` (None: success)."""
    if exc is None:
        return EXIT_OK
    if isinstance(exc, KeyboardInterrupt):
        return EXIT_INTERRUPTED
    if isinstance(exc, SystemExit):
        code = exc.code
        return code if isinstance(code, int) else (EXIT_OK if code is None else EXIT_INTERNAL)
    return EXIT_BAD_INPUT if is_user_input_error(exc) else EXIT_INTERNAL


def one_line(exc: BaseException) -> str:
    """The message a command prints for `exc`: one line, never empty."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text


def report_error(exc: BaseException, *, prog: str, stderr=None) -> int:
    """What every goslam command does with the exception that ended it: print, then return its exit status.

    Bad input: `PROG: error: MESSAGE` on one line (exit 2). A failure the package anticipated (a root error that
    is not an input error): `PROG: internal error: MESSAGE` (exit 1). Anything else is a bug: one line naming the
    exception type, and its traceback when GOSLAM_DEBUG is set, to report it (exit 1). An interrupt exits 130; a
    closed stdout (`| head`) ends quietly with 0.
    """
    import sys
    import traceback

    stderr = stderr or sys.stderr
    code = exit_code(exc)
    if isinstance(exc, BrokenPipeError):
        # The reader went away (`mapper info --json | head`): nothing to say, and nothing to say it on. Point stdout
        # at /dev/null so the interpreter's final flush does not raise again (Python's documented recipe).
        import os

        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (OSError, ValueError, AttributeError):
            pass
        return EXIT_OK
    if isinstance(exc, KeyboardInterrupt):
        print(f"{prog}: interrupted", file=stderr)
    elif code == EXIT_BAD_INPUT:
        print(f"{prog}: error: {one_line(exc)}", file=stderr)
    elif isinstance(exc, (GoslamError, UserInputError)):
        print(f"{prog}: internal error: {one_line(exc)}", file=stderr)
    else:
        import os

        if os.environ.get("GOSLAM_DEBUG"):
            traceback.print_exception(exc, file=stderr)
        print(f"{prog}: internal error: {type(exc).__name__}: {one_line(exc)}", file=stderr)
    return code

