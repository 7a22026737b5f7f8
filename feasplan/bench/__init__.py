"""``feasplan bench``: feasplan against what users reach for today, at a singularity.

- :mod:`.run` — the suites, the run, ``bench.json`` and the command's options;
- :mod:`.cases` — how feasplan and each baseline run on a case (a shipped problem);
- :mod:`.servo` — MoveIt Servo's singularity velocity scaling as a controller;
- :mod:`.ik_retime` — "IK at each Cartesian waypoint, then toppra";
- :mod:`.optimum` — time-optimal durations known independently of the planner;
- :mod:`.scaling` — planning time against grid size and degrees of freedom, batch throughput;
- :mod:`.markdown` — the tables of ``bench.md``.
"""

from .markdown import TABLE_COLUMNS, render_markdown
from .run import PROBLEMS_DIR, SUITES, BenchReport, Suite, add_arguments, load_cases, run_bench, run_from_args

__all__ = ["run_bench", "SUITES", "Suite", "BenchReport", "add_arguments", "run_from_args", "render_markdown",
           "TABLE_COLUMNS", "PROBLEMS_DIR", "load_cases"]
