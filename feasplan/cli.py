"""The ``feasplan`` command: argument parsing only, over the public API.

Sub-commands: ``analyze`` (Section 3 analysis of a configuration), ``plan`` (batch planning
from YAML problems) and ``bench``. User mistakes give a one-line message on stderr and exit
code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from .errors import FeasplanError

EXIT_OK, EXIT_FAILED, EXIT_INVALID = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (exit code 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_INVALID, f"{self.prog}: error: {message} (see --help)\n")


def _fail(prog: str, err: Exception) -> int:
    msg = str(err).splitlines()[0] if str(err) else type(err).__name__
    print(f"{prog}: error: {msg}", file=sys.stderr)
    return EXIT_INVALID


def _cmd_analyze(args: argparse.Namespace) -> int:
    from .analysis import analyze
    from .robots import make_robot

    results = []
    if args.problems:
        if args.robot or args.q:
            raise FeasplanError("give either problem files or --robot/--q, not both")
        from .problem import load_problems
        for item in load_problems(args.problems):
            if item.error is not None:
                print(f"feasplan analyze: error: {item.error}", file=sys.stderr)
                continue
            prob = item.problem
            results.append((prob.name, analyze(prob.robot, prob.q_singular)))
    else:
        if not args.robot or not args.q:
            raise FeasplanError("analyze needs --robot SPEC and --q Q1 Q2 … (or problem files)")
        robot = make_robot(args.robot)
        q = args.q[0] if len(args.q) == 1 and not _is_number(args.q[0]) else [_number(v) for v in args.q]
        qv = robot.configuration(q, "--q")
        results.append((None, analyze(robot.centred_at(qv), qv)))
    if args.json:
        payload = [dict(name=name, **s.to_dict()) if name else s.to_dict() for name, s in results]
        print(json.dumps(payload[0] if len(payload) == 1 and not args.problems else payload, indent=2))
    else:
        for name, s in results:
            if name:
                print(f"== {name}")
            print(s.summary())
            print()
    return EXIT_OK


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise FeasplanError(f"--q: {text!r} is not a number (give n numbers or one configuration name)") from None


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``feasplan`` command."""
    from .robots import catalog

    models = ", ".join(sorted(catalog()))
    parser = _Parser(prog="feasplan", description=(
        "Plan Cartesian motions out of and into kinematic singularities that the robot can "
        "follow exactly (Chevallereau & Rabah, CESA'96)."))
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    pa = sub.add_parser("analyze", help="SVD analysis of a configuration (Section 3)",
                        description="Analyse a configuration: SVD, rank, degenerate direction u_n, "
                                    "null direction v_n, the coefficients a, B, C of eq. 7 and the "
                                    "case of Propositions 3.1/3.2.",
                        epilog=f"robot models: {models}. Example: feasplan analyze --robot "
                               "planar2r:l1=1,l2=0.6 --q 0 0")
    pa.add_argument("problems", nargs="*", metavar="FILE.yaml",
                    help="problem files: analyse each problem's q_singular")
    pa.add_argument("--robot", metavar="SPEC", help="robot spec, e.g. planar2r:l1=1,l2=0.6")
    pa.add_argument("--q", nargs="+", metavar="Q", help="joint values [rad], or a named configuration")
    pa.add_argument("--json", action="store_true", help="print one JSON object")
    pa.set_defaults(func=_cmd_analyze)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``feasplan`` console script; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except FeasplanError as err:
        return _fail(f"feasplan {args.command}", err)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
