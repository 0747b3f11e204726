"""The ``gco`` command."""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="gco", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("demo", help="run the main job on the bundled defaults")
    args = parser.parse_args(argv)
    raise SystemExit(f"gco {args.command}: not available yet")


if __name__ == "__main__":
    sys.exit(main())
