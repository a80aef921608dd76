"""``python -m u3d dump FILE``: list the blocks of a U3D file and their decoded fields, then what
the file decodes to (exit code 2, and one line on stderr, when it cannot be read or decoded).
``python -m u3d warm``: compile every kernel into the cache (:mod:`u3d.cache`), one line per step."""

from __future__ import annotations

import argparse
import sys

from .dump import dump_lines, summary_lines
from .errors import U3DError


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m u3d", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    dump = sub.add_parser("dump", help="list blocks and decoded fields")
    dump.add_argument("file")
    warm = sub.add_parser("warm", help="compile every kernel into the cache")
    warm.add_argument("-q", "--quiet", action="store_true", help="print only the total")
    args = parser.parse_args(argv)
    if args.command == "warm":
        from .cache import cache_dir
        from .warm import warm as run

        total = run(None if args.quiet else lambda line: sys.stdout.write(line + "\n"))
        sys.stdout.write(f"u3d kernels ready in {cache_dir()} ({total:.1f} s)\n")
        return 0
    try:
        with open(args.file, "rb") as fh:
            data = fh.read()
        for line in dump_lines(data):
            sys.stdout.write(line + "\n")
        for line in summary_lines(data):
            sys.stdout.write(line + "\n")
    except (OSError, U3DError) as exc:
        sys.stderr.write(f"u3d: error: {args.file}: {exc}\n")
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
