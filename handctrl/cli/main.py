"""The entry point of the ``handctrl`` command line (also ``python -m handctrl``).

Exit codes: 0 success; 1 the answer is negative (no admissible forces, no compatible gain, the
simulation diverged or slipped against the prediction, a budget missed); 2 bad input (a file, a
field, an argument, an output path) or a missing optional part (headless Chromium, MuJoCo: the
message gives the install command); 3 a failure of handctrl or of a solver. Every error is ONE
line on stderr naming what to fix (the file, the field and its line for a scenario); only an
unexpected internal error (a bug: please report it) prints a traceback.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from handctrl.cli.output import say
from handctrl.cli.parser import build_parser
from handctrl.errors import (
    BrowserError,
    GraspError,
    HandctrlError,
    MujocoUnavailableError,
    SolverError,
)

__all__ = ["main", "one_line"]


def one_line(text: str) -> str:
    """``text`` on one line (its lines joined by " | ", runs of spaces collapsed)."""
    lines = [" ".join(part.split()) for part in str(text).splitlines()]
    return " | ".join(line for line in lines if line)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``handctrl`` console script; returns the exit code."""
    args = build_parser().parse_args(argv)
    name = f"handctrl {args.command}"
    try:
        return int(args.func(args))
    except (GraspError, MujocoUnavailableError) as exc:  # bad input, or a missing part
        say(f"{name}: error: {one_line(str(exc))}", file=sys.stderr)
        return 2
    except SolverError as exc:
        say(
            f"{name}: solver failure: {one_line(str(exc))} (another --solver may answer)",
            file=sys.stderr,
        )
        return 3
    except BrowserError as exc:
        say(f"{name}: browser failure: {one_line(str(exc))}", file=sys.stderr)
        return 3
    except HandctrlError as exc:  # a negative answer raised as an exception (strict)
        say(f"{name}: {type(exc).__name__}: {one_line(str(exc))}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # the reader closed the pipe (`| head`): not an error
        return 0
    except OSError as exc:  # a file that cannot be read or written
        where = f"{exc.filename}: " if exc.filename else ""
        say(f"{name}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        say(f"{name}: interrupted", file=sys.stderr)
        return 130
    except Exception:  # an internal error: show everything, distinct exit code
        import traceback

        traceback.print_exc()
        say(f"{name}: internal error (a bug in handctrl: please report it)", file=sys.stderr)
        return 3


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
