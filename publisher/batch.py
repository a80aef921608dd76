"""``publisher build-all FOLDER -o OUT``: every project of a collection, each into ``OUT/<name>/``.

Projects are ``FOLDER/<name>/publisher.toml`` (one folder per object) and ``FOLDER/<name>.toml``.
Each build runs as its own ``python -m publisher build`` process, so a crash, a segfault in a native
library or running out of memory in one object never stops the others, and memory is returned
after each object. A pool of ``workers`` threads keeps that many builds running; with ``scheduler``
(a Dask distributed address) the same function runs on the cluster's workers instead, which need
this package installed and the collection's folder at the same path (a shared file system).

Resume: an object whose ``OUT/<name>/manifest.json`` is current (same heritage-publisher version,
same project file and inputs by sha256, same parameters, every output intact) is skipped.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import asdict, dataclass, field
from pathlib import Path

from . import __version__
from .errors import ConfigError, ExitStatus, PublisherError

__all__ = ["BuildOptions", "BatchItem", "BatchResult", "find_projects", "is_current", "build_one", "build_all",
           "dask_client"]


@dataclass(frozen=True)
class BuildOptions:
    """Command-line overrides applied to every project (None: the project file's own setting)."""

    threads: int | None = None
    pdf_engine: str | None = None
    budget: str | None = None
    bag: bool = False
    force: bool = False

    def argv(self) -> list[str]:
        out = []
        if self.threads:
            out += ["--threads", str(self.threads)]
        if self.pdf_engine:
            out += ["--pdf-engine", self.pdf_engine]
        if self.budget:
            out += ["--budget", self.budget]
        if self.bag:
            out.append("--bag")
        return out


@dataclass(frozen=True)
class BatchItem:
    """One object: ``status`` "built", "current" (skipped, manifest current) or "failed"; ``error``
    the build's one-line message; ``exit_code`` the build's."""

    name: str
    project: str
    output: str
    status: str
    seconds: float = 0.0
    files: int = 0
    error: str = ""
    exit_code: int = 0
    budget: str = ""


@dataclass(frozen=True)
class BatchResult:
    folder: str
    output: str
    items: list[BatchItem] = field(default_factory=list)
    scheduler: str | None = None

    @property
    def built(self) -> int:
        return sum(i.status == "built" for i in self.items)

    @property
    def current(self) -> int:
        return sum(i.status == "current" for i in self.items)

    @property
    def failed(self) -> int:
        return sum(i.status == "failed" for i in self.items)

    @property
    def exit_code(self) -> ExitStatus:
        return ExitStatus.STAGE_FAILED if self.failed else ExitStatus.SUCCESS

    def to_json(self) -> dict:
        return {**asdict(self), "built": self.built, "current": self.current, "failed": self.failed,
                "exit_code": self.exit_code}


def find_projects(folder: Path) -> list[tuple[str, Path]]:
    """(name, project file) of every project in ``folder``, by name."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ConfigError("not a folder of projects", path=folder)
    found: dict[str, Path] = {}
    for path in sorted(folder.glob("*/publisher.toml")) + sorted(folder.glob("*.toml")):
        name = path.parent.name if path.name == "publisher.toml" and path.parent != folder else path.stem
        if name in found:
            raise ConfigError(f"two projects are named {name!r}: {found[name]} and {path}", path=folder)
        found[name] = path
    if not found:
        raise ConfigError("no projects: expected <name>/publisher.toml or <name>.toml files", path=folder)
    return sorted(found.items())


def is_current(project_path: Path, out: Path, options: BuildOptions) -> bool:
    """Whether ``out`` holds a deliverable of ``project_path`` as it is now (see the module's doc)."""
    from .config import load_project
    from .manifest import file_entry, parameters, read_manifest
    from .verify import verify_folder

    try:
        doc = read_manifest(out)
        if doc.get("generator") != f"heritage-publisher {__version__}":
            return False
        if (doc.get("project") or {}).get("sha256") != file_entry(project_path, project_path.name)["sha256"]:
            return False
        project = load_project(project_path).with_overrides(
            threads=options.threads, pdf_engine=options.pdf_engine, budget=options.budget, bag=options.bag)
        wanted = parameters(project)
        budget = (doc.get("choices") or {}).get("budget")
        if budget:  # the budget chose these two; everything else must be as asked
            wanted["html"] = {**wanted["html"], "lods": budget["levels"], "texture_size": budget["texture_size"]}
        if wanted.get("up_axis") == "auto":  # the build recorded the axis it estimated from these inputs
            wanted["up_axis"] = (doc.get("parameters") or {}).get("up_axis")
        if doc.get("parameters") != json.loads(json.dumps(wanted)):
            return False
        listed = {entry["path"]: entry for entry in doc.get("inputs", [])}
        base = project.base_dir
        for path in project.input_paths():
            if os.path.relpath(os.path.abspath(path), os.path.abspath(base)).replace(os.sep, "/") not in listed:
                return False
        for name, entry in listed.items():
            if file_entry(base / name, name)["sha256"] != entry["sha256"]:
                return False
        return verify_folder(out).ok
    except (PublisherError, OSError, KeyError, TypeError, ValueError):
        return False


CONNECT_TIMEOUT = "20s"
"""How long ``--scheduler`` waits for the Dask scheduler to answer."""

_RUNNING: set[subprocess.Popen] = set()
_LOCK = threading.Lock()


def build_one(name: str, project: str, out: str, options: BuildOptions) -> BatchItem:
    """Build one object in a process of its own; never raises (a failure is an item with the error)."""
    start = time.monotonic()
    if not options.force and is_current(Path(project), Path(out), options):
        return BatchItem(name, project, out, "current")
    command = [sys.executable, "-m", "publisher", "build", project, "-o", out, "--json", "--quiet",
               *options.argv()]
    try:
        process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                   stdin=subprocess.DEVNULL, start_new_session=True)
    except OSError as exc:
        return BatchItem(name, project, out, "failed", error=f"cannot start a build: {exc}",
                         exit_code=ExitStatus.BUG)
    with _LOCK:
        _RUNNING.add(process)
    try:
        stdout, stderr = process.communicate()
    finally:
        with _LOCK:
            _RUNNING.discard(process)
    seconds = time.monotonic() - start
    if process.returncode != 0:
        lines = [ln for ln in stderr.splitlines() if ln.startswith("publisher: error") or "internal error" in ln]
        message = (lines or stderr.strip().splitlines()[-1:] or [f"exit code {process.returncode}"])[-1]
        message = message.removeprefix("publisher: error: ")
        if process.returncode < 0:
            message = f"killed by signal {-process.returncode}"
        return BatchItem(name, project, out, "failed", seconds, error=message, exit_code=process.returncode)
    try:
        result = json.loads(stdout)
    except json.JSONDecodeError:
        result = {}
    budget = (result.get("budget") or {}).get("reason", "")
    return BatchItem(name, project, out, "built", seconds, len(result.get("files", [])), budget=budget)


def _stop_running() -> None:
    """Interrupted: stop the builds under way (each removes its own temporary folder)."""
    with _LOCK:
        running = list(_RUNNING)
    for process in running:
        try:
            os.killpg(process.pid, signal.SIGTERM)
        except (ProcessLookupError, PermissionError):
            pass
    for process in running:
        try:
            process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            process.kill()


def build_all(folder: Path, out: Path, *, workers: int | None = None, scheduler: str | None = None,
              options: BuildOptions = BuildOptions(),
              report: Callable[[BatchItem, int, int], None] | None = None) -> BatchResult:
    """Build every project of ``folder`` into ``out/<name>/``; ``report(item, done, total)`` is called
    as each object finishes (in completion order). The result lists items in name order."""
    projects = find_projects(folder)
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        from .errors import OutputError

        raise OutputError(f"cannot create the output folder: {exc.strerror}", path=out) from None
    jobs = [(name, str(path.resolve()), str((out / name).resolve()), options) for name, path in projects]
    report = report or (lambda item, done, total: None)
    items: list[BatchItem] = []
    if scheduler:
        items = _on_dask(scheduler, jobs, report)
    else:
        workers = max(1, workers or min(len(jobs), os.cpu_count() or 1))
        pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="build")
        try:
            pending = {pool.submit(build_one, *job) for job in jobs}
            while pending:
                done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
                for future in done:
                    items.append(future.result())
                    report(items[-1], len(items), len(jobs))
        except BaseException:
            for future in pending:
                future.cancel()
            _stop_running()
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    return BatchResult(str(folder), str(out), sorted(items, key=lambda i: i.name), scheduler)


