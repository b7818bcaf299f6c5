"""The ``asm`` command-line program.

Subcommands are added as the experiments land; each prints a one-line error and exits with a
non-zero code on bad input instead of a traceback.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


class CLIError(Exception):
    """A user error reported as one line on stderr (exit code 2)."""


def _output_dir(path: str) -> Path:
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".asm_write_test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise CLIError(f"--out: cannot write to {str(out)!r}: {exc.strerror or exc}") from exc
    return out


def _cmd_demo(args: argparse.Namespace) -> int:
    from sim.demos import dmp_demo

    out = _output_dir(args.out)
    dmp_demo.run(out, quiet=args.quiet)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="asm",
        description="Associative skill memories: learned sensory models and force-coupled DMPs.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="run the end-to-end demonstration on built-in defaults")
    demo.add_argument("--out", default="asm_output", help="output folder for figures and tables")
    demo.add_argument("--quiet", action="store_true", help="print nothing but errors")
    demo.set_defaults(func=_cmd_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except CLIError as exc:
        print(f"asm {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:
        print(f"asm {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
