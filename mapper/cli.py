"""`mapper` command line: a thin argparse shell over typed functions (see CONTRACT.md section 2).

Exit status: 0 ok, 2 bad usage or bad input (one-line reason on stderr), 1 internal failure.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ._errors import MapperError, InputError


def _add_topic_flags(p: argparse.ArgumentParser) -> None:
    from .ingest import Topics

    defaults = Topics()
    for name in Topics.__dataclass_fields__:
        p.add_argument(f"--{name.replace('_', '-')}-topic", dest=f"topic_{name}", default=getattr(defaults, name),
                       metavar="TOPIC", help=f"(default {getattr(defaults, name)})")


def topics_from_args(args: argparse.Namespace):
    from .ingest import Topics

    return Topics(**{name: getattr(args, f"topic_{name}") for name in Topics.__dataclass_fields__})


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mapper", description="Build goslam maps from ROS 2 MCAP RGB-D logs.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("simulate", help="render a procedural indoor scene to a contract log")
    p.add_argument("--scene", required=True, help="office, living or bedroom")
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--frames", type=int, default=300)
    p.add_argument("--width", type=int, default=160)
    p.add_argument("--height", type=int, default=120)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--depth-noise", action="store_true", help="Kinect-like depth noise and holes")
    p.add_argument("--color-format", default="rgb8", choices=["rgb8", "bgr8", "jpeg", "png"])

    p = sub.add_parser("import", help="convert a dataset folder to a contract log")
    p.add_argument("format", choices=["tum", "replica"])
    p.add_argument("src_dir", type=Path)
    p.add_argument("--out", required=True, type=Path)

    p = sub.add_parser("info", help="summarise a log")
    p.add_argument("log", type=Path)
    p.add_argument("--json", action="store_true")
    _add_topic_flags(p)

    p = sub.add_parser("build", help="build a map from a log")
    p.add_argument("log", type=Path)
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--preset", default="fast", choices=["fast", "accurate"])
    p.add_argument("--config", type=Path, help="TOML file overriding the preset")
    p.add_argument("--poses", default="slam", choices=["slam", "log"])
    p.add_argument("--segmenter", default=None, choices=["annotations", "grounded", "none"],
                   help="default: annotations when the log has instance topics, else none")
    p.add_argument("--stride", type=int, default=1)
    p.add_argument("--max-frames", type=int, default=None)
    p.add_argument("--downscale", type=float, default=1.0, help="process frames at 1/F resolution")
    p.add_argument("--device", default="cpu", choices=["cpu", "cuda"])
    p.add_argument("--json", action="store_true", help="print the build summary as JSON, no progress bar")
    _add_topic_flags(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "simulate":
            from .sim import run_simulate as run
        elif args.command == "import":
            from .importers import run_import as run
        elif args.command == "info":
            from .ingest import run_info as run
        else:
            from .slam import run_build as run
        return int(run(args) or 0)
    except InputError as exc:
        print(f"mapper {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except MapperError as exc:
        print(f"mapper {args.command}: internal error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"mapper {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
