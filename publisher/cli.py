"""The command line: ``publisher build | build-all | verify | inspect | init | segment | annotate | demo``.

Every command returns a result object; ``--json`` prints it as JSON, otherwise a short human summary.
Failures print one line ``publisher: error: <what and where>`` and exit with the error's code, one of
:class:`~publisher.errors.ExitStatus` (2 bad input or config, 3 a stage failed, 4 the output cannot be
written, 130 interrupted, 1 a bug); ``--traceback`` shows the Python traceback as well. A result with an
``exit_code`` sets the code itself: ``verify`` exits 5 when the folder differs from its manifest,
``build-all`` 3 when an object failed.
"""

from __future__ import annotations

import argparse
import json
import sys
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

from . import __version__
from .errors import ConfigError, ExitStatus, OutputError, PublisherError

__all__ = ["Environment", "main", "run"]


@dataclass
class Environment:
    """What the CLI touches in the outside world, injectable for tests."""

    stdout: TextIO = field(default_factory=lambda: sys.stdout)
    stderr: TextIO = field(default_factory=lambda: sys.stderr)
    is_terminal: bool | None = None

    def __post_init__(self) -> None:
        if self.is_terminal is None:
            self.is_terminal = bool(getattr(self.stderr, "isatty", lambda: False)())

    def display(self, quiet: bool, json_events: bool = False):
        """Progress on stderr: bars on a terminal, JSON lines with ``--json``, one line per stage start
        and end elsewhere (logs, CI), nothing with ``--quiet``."""
        from .progress import Display, JsonDisplay, LineDisplay, TerminalDisplay

        if quiet:
            return Display()
        if json_events:
            return JsonDisplay(self.stderr)
        return TerminalDisplay(self.stderr) if self.is_terminal else LineDisplay(self.stderr)


def _json_default(value):
    if hasattr(value, "to_json"):
        return value.to_json()
    if hasattr(value, "__dataclass_fields__"):
        from dataclasses import asdict

        return asdict(value)
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def _print_levels(env: Environment, rows, units: str) -> None:
    from .report import format_table

    table = format_table(rows, units)
    widths = [max(len(r[i]) for r in table) for i in range(len(table[0]))]
    for row in table:
        print("  ".join(c.rjust(w) if i > 1 else c.ljust(w) for i, (c, w) in enumerate(zip(row, widths))),
              file=env.stdout)


# -- commands ------------------------------------------------------------------------------------


def _check_output(out: Path, inputs: list[Path]) -> None:
    resolved = out.resolve()
    for path in inputs:
        path = path.resolve()
        if resolved == path or resolved in path.parents:
            raise OutputError("the output folder would replace an input", path=out)


def cmd_build(args, env: Environment):
    from .config import load_project
    from .pipeline import build

    project = load_project(args.project).with_overrides(
        threads=args.threads, pdf_engine=args.pdf_engine, budget=args.budget, bag=args.bag)
    _check_output(args.output, [Path(args.project), *project.input_paths()])
    result = build(project, args.output, env.display(args.quiet, args.json), project_path=str(args.project),
                   scheduler=args.scheduler)
    if not args.json:
        print(f"built {result.output}: {len(result.files)} files", file=env.stdout)
        if result.reconstruction:
            r = result.reconstruction
            print(f"reconstruction: {r['points']:,} points -> {r['trimmed_faces']:,} faces "
                  f"(Poisson {r['poisson_faces']:,}, trimmed at {r['trim_distance']:.4g}); "
                  f"{100 * r['far_area_fraction']:.3f} % of the area farther than 2 % of the diagonal "
                  "from every point", file=env.stdout)
        _print_levels(env, result.levels, project.units)
        if result.budget:
            print(f"budget: {result.budget['reason']}", file=env.stdout)
        if result.bag:
            print("packaged as a BagIt bag (payload under data/)", file=env.stdout)
        print(f"check it later with: publisher verify {result.output}", file=env.stdout)
    return result


def cmd_verify(args, env: Environment):
    from .verify import verify_folder

    result = verify_folder(args.folder)
    if not args.json:
        if result.ok:
            print(f"{result.folder}: ok, {result.checked} files match manifest.json"
                  + (" (and the bag is valid)" if result.bag else ""), file=env.stdout)
        else:
            print(f"{result.folder}: does NOT match its manifest", file=env.stdout)
            for label, names in (("missing", result.missing), ("changed", result.changed),
                                 ("not in the manifest", result.unexpected)):
                for name in names:
                    print(f"  {label}: {name}", file=env.stdout)
            if result.bag not in (None, "valid"):
                print(f"  bag: {result.bag}", file=env.stdout)
    return result


