"""The command line's one error boundary: every failure becomes one line on stderr.

``error: <file/field/option>: <what is wrong> — <what to do>``, exit 2 for bad input and
1 for a failed run; with ``--json`` stdout carries ``{"error": {"type", "message"}}`` and
nothing else. An unexpected exception gets one line and "run with --debug for the
traceback"; ``--debug`` (anywhere on the command line, or WELDPLACE_DEBUG=1) adds it.
"""

from __future__ import annotations

import errno
import json
import sys
import traceback

import click

from weldplace.errors import WeldplaceError

EXIT_BAD_INPUT = 2
EXIT_FAILED = 1
EXIT_INTERRUPTED = 130
#: click ≥ 8.2 raises this for a group called without a command
_NO_ARGS = getattr(click.exceptions, "NoArgsIsHelpError", ())


def describe(exc: BaseException, command: str = "") -> tuple[str, str, int]:
    """``(type, one-line message, exit code)`` of an exception reaching the boundary
    while ``command`` ran (for the "see --help" hint of errors that give none)."""
    if isinstance(exc, WeldplaceError):
        hint = exc.hint or f"see 'weldplace {command} --help'".replace("  ", " ")
        return type(exc).__name__, _line(str(exc), hint), exc.exit_code
    if isinstance(exc, click.BadParameter):
        where = exc.param_hint
        if where is None and exc.param is not None:
            where = exc.param.get_error_hint(exc.ctx) if exc.ctx else exc.param.name
        if isinstance(where, list | tuple):
            where = " / ".join(where)
        where = str(where).replace('"', "").replace("'", "") if where else "argument"
        return "UsageError", _line(f"{where}: {exc.message}", _help_hint(exc.ctx)), 2
    if isinstance(exc, click.ClickException):
        ctx = getattr(exc, "ctx", None)
        return "UsageError", _line(exc.format_message(), _help_hint(ctx)), exc.exit_code
    if isinstance(exc, click.Abort | KeyboardInterrupt):
        return "Interrupted", "interrupted", EXIT_INTERRUPTED
    if isinstance(exc, MemoryError):
        return (
            "MemoryError",
            _line("out of memory", "use a coarser --spacing or a smaller population"),
            EXIT_FAILED,
        )
    if isinstance(exc, OSError) and exc.filename is not None:
        bad_path = exc.errno in (
            errno.ENOENT,
            errno.ENOTDIR,
            errno.EISDIR,
            errno.EACCES,
            errno.EEXIST,
            errno.EROFS,
            errno.EPERM,
        )
        return (
            type(exc).__name__,
            _line(
                f"{exc.filename}: {exc.strerror or exc}",
                "check that the path exists and is writable" if bad_path else "",
            ),
            EXIT_BAD_INPUT if bad_path else EXIT_FAILED,
        )
    text = " ".join(str(exc).split()) or "(no message)"
    return (
        type(exc).__name__,
        _line(f"unexpected {type(exc).__name__}: {text}", "run with --debug for the traceback"),
        EXIT_FAILED,
    )


def report(exc: BaseException, as_json: bool, debug: bool, command: str = "") -> int:
    """Print ``exc`` as one line (and, with ``--json``, as the JSON error object); return
    the exit code."""
    if isinstance(exc, _NO_ARGS) and exc.ctx is not None:  # a bare `weldplace`: its help
        click.echo(exc.ctx.get_help())
        return 0
    kind, message, code = describe(exc, command)
    if debug and not isinstance(exc, click.ClickException | click.Abort):
        traceback.print_exception(exc, file=sys.stderr)
    if as_json:
        sys.stdout.write(json.dumps({"error": {"type": kind, "message": message}}) + "\n")
    sys.stderr.write(f"error: {message}\n")
    return code


def _line(message: str, hint: str | None) -> str:
    message = " ".join(message.split())
    if hint:
        message = message.rstrip(".")
    hint = " ".join((hint or "").split())
    return f"{message} — {hint}" if hint and hint not in message else message


def _help_hint(ctx: click.Context | None) -> str:
    return f"see '{ctx.command_path} --help'" if ctx is not None else "see 'weldplace --help'"
