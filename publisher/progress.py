"""Progress reporting: library code announces stages; the CLI decides how (or whether) to show them.

:class:`Display` is silent and only records wall time and peak memory per stage; :class:`TerminalDisplay`
adds rich progress bars on a terminal; :class:`LineDisplay` writes one line when a stage starts and one
when it ends (elapsed time, peak memory), for logs and CI; :class:`JsonDisplay` writes the same as JSON
lines, with every step and note, for tools that drive a build. Stages are used as
``with display.stage("lods", total=5) as step:`` and call ``step()`` after each unit of work.
"""

from __future__ import annotations

import json
import resource
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

__all__ = ["StageTiming", "Display", "TerminalDisplay", "LineDisplay", "JsonDisplay", "peak_rss_bytes",
           "human_bytes"]


def peak_rss_bytes(who: int = resource.RUSAGE_SELF) -> int:
    """Peak resident memory of this process so far (``who`` RUSAGE_SELF), or of the largest of its
    finished child processes (RUSAGE_CHILDREN), in bytes (Linux reports KiB)."""
    peak = resource.getrusage(who).ru_maxrss
    return int(peak if sys.platform == "darwin" else peak * 1024)


@dataclass(frozen=True)
class StageTiming:
    """Wall time of one stage, the process's peak memory when it ended and the peak of the largest
    child process it had run by then (a stage's long library calls run in one: :mod:`publisher.child`)."""

    name: str
    seconds: float
    peak_rss: int
    child_peak_rss: int = 0

    def memory(self) -> str:
        """ "peak memory 1.2 GB" and, when a child process had more, its peak too."""
        text = f"peak memory {human_bytes(self.peak_rss)}"
        if self.child_peak_rss > self.peak_rss:
            text += f" (a child process {human_bytes(self.child_peak_rss)})"
        return text


class Display:
    """Silent display: records stage timings (used when not on a terminal, and by tests)."""

    def __init__(self) -> None:
        self.timings: list[StageTiming] = []
        self.notes: list[str] = []

    @contextmanager
    def stage(self, name: str, total: int | None = None) -> Iterator[Callable[[], None]]:
        start = time.perf_counter()
        with self._bar(name, total) as step:
            yield step
        timing = StageTiming(name, time.perf_counter() - start, peak_rss_bytes(),
                             peak_rss_bytes(resource.RUSAGE_CHILDREN))
        self.timings.append(timing)
        self._ended(timing)

    def note(self, text: str, data: dict | None = None) -> None:
        """A line of information for the user (the build's plan), kept in :attr:`notes` and shown;
        ``data`` the same as a JSON object, for the JSON display."""
        self.notes.append(text)
        self._noted(text, data)

    def _noted(self, text: str, data: dict | None) -> None:
        """Called with each note."""

    @contextmanager
    def _bar(self, name: str, total: int | None) -> Iterator[Callable[[], None]]:
        yield lambda: None

    def _ended(self, timing: StageTiming) -> None:
        """Called when a stage has ended (after its timing is recorded)."""


def human_bytes(n: int) -> str:
    """Bytes as "1.23 GB", "456 MB" or "789 kB" (powers of 1000)."""
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n} B"


class LineDisplay(Display):
    """One line on ``stream`` when a stage starts and one when it ends, with its wall time and the
    process's peak memory: what a log or a CI job shows, where bars would be noise."""

    def __init__(self, stream=None) -> None:
        super().__init__()
        self._stream = stream or sys.stderr

    def _say(self, text: str) -> None:
        print(f"publisher: {text}", file=self._stream, flush=True)

    @contextmanager
    def _bar(self, name: str, total: int | None) -> Iterator[Callable[[], None]]:
        self._say(f"{name}: started" + (f" ({total} steps)" if total else ""))
        yield lambda: None

    def _ended(self, timing: StageTiming) -> None:
        self._say(f"{timing.name}: done in {timing.seconds:.1f} s, {timing.memory()}")

    def _noted(self, text: str, data: dict | None) -> None:
        self._say(text)


class JsonDisplay(Display):
    """JSON lines on ``stream``: {"event": "start", "stage", "total"}, {"event": "step", "stage", "done",
    "total"} after each step, {"event": "end", "stage", "seconds", "peak_rss"}; "time" (seconds since
    the display was made) in each."""

    def __init__(self, stream=None) -> None:
        super().__init__()
        self._stream = stream or sys.stderr
        self._zero = time.perf_counter()

    def _event(self, **fields) -> None:
        fields["time"] = round(time.perf_counter() - self._zero, 3)
        print(json.dumps(fields), file=self._stream, flush=True)

    @contextmanager
    def _bar(self, name: str, total: int | None) -> Iterator[Callable[[], None]]:
        self._event(event="start", stage=name, total=total)
        done = 0

        def step() -> None:
            nonlocal done
            done += 1
            self._event(event="step", stage=name, done=done, total=total)

        yield step

    def _ended(self, timing: StageTiming) -> None:
        self._event(event="end", stage=timing.name, seconds=round(timing.seconds, 3), peak_rss=timing.peak_rss,
                    child_peak_rss=timing.child_peak_rss)

    def _noted(self, text: str, data: dict | None) -> None:
        self._event(event="note", text=text, **({"data": data} if data is not None else {}))


class TerminalDisplay(Display):
    """Rich progress bars on stderr, one per stage."""

    def __init__(self, stream=None) -> None:
        super().__init__()
        from rich.console import Console

        self._console = Console(file=stream or sys.stderr)

    def _noted(self, text: str, data: dict | None) -> None:
        self._console.print(text, markup=False, highlight=False)

    @contextmanager
    def _bar(self, name: str, total: int | None) -> Iterator[Callable[[], None]]:
        from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

        columns = [SpinnerColumn(), TextColumn("{task.description:<12}"), BarColumn(),
                   TextColumn("{task.completed}/{task.total}" if total else ""), TimeElapsedColumn()]
        with Progress(*columns, console=self._console, transient=False) as progress:
            task = progress.add_task(name, total=total)
            yield lambda: progress.advance(task)
            if total:
                progress.update(task, completed=total)