def cmd_build_all(args, env: Environment):
    from .batch import BuildOptions, build_all, summary_table

    options = BuildOptions(threads=args.threads, pdf_engine=args.pdf_engine, budget=args.budget, bag=args.bag,
                           force=args.force)

    def report(item, done, total):
        if args.quiet:
            return
        what = {"built": f"built in {item.seconds:.1f} s ({item.files} files)",
                "current": "current, skipped (its manifest matches the project and inputs)",
                "failed": f"FAILED: {item.error}"}[item.status]
        print(f"[{done}/{total}] {item.name}: {what}", file=env.stderr, flush=True)

    result = build_all(args.folder, args.output, workers=args.workers, scheduler=args.scheduler, options=options,
                       report=report)
    if not args.json:
        table = summary_table(result)
        widths = [max(len(row[i]) for row in table) for i in range(len(table[0]))]
        for row in table:
            print("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip(), file=env.stdout)
        print(f"{result.built} built, {result.current} current, {result.failed} failed -> {result.output}",
              file=env.stdout)
    return result


def cmd_inspect(args, env: Environment):
    from .inspect import inspect_file

    facts = inspect_file(args.file)
    if not args.json:
        print(f"{facts.path}: {facts.format} {facts.kind}, {facts.vertices:,} vertices, "
              f"{facts.faces:,} faces", file=env.stdout)
        print(f"  attributes: {', '.join(facts.attributes) or 'none'}", file=env.stdout)
        lo = ", ".join(f"{v:.6g}" for v in facts.bounds_min)
        hi = ", ".join(f"{v:.6g}" for v in facts.bounds_max)
        print(f"  bounds: ({lo}) .. ({hi}), diagonal {facts.diagonal:.6g}", file=env.stdout)
        print(f"  median point spacing: {facts.point_spacing:.4g}", file=env.stdout)
        if facts.topology is not None:
            t = facts.topology
            print(f"  {'watertight' if t.watertight else 'not watertight'}: {t.components} component(s), "
                  f"{t.holes} hole(s), {t.boundary_edges:,} boundary edges, "
                  f"{t.non_manifold_edges:,} non-manifold edges", file=env.stdout)
        if facts.texture_size:
            print(f"  texture: {facts.texture_size[0]} x {facts.texture_size[1]}", file=env.stdout)
    return facts


def cmd_init(args, env: Environment):
    import tomllib

    from .config import project_from_dict
    from .ingest import read_scan
    from .inspect import inspect_scan
    from .output import write_file
    from .starter import starter_toml

    out: Path = args.output
    if out.exists() and not args.force:
        raise OutputError("exists (use --force to replace it)", path=out)
    scan = read_scan(args.scan)  # once: a survey-size file is not read three times
    facts = inspect_scan(scan)
    text = starter_toml(facts, Path(args.scan), out, scan)
    project_from_dict(tomllib.loads(text), source=out, base_dir=out.resolve().parent)  # valid as written
    write_file(out, text.encode("utf-8"))
    if not args.json:
        print(f"wrote {out}: edit the [object] section, then run: publisher build {out} -o out",
              file=env.stdout)
    return {"project": str(out), "scan": facts}


def cmd_segment(args, env: Environment):
    from .config import load_project
    from .output import write_outputs
    from .segmentation.propose import run_proposal

    project = load_project(args.project)
    _check_output(args.output, [Path(args.project), *project.input_paths()])
    files, proposal = run_proposal(project, Path(args.project), env.display(args.quiet, args.json), args.method)
    write_outputs(args.output, files)
    if not args.json:
        print(f"wrote {args.output}: {len(proposal.parts)} parts by {proposal.method} "
              "(labelled.ply, segments.toml, preview.png)", file=env.stdout)
        for part in proposal.parts:
            plane = "" if part.normal is None else "  normal " + " ".join(f"{c:+.2f}" for c in part.normal)
            print(f"  {part.label:3d}  {100 * part.area_share:5.1f} %  {part.faces:>9,} faces{plane}",
                  file=env.stdout)
    return {"output": str(args.output), "proposal": {"method": proposal.method, "parts": proposal.parts}}


def cmd_annotate(args, env: Environment):
    from .annotate import annotated_surface, annotation_entry, check_one_place, entry_names, entry_toml, parse_point
    from .config import load_project

    check_one_place(args.at, args.segment, args.view)
    at = None if args.at is None else parse_point(args.at, "--at")
    project = load_project(args.project)
    entry_names(project, args.id, args.title, args.category)  # bad flags fail before the stages run
    surface = annotated_surface(project, Path(args.project), env.display(args.quiet, args.json))
    entry = annotation_entry(surface, at=at, segment=args.segment, view=args.view, id=args.id, title=args.title,
                             category=args.category)
    if not args.json:
        print(entry_toml(entry), end="", file=env.stdout)
    return entry


def cmd_demo(args, env: Environment):
    from .demo import run_demo

    result = run_demo(args.output, env.display(args.quiet, args.json), threads=args.threads, small=args.small)
    if not args.json:
        print(f"demo: built the sample column into {result.output}", file=env.stdout)
        _print_levels(env, result.levels, "m")
    return result


# -- parsing and the error boundary --------------------------------------------------------------


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="publisher", description=(
        "Turn reality-based 3D scans of cultural heritage into levels of detail, a 3D PDF report and "
        "an offline WebGL bundle."))
    top.add_argument("--version", action="version", version=f"heritage-publisher {__version__}")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--json", action="store_true",
                        help="print the result as JSON on stdout (and progress as JSON lines on stderr)")
    common.add_argument("--traceback", action="store_true", help="show the Python traceback on errors")
    common.add_argument("-q", "--quiet", action="store_true",
                        help="no progress (bars on a terminal, else a line per stage; JSON lines with --json)")
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("build", parents=[common], help="run the pipeline on a project file")
    p.add_argument("project", type=Path, help="the project file (publisher.toml)")
    p.add_argument("-o", "--output", type=Path, required=True, help="output folder (replaced whole)")
    p.add_argument("--threads", type=int, default=None, help="threads for Poisson (overrides the file)")
    p.add_argument("--pdf-engine", choices=["latex", "native", "auto"], default=None,
                   help="the PDF engine (overrides pdf.engine): media9 via TeX, or reportlab + pikepdf")
    p.add_argument("--budget", metavar="SIZE", default=None,
                   help="largest e-mail zip, e.g. 10MB (overrides budget.email): chooses the level and texture size")
    p.add_argument("--bag", action="store_true", help="write the output as a BagIt bag (outputs.bag)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="reconstruct the tiles on a Dask distributed cluster (e.g. tcp://host:8786)")
    p.set_defaults(func=cmd_build)

    p = sub.add_parser("build-all", parents=[common], help="build every project of a folder, in parallel")
    p.add_argument("folder", type=Path, help="a folder of <name>/publisher.toml or <name>.toml projects")
    p.add_argument("-o", "--output", type=Path, required=True, help="folder of the deliverables, one per object")
    p.add_argument("-j", "--workers", type=int, default=None, help="builds at a time (default: the cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="run the builds on a Dask distributed cluster (e.g. tcp://host:8786)")
    p.add_argument("--force", action="store_true", help="rebuild objects whose manifest is current")
    p.add_argument("--threads", type=int, default=None, help="threads for Poisson in each build")
    p.add_argument("--pdf-engine", choices=["latex", "native", "auto"], default=None)
    p.add_argument("--budget", metavar="SIZE", default=None, help="e-mail budget for every object")
    p.add_argument("--bag", action="store_true", help="write every deliverable as a BagIt bag")
    p.set_defaults(func=cmd_build_all)

    p = sub.add_parser("verify", parents=[common], help="check a deliverable folder against its manifest.json")
    p.add_argument("folder", type=Path)
    p.set_defaults(func=cmd_verify)

    p = sub.add_parser("inspect", parents=[common], help="describe a scan file")
    p.add_argument("file", type=Path)
    p.set_defaults(func=cmd_inspect)

    p = sub.add_parser("init", parents=[common], help="write a commented starter project file for a scan")
    p.add_argument("scan", type=Path)
    p.add_argument("-o", "--output", type=Path, default=Path("publisher.toml"))
    p.add_argument("--force", action="store_true", help="replace an existing project file")
    p.set_defaults(func=cmd_init)

    p = sub.add_parser("segment", parents=[common],
                       help="propose segments automatically (planes, regions or components) to name and edit")
    p.add_argument("project", type=Path)
    p.add_argument("--auto", action="store_true",
                   help="accepted for older scripts and ignored: proposals are the only mode (manual segments "
                        "are [[segments]] tables in the project file)")
    p.add_argument("--method", choices=["planes", "regions", "components"], default=None,
                   help="overrides segmentation.auto.method")
    p.add_argument("-o", "--output", type=Path, default=Path("segments-proposal"))
    p.set_defaults(func=cmd_segment)

    p = sub.add_parser("annotate", parents=[common],
                       help="print an [[annotations]] entry for a point put on the surface, to paste into the project")
    p.add_argument("project", type=Path, help="the project file (publisher.toml)")
    p.add_argument("--at", nargs=3, metavar=("X", "Y", "Z"), default=None,
                   help="a point in the scan's coordinates (absolute when georeferenced), moved onto the surface "
                        "(write negative numbers as decimals, -0.001, not -1e-3)")
    p.add_argument("--segment", metavar="ID", default=None, help="a segment's anchor point")
    p.add_argument("--view", metavar="ID", default=None,
                   help="where the ray from a view's camera through its centre meets the surface "
                        "([[views]] ids, default, front, back, left, right, top)")
    p.add_argument("--id", default=None, help="the annotation's id (default: a free annotation-<n>)")
    p.add_argument("--title", default=None, help="its title (default: a placeholder to edit)")
    p.add_argument("--category", default="", help="its category, e.g. damage, inscription, tool mark")
    p.set_defaults(func=cmd_annotate)

    p = sub.add_parser("demo", parents=[common], help="build the bundled sample column end to end")
    p.add_argument("-o", "--output", type=Path, required=True)
    p.add_argument("--threads", type=int, default=None, help="threads for Poisson")
    p.add_argument("--small", action="store_true",
                   help="a quick look: 60,000 points, Poisson depth 9, 1024 px textures")
    p.set_defaults(func=cmd_demo)
    return top


def _check_threads(args) -> None:
    threads = getattr(args, "threads", None)
    if threads is not None and not 1 <= threads <= 256:
        raise ConfigError(f"must be between 1 and 256, got {threads}", where="--threads")
    workers = getattr(args, "workers", None)
    if workers is not None and not 1 <= workers <= 1024:
        raise ConfigError(f"must be between 1 and 1024, got {workers}", where="--workers")


def run(argv: list[str] | None = None, env: Environment | None = None) -> ExitStatus:
    """Parse ``argv``, run the command, return the exit code (never raises for expected failures)."""
    env = env or Environment()
    try:
        args = parser().parse_args(argv)
    except SystemExit as exc:  # argparse printed its usage line
        return ExitStatus.BAD_INPUT if exc.code else ExitStatus.SUCCESS
    shown: set[str] = set()

    def show_warning(message, category, filename, lineno, file=None, line=None):
        text = str(message)
        if text not in shown:
            shown.add(text)
            print(f"publisher: warning: {text}", file=env.stderr)

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            warnings.showwarning = show_warning
            _check_threads(args)
            result = args.func(args, env)
        if args.json:
            json.dump(result, env.stdout, default=_json_default, indent=2, ensure_ascii=False)
            print(file=env.stdout)
        return ExitStatus(getattr(result, "exit_code", ExitStatus.SUCCESS))
    except PublisherError as exc:
        if args.traceback:
            traceback.print_exc(file=env.stderr)
        print(f"publisher: error: {exc}", file=env.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("publisher: interrupted; the previous output, if any, is untouched", file=env.stderr)
        return ExitStatus.INTERRUPTED
    except MemoryError:
        print("publisher: error: out of memory (try a lower reconstruct.depth or fewer points)",
              file=env.stderr)
        return ExitStatus.STAGE_FAILED
    except Exception as exc:  # a bug: say so, in one line unless asked
        if args.traceback:
            traceback.print_exc(file=env.stderr)
        print(f"publisher: internal error: {type(exc).__name__}: {exc} (rerun with --traceback and "
              "report it)", file=env.stderr)
        return ExitStatus.BUG


def _terminate(signum, frame):
    raise KeyboardInterrupt  # SIGTERM unwinds like Ctrl-C: staging folders are removed on the way out


def main() -> None:
    import signal

    signal.signal(signal.SIGTERM, _terminate)
    sys.exit(run())


if __name__ == "__main__":  # pragma: no cover
    main()
