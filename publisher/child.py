"""Long library calls in a child process, so Ctrl-C and SIGTERM stop a build within moments.

A pymeshlab filter (screened Poisson, normals, decimation) holds the interpreter until it returns, which
on a survey-size cloud is many minutes: a signal handler in the same process cannot run before then.
:func:`run_in_child` runs such a call in a fresh interpreter (``python -m publisher.child``: no
inherited OpenMP or numba state, and the caller's main script is not imported again) and waits for it
in short polls, so the parent's KeyboardInterrupt (Ctrl-C, or
SIGTERM, which ``publisher.cli`` turns into one) arrives at once; the child is then killed and the
interrupt goes on unwinding (staging folders are removed, the previous output stays as it was).

The call and its arguments travel by pickle: give it a module-level function and plain values (numpy
arrays, frozen dataclasses). A :class:`~publisher.errors.PublisherError` raised in the child is raised
again in the parent with its message and place; a child killed from outside (the kernel's OOM killer)
is a :class:`~publisher.errors.StageError` naming the signal.
"""

from __future__ import annotations

import os
import pickle
import signal
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from .errors import PublisherError, StageError

__all__ = ["run_in_child", "POLL_SECONDS"]

T = TypeVar("T")
POLL_SECONDS = 0.2
"""How often the parent looks up from waiting (an interrupt is handled at the latest after this)."""


def run_in_child(function: Callable[..., T], *args, what: str = "stage", **kwargs) -> T:
    """``function(*args, **kwargs)`` computed in a child process; ``what`` names it in errors."""
    with tempfile.TemporaryDirectory(prefix="publisher-child-") as folder:
        result = Path(folder) / "result.pickle"
        process = subprocess.Popen([sys.executable, "-m", "publisher.child", str(result)], stdin=subprocess.PIPE,
                                   env={**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)})
        try:
            with process.stdin:  # streamed: large arrays go to the pipe from their own memory, not a copy
                pickle.dump((function, args, kwargs), process.stdin, protocol=pickle.HIGHEST_PROTOCOL)
            while True:
                try:
                    process.wait(POLL_SECONDS)
                    break
                except subprocess.TimeoutExpired:
                    continue
        except BrokenPipeError:
            process.wait()
        finally:
            if process.poll() is None:
                process.kill()
                process.wait()
        outcome = None
        if process.returncode == 0 and result.exists() and result.stat().st_size:
            with result.open("rb") as file:  # read into the arrays themselves, not through a bytes copy
                outcome = pickle.load(file)
    if outcome is None:
        code = process.returncode
        name = signal.Signals(-code).name if code < 0 else f"exit code {code}"
        hint = " (out of memory?)" if code == -signal.SIGKILL else ""
        raise StageError(f"the {what} process ended without a result: {name}{hint}", where=what)
    status, value = outcome
    if status == "ok":
        return value
    if status == "error":
        kind, message, path, where = value
        from . import errors

        raise getattr(errors, kind, StageError)(message, path=path, where=where)
    raise RuntimeError(f"{what} failed in its child process: {value}")


def _serve(result: Path) -> None:
    """The child's side: read the call from stdin, write (status, value) to ``result``, whatever happens."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides; the child is killed, not interrupted
    try:
        function, args, kwargs = pickle.load(sys.stdin.buffer)
        outcome = ("ok", function(*args, **kwargs))
    except PublisherError as exc:
        outcome = ("error", (type(exc).__name__, exc.message, exc.path, exc.where))
    except MemoryError:
        outcome = ("error", ("StageError", "out of memory", None, None))
    except BaseException as exc:  # noqa: BLE001 - a bug in the child: the parent reports it
        outcome = ("bug", f"{type(exc).__name__}: {exc}")
    with result.open("wb") as file:
        pickle.dump(outcome, file, protocol=pickle.HIGHEST_PROTOCOL)


if __name__ == "__main__":
    _serve(Path(sys.argv[1]))
