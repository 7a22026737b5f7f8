"""The ``feasplan`` command: argument parsing only, over the public API.

Sub-commands: ``analyze`` (Section 3 analysis of a configuration), ``plan`` (batch
planning from YAML problems), ``schema`` (the JSON Schema of a problem file) and
``bench``. User mistakes give a one-line message on stderr and exit
code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import threading
import time
from collections.abc import Sequence

from .errors import FeasplanError

EXIT_OK, EXIT_FAILED, EXIT_INVALID, EXIT_INTERRUPTED = 0, 1, 2, 130


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (exit code 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_INVALID, f"{self.prog}: error: {message} (see --help)\n")


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _fail(prog: str, err: Exception) -> int:
    msg = str(err).splitlines()[0] if str(err) else type(err).__name__
    print(f"{prog}: error: {msg}", file=sys.stderr)
    return EXIT_INVALID


def _cmd_analyze(args: argparse.Namespace) -> int:
    from .analysis.singularity import analyze
    from .robots import make_robot

    results = []
    invalid = 0
    if args.problems:
        if args.robot or args.q:
            raise FeasplanError("give either problem files or --robot/--q, not both")
        from .io.loader import load_problems
        for item in load_problems(args.problems):
            if item.request is None:
                print(f"feasplan analyze: error: {item.error}", file=sys.stderr)
                invalid += 1
                continue
            results.append((item.name, item.request.analysis))
    else:
        if not args.robot or not args.q:
            raise FeasplanError("analyze needs --robot SPEC and --q Q1 Q2 … (or problem files)")
        robot = make_robot(args.robot)
        q = args.q[0] if len(args.q) == 1 and not _is_number(args.q[0]) else [_number(v) for v in args.q]
        qv = robot.configuration(q, "--q")
        results.append((None, analyze(robot, qv)))
    from .analysis.reports import analyze_report
    from .analysis.self_motion import trace_self_motion
    from .util.arrays import as_vector

    motions = {id(s): trace_self_motion(s.robot, s.q) for _, s in results if s.case.a_zero}
    reports = {}
    for _, s in results:
        direction = None if args.direction is None else as_vector(
            [_number(v, "--direction") for v in args.direction], s.x.shape[0], "--direction",
            allowed=f"{s.x.shape[0]} numbers (a task displacement)")
        reports[id(s)] = analyze_report(s, direction)
    if args.json:
        payload = []
        for name, s in results:
            doc = {"name": name, **s.to_dict()} if name else s.to_dict()
            doc.update(reports[id(s)][0])
            if id(s) in motions:
                doc["self_motion"] = motions[id(s)].to_dict()
            payload.append(doc)
        print(json.dumps(payload[0] if len(payload) == 1 and not args.problems else payload, indent=2))
    else:
        for name, s in results:
            if name:
                print(f"== {name}")
            extra = list(reports[id(s)][1]) + list(motions[id(s)].summary() if id(s) in motions else ())
            print(s.summary(extra=extra))
            print()
    return EXIT_INVALID if invalid else EXIT_OK


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _number(text: str, option: str = "--q") -> float:
    try:
        return float(text)
    except ValueError:
        allowed = "give n numbers or one configuration name" if option == "--q" else "give m numbers"
        raise FeasplanError(f"{option}: {text!r} is not a number ({allowed})") from None


class _Progress:
    """A one-line progress bar on a terminal (stderr); silent elsewhere."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self.started = time.perf_counter()

    def __call__(self, done: int, total: int, summary) -> None:
        if not self.enabled:
            return
        width = 30
        filled = int(width * done / max(total, 1))
        elapsed = time.perf_counter() - self.started
        line = (f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} "
                f"{elapsed:5.1f}s  {summary.name[:30]}: {summary.status}")
        sys.stderr.write(line.ljust(100)[:100])
        if done == total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def _cmd_plan(args: argparse.Namespace) -> int:
    from .batch.run import run_batch
    from .errors import BatchInterrupted, OutputError
    from .report.summary import format_table

    exports = tuple(e.strip() for e in args.export.split(",") if e.strip()) if args.export else ()
    try:
        result = run_batch(args.paths, out_dir=args.out, workers=args.workers, plots=args.plots,
                           progress=_Progress(not args.quiet), rate=args.rate, exports=exports,
                           export_unverified=args.export_unverified,
                           timeout=args.timeout, resume=args.resume, scheduler=args.scheduler,
                           report=args.report)
    except BatchInterrupted as stop:
        sys.stderr.write("\n")
        print(f"feasplan plan: {stop}: {len(stop.summaries)} problems are in {args.out}/summary.csv "
              "(rerun with --resume to plan the rest)", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OutputError as err:
        print(f"feasplan plan: error: {err}", file=sys.stderr)
        return EXIT_FAILED
    if not args.quiet:
        print(format_table(result.summaries))
        counts: dict[str, int] = {}
        for s in result.summaries:
            counts[s.status.value] = counts.get(s.status.value, 0) + 1
        unexpected = [s.name for s in result.summaries if not s.as_expected]
        print(f"\n{len(result.summaries)} problems: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
              + (f"; not as expected: {', '.join(unexpected)}" if unexpected else "; all as expected")
              + f" ({result.elapsed:.1f} s). Results in {result.out_dir}/")
    for s in result.summaries:
        if s.status.value == "invalid":
            print(f"feasplan plan: invalid: {s.message}", file=sys.stderr)
    return result.exit_code


def _cmd_schema(args: argparse.Namespace) -> int:
    from .io.schema import json_schema

    print(json.dumps(json_schema(), indent=2, ensure_ascii=False))
    return EXIT_OK


def _named_models() -> str:
    """One line a catalog model: its named configurations (or how it is given)."""
    from .robots.catalog import NAMED_CONFIGURATIONS, catalog

    lines = []
    for name in sorted(catalog()):
        named = NAMED_CONFIGURATIONS.get(name)
        what = ", ".join(named) if named else ("a DH table in the spec" if name == "dh" else
                                               "a chain of a URDF file" if name == "urdf" else "none")
        lines.append(f"  {name:<10} {what}")
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``feasplan`` command."""
    from .batch.engines.local import DEFAULT_TIMEOUT
    from .robots import catalog

    models = ", ".join(sorted(catalog()))
    parser = _Parser(prog="feasplan", description=(
        "Plan Cartesian motions out of and into kinematic singularities that the robot can "
        "follow exactly (Chevallereau & Rabah, CESA'96)."))
    from ._version import __version__

    parser.add_argument("--version", action="version", version=f"feasplan {__version__}")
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
    pa.add_argument("--direction", nargs="+", metavar="D",
                    help="a task displacement d (m numbers): at rank ≤ n − 2, whether the line along it "
                         "can be followed (its witnesses, or the certificate λ that it cannot)")
    pa.add_argument("--json", action="store_true", help="print one JSON object")
    pa.set_defaults(func=_cmd_analyze)

    from .io.schema import field_help
    fields = "\n".join(f"  {k:<26} {v}" for k, v in field_help().items())
    pp = sub.add_parser(
        "plan", help="plan every problem of YAML files or folders",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Plan, retime and verify every problem in the given YAML files and folders "
                    "(a folder means its *.yaml files). Writes DIR/<name>.json per problem, "
                    "DIR/summary.csv, with --plots DIR/<name>.png, with --report DIR/report.html and "
                    "DIR/<name>.html; prints a table.",
        epilog="exit code: 0 when every problem shows its expected outcome (ok unless it says "
               "expect:), 1 when one is infeasible or fails verification unexpectedly, 2 when an "
               f"input is invalid (the valid ones are still planned).\n\nrobot models and their named "
               f"configurations (q_singular: NAME, q_start: NAME):\n{_named_models()}\n\nproblem fields:\n{fields}")
    pp.add_argument("paths", nargs="+", metavar="PATH", help="problem files or folders")
    pp.add_argument("--out", default="results", metavar="DIR", help="output folder (default: results)")
    pp.add_argument("--workers", type=int, default=None, metavar="N",
                    help="worker processes (default: one per 16 problems, at most the number of CPUs "
                         "and 4; 0 plans in this process; at most 64, and never more than the problems)")
    pp.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT, metavar="SECONDS",
                    help=f"seconds a problem may take before it is stopped and reported failed "
                         f"(default: {DEFAULT_TIMEOUT:g}; 0: no limit; at most 604800, a week)")
    pp.add_argument("--resume", action="store_true",
                    help="keep the problems already planned into DIR from the same problem by the same "
                         "feasplan version; plan only the others")
    pp.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="run the batch on a dask.distributed cluster, e.g. tcp://HOST:8786 "
                         "(pip install 'feasplan[dask]')")
    pp.add_argument("--plots", action="store_true", help="also write DIR/<name>.png per problem")
    pp.add_argument("--report", action="store_true",
                    help="write DIR/report.html (a sortable index) and DIR/<name>.html per problem: the arm "
                         "moving, interactive plots; works offline (one shared DIR/plotly.min.js)")
    pp.add_argument("--rate", type=float, default=None, metavar="HZ",
                    help="resample the exported trajectory uniformly at HZ samples per second "
                         "(t = k/HZ, k = 0 … ceil(T·HZ): every interval 1/HZ; an exit or approach holds "
                         "its end at rest, a track ends at its reference's speed); 1 … 10000; default: "
                         "the plan's own nodes")
    pp.add_argument("--export", default="", metavar="FORMATS",
                    help="also write, per problem: csv (DIR/<name>.csv: t, q…, q̇…, q̈…) and/or "
                         "joint_trajectory (DIR/<name>.joint_trajectory.json: ROS 2 "
                         "trajectory_msgs/JointTrajectory fields) and/or franka (Panda robots only: "
                         "DIR/<name>.franka.csv: t, O_T_EE column-major, elbow = [q3, sign q4]), "
                         "comma-separated; every joint of the robot, locked ones included")
    pp.add_argument("--export-unverified", action="store_true",
                    help="also export plans whose verification failed (status failed), as "
                         "DIR/<name>.unverified.csv etc.; by default only verified (ok) plans are "
                         "exported, and a problem's files from an earlier run that its new result "
                         "does not write are removed")
    pp.add_argument("--quiet", action="store_true", help="no table, no progress bar")
    pp.set_defaults(func=_cmd_plan)

    ps = sub.add_parser("schema", help="print the JSON Schema of a problem file",
                        description="Print the JSON Schema of a problem file (one problem, or a list "
                                    "under problems:). Save it and point your editor at it, e.g. with "
                                    "the first line '# yaml-language-server: $schema=feasplan.schema.json' "
                                    "(VS Code's YAML extension, or any yaml-language-server client), "
                                    "for completion and checking while typing.")
    ps.set_defaults(func=_cmd_schema)

    from . import bench
    pb = sub.add_parser("bench", help="measure feasplan against the baselines and the optimum",
                        description="Run a fixed suite of exits, approaches and tracks (planar 2R, "
                                    "planar 3R, UR5 elbow) with feasplan and with what users reach "
                                    "for today (pseudo-inverse, damped least squares, MoveIt Servo's "
                                    "singularity scaling, IK per waypoint + toppra); compare with "
                                    "known optima; time the stages, the grid and DOF scaling and the "
                                    "batch throughput. Writes DIR/bench.json and DIR/bench.md.")
    bench.add_arguments(pb)
    pb.set_defaults(func=bench.run_from_args)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``feasplan`` console script; returns the exit code. A Ctrl-C at any
    point — the imports the parser needs included (``import feasplan`` itself imports
    nothing heavy) — is one line and exit code 130. The caller's signal handlers are restored
    on return (``main`` is also called in-process, by tests and scripts)."""
    previous = {}
    try:
        if threading.current_thread() is threading.main_thread():
            # SIGTERM like Ctrl-C until a batch takes over; Ctrl-C even where the parent left it
            # ignored (pytest-xdist's workers do, and a batch handles both from its start anyway)
            previous = {signal.SIGTERM: signal.signal(signal.SIGTERM, _interrupt),
                        signal.SIGINT: signal.signal(signal.SIGINT, signal.default_int_handler)}
        parser = build_parser()
        args = parser.parse_args(argv)
        try:
            return args.func(args)
        except FeasplanError as err:
            return _fail(f"feasplan {args.command}", err)
    except KeyboardInterrupt:
        print("feasplan: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
