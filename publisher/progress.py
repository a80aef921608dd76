"""Progress reporting: library code announces stages; the CLI decides how (or whether) to show them.

:class:`Display` is silent and only records wall time and peak memory per stage; :class:`TerminalDisplay`
adds rich progress bars on a terminal. Stages are used as ``with display.stage("lods", total=5) as step:``
and call ``step()`` after each unit of work.
"""

from __future__ import annotations

import resource
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

__all__ = ["StageTiming", "Display", "TerminalDisplay", "peak_rss_bytes"]


def peak_rss_bytes() -> int:
    """Peak resident memory of this process so far, in bytes (Linux reports KiB)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return int(peak if sys.platform == "darwin" else peak * 1024)


@dataclass(frozen=True)
class StageTiming:
    """Wall time of one stage and the process's peak memory when it ended."""

    name: str
    seconds: float
    peak_rss: int


class Display:
    """Silent display: records stage timings (used when not on a terminal, and by tests)."""

    def __init__(self) -> None:
        self.timings: list[StageTiming] = []

    @contextmanager
    def stage(self, name: str, total: int | None = None) -> Iterator[Callable[[], None]]:
        start = time.perf_counter()
        with self._bar(name, total) as step:
            yield step
        self.timings.append(StageTiming(name, time.perf_counter() - start, peak_rss_bytes()))

    @contextmanager
    def _bar(self, name: str, total: int | None) -> Iterator[Callable[[], None]]:
        yield lambda: None


class TerminalDisplay(Display):
    """Rich progress bars on stderr, one per stage."""

    def __init__(self, stream=None) -> None:
        super().__init__()
        from rich.console import Console

        self._console = Console(file=stream or sys.stderr)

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