def dask_client(scheduler: str):
    """A ``distributed.Client`` connected to the scheduler at ``scheduler`` (not the default client);
    a :class:`ConfigError` naming ``--scheduler`` when the package is missing or nothing answers."""
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - a declared dependency
        raise ConfigError("needs the cluster extra (pip install 'heritage-publisher[cluster]')",
                          where="--scheduler") from None
    try:
        return Client(scheduler, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise ConfigError(f"cannot reach the Dask scheduler: {exc}", where="--scheduler") from None


def _on_dask(scheduler: str, jobs, report) -> list[BatchItem]:
    """The builds as tasks on a Dask distributed cluster (one task per object, retried never)."""
    client = dask_client(scheduler)
    from distributed import as_completed

    items: list[BatchItem] = []
    try:
        futures = [client.submit(build_one, *job, key=f"publisher-build-{job[0]}-{time.time_ns()}", pure=False)
                   for job in jobs]
        by_key = {f.key: job for f, job in zip(futures, jobs)}
        for future in as_completed(futures, loop=client.loop):
            try:
                item = future.result()
            except Exception as exc:  # the worker died: that object failed, the others go on
                name, project, output, _ = by_key[future.key]
                item = BatchItem(name, project, output, "failed", error=f"Dask worker: {type(exc).__name__}: {exc}",
                                 exit_code=ExitStatus.BUG)
            items.append(item)
            report(item, len(items), len(jobs))
    except BaseException:
        client.cancel(futures)
        raise
    finally:
        client.close()
    return items


def summary_table(result: BatchResult) -> list[list[str]]:
    """The end-of-run table: object, status, seconds, files, note (error, or what the budget chose)."""
    rows = [["object", "status", "time", "files", "note"]]
    for item in result.items:
        rows.append([item.name, item.status, f"{item.seconds:.1f} s" if item.status != "current" else "",
                     str(item.files) if item.files else "", item.error or item.budget])
    return rows
