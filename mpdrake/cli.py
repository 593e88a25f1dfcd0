"""The ``mpdrake`` command: ``mpdrake demo`` and ``mpdrake reproduce NAME``."""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mpdrake", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="learn a DMP and run it on the LWR-4 arm")
    demo.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    demo.add_argument("--no-meshcat", action="store_true", help="skip the HTML replay")
    reproduce = sub.add_parser("reproduce", help="run one of the papers' experiments")
    reproduce.add_argument("name", nargs="?", help="experiment name (see --list)")
    reproduce.add_argument("--list", action="store_true", help="list the experiments")
    reproduce.add_argument("--out", default=None, help="output folder (default out/NAME)")
    reproduce.add_argument("--quick", action="store_true", help="reduced size, for smoke tests")
    args = parser.parse_args(argv)

    if args.command == "demo":
        from mpdrake.experiments.demo import run_demo
        print(run_demo(args.out, meshcat=not args.no_meshcat).summary())
        return 0

    from mpdrake.experiments import EXPERIMENTS
    if args.list or not args.name:
        for name, (_, description) in EXPERIMENTS.items():
            print(f"{name:16s} {description}")
        return 0
    if args.name not in EXPERIMENTS:
        print(f"mpdrake: unknown experiment {args.name!r}; known: {', '.join(EXPERIMENTS)}",
              file=sys.stderr)
        return 2
    run, _ = EXPERIMENTS[args.name]
    print(run(args.out or f"out/{args.name}", quick=args.quick).summary())
    return 0


if __name__ == "__main__":
    sys.exit(main())
