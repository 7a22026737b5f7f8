"""The pieces of ``feasplan bench``: baselines, reference optima, scaling measurements.

- :mod:`.servo` — MoveIt Servo's singularity velocity scaling as a controller;
- :mod:`.ik_retime` — "IK at each Cartesian waypoint, then toppra";
- :mod:`.optimum` — time-optimal durations known independently of the planner;
- :mod:`.cases` — the suite's cases and how each method is run and measured;
- :mod:`.scaling` — planning time against grid size and degrees of freedom, batch throughput.

The entry point (suites, files, table) is :mod:`feasplan.bench`.
"""

from .ik_retime import IKRetimeResult, ik_then_toppra
from .optimum import radial_2r_optimum, velocity_limited_2r_line_optimum
from .servo import ServoSingularityScaling

__all__ = ["ServoSingularityScaling", "ik_then_toppra", "IKRetimeResult", "radial_2r_optimum",
           "velocity_limited_2r_line_optimum"]
