"""Start-up and worker set-up: what is imported when, and how work is split."""

import pickle
import subprocess
import sys

import numpy as np
import pytest
from paths import PROBLEMS

from feasplan.batch.run import MAX_DEFAULT_WORKERS, MIN_PROBLEMS_PER_WORKER, default_workers
from feasplan.io.loader import load_problems, rebuild

HEAVY = ("toppra", "osqp", "scipy.optimize", "scipy.integrate", "scipy.sparse", "matplotlib", "plotly")


def _modules_after(code: str) -> set[str]:
    out = subprocess.run([sys.executable, "-c", code + "\nimport sys; print('\\n'.join(sys.modules))"],
                         capture_output=True, text=True, check=True)
    return set(out.stdout.split())


def test_cli_start_up_imports_nothing_heavy():
    loaded = _modules_after("import feasplan.cli; feasplan.cli.build_parser()")
    assert "feasplan.cli" in loaded
    assert not loaded & set(HEAVY), sorted(loaded & set(HEAVY))


def test_toppra_without_pyplot_and_matplotlib_still_importable_after():
    code = ("from feasplan.planning.timing.toppra import import_toppra\nimport sys\nimport_toppra()\n"
            "assert 'matplotlib.pyplot' not in sys.modules and 'matplotlib' not in sys.modules\n"
            "import toppra.algorithm.algorithm as a\n"
            "import matplotlib\nmatplotlib.use('Agg')\nimport matplotlib.pyplot as plt\n"
            "assert a.plt.figure is plt.figure  # toppra's own plots reach the real pyplot\n")
    loaded = _modules_after(code)
    assert "toppra.parametrizer" in loaded and "matplotlib.pyplot" in loaded


@pytest.mark.parametrize("problems, cpus, expected", [
    (1, 2, 1), (MIN_PROBLEMS_PER_WORKER - 1, 8, 1), (2 * MIN_PROBLEMS_PER_WORKER, 2, 2),
    (2 * MIN_PROBLEMS_PER_WORKER, 1, 1), (1000, 64, MAX_DEFAULT_WORKERS), (3 * MIN_PROBLEMS_PER_WORKER, 8, 3),
])
def test_default_workers(problems, cpus, expected):
    assert default_workers(problems, cpus) == expected


def test_origin_pickles_and_rebuilds_the_same_request(tmp_path):

    shipped = PROBLEMS
    for item in load_problems([shipped]):
        if not item.ok:
            continue
        again = rebuild(pickle.loads(pickle.dumps(item.origin)))
        assert again.ok and again.name == item.name and again.source == item.source
        a, b = item.request, again.request
        assert type(a) is type(b)
        np.testing.assert_array_equal(a.q_singular, b.q_singular)
        assert a.robot.spec == b.robot.spec
        for field in ("velocity", "acceleration", "position_lower", "position_upper"):
            np.testing.assert_array_equal(getattr(a.limits, field), getattr(b.limits, field))
