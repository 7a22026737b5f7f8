"""Tests of ``feasplan bench``: the smoke suite end to end, and the baselines' own rules.

No timing assertions: timings depend on the machine.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math

import numpy as np
import pytest
from paths import PROBLEMS

from feasplan.bench import SUITES, TABLE_COLUMNS, add_arguments, load_cases, run_bench, run_from_args
from feasplan.bench.cases import ROW_KEYS
from feasplan.bench.ik_retime import ik_then_toppra, polyline_distance
from feasplan.bench.optimum import radial_2r_optimum, velocity_limited_2r_line_optimum
from feasplan.bench.servo import ServoSingularityScaling
from feasplan.errors import InvalidInput
from feasplan.planning import plan_exit
from feasplan.robots import make_robot

METHODS = {"feasplan", "pseudo-inverse", "DLS λ=0.001", "DLS λ=0.01", "DLS λ=0.1",
           "MoveIt Servo scaling", "IK + toppra"}


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """The smoke suite run once through the command's entry point: (out dir, stdout, code)."""
    out = tmp_path_factory.mktemp("bench")
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    args = parser.parse_args(["--suite", "smoke", "--repeat", "1", "--out", str(out), "--problems", str(PROBLEMS)])
    buf, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
        code = run_from_args(args)
    return out, buf.getvalue(), code


def test_smoke_writes_both_files_and_prints_the_table(smoke):
    """bench.json and bench.md exist; stdout is the markdown; exit code 0."""
    out, stdout, code = smoke
    assert code == 0
    assert (out / "bench.json").is_file() and (out / "bench.md").is_file()
    assert stdout == (out / "bench.md").read_text(encoding="utf-8")


def test_smoke_markdown_has_every_table_and_column(smoke):
    """Every table of TABLE_COLUMNS appears with its full header and at least one row."""
    out, _, _ = smoke
    lines = (out / "bench.md").read_text(encoding="utf-8").splitlines()
    for name, columns in TABLE_COLUMNS.items():
        header = "| " + " | ".join(c.replace("|", "\\|") for c in columns) + " |"
        assert header in lines, f"table {name}: header missing"
        k = lines.index(header)
        assert lines[k + 2].startswith("| "), f"table {name} has no rows"
        assert lines[k + 2].count(" | ") == len(columns) - 1


def test_smoke_json_has_every_figure(smoke):
    """Suite, machine, every method with every row key on every case, optimum and scaling."""
    out, _, _ = smoke
    doc = json.loads((out / "bench.json").read_text(encoding="utf-8"))
    assert doc["suite"] == "smoke" and doc["repeat"] == 1
    for key in ("platform", "cpu_count", "versions"):
        assert key in doc["machine"]
    assert set(doc["machine"]["versions"]) >= {"numpy", "casadi", "toppra", "ruckig", "osqp"}
    assert [c["name"] for c in doc["cases"]] == list(SUITES["smoke"].cases)
    for case in doc["cases"]:
        assert {r["method"] for r in case["methods"]} == METHODS
        for row in case["methods"]:
            assert set(row) == set(ROW_KEYS)
        assert set(case["feasplan"]["stage_times_median"]) >= {"verify", "total"}
    assert doc["optimum"] and doc["optimum"][0]["T_optimum"] == pytest.approx(1.5462634, rel=1e-6)
    assert {"grid", "dof", "batch", "cold_start"} <= set(doc["scaling"])
    assert [r["workers"] for r in doc["scaling"]["batch"]["runs"]] == [
        "default" if w is None else str(w) for w in SUITES["smoke"].batch_workers]
    runs = doc["scaling"]["batch"]["runs"]
    # every problem of every run read back from its summary.csv, all planned ok
    assert all(r["statuses"] == {"ok": SUITES["smoke"].batch_count} for r in runs)
    cold = doc["scaling"]["cold_start"]
    assert cold["statuses"] == {"ok": 1} and cold["min_s"] <= cold["wall_s"] <= cold["max_s"]


def test_smoke_radial_exit_verdicts(smoke):
    """Radial exit: feasplan verified; J⁺ and DLS stay at q_s (ξ̇ ∥ u_n); Servo halts (κ = ∞)."""
    out, _, _ = smoke
    doc = json.loads((out / "bench.json").read_text(encoding="utf-8"))
    rows = {r["method"]: r for r in doc["cases"][0]["methods"]}
    assert rows["feasplan"]["verdict"] == "verified"
    for m in ("pseudo-inverse", "DLS λ=0.001", "DLS λ=0.01", "DLS λ=0.1"):
        assert rows[m]["verdict"] == "stuck"
        assert rows[m]["max_error_u_n"] == pytest.approx(1.0, rel=1e-9)
    assert rows["MoveIt Servo scaling"]["verdict"] == "halted"
    assert rows["MoveIt Servo scaling"]["details"]["halted_fraction"] == 1.0


def test_run_bench_rejects_bad_arguments(tmp_path):
    """Unknown suite, non-positive repeat and a folder without the cases are InvalidInput
    naming the option or the case."""
    with pytest.raises(InvalidInput, match="--suite"):
        run_bench("nope", 1, str(tmp_path))
    with pytest.raises(InvalidInput, match="--repeat"):
        run_bench("smoke", 0, str(tmp_path))
    with pytest.raises(InvalidInput, match="--problems"):
        run_bench("smoke", 1, str(tmp_path / "out"), problems=tmp_path / "nope")
    (tmp_path / "p.yaml").write_text("name: other\nrobot: planar2r\ntask: exit\nq_singular: [0, 0]\n"
                                     "goal: [1.2, 0.6]\nlimits: {joint_velocity: [2, 2]}\n")
    with pytest.raises(InvalidInput, match="bench case 'exit-2r-radial' is not there"):
        run_bench("smoke", 1, str(tmp_path / "out"), problems=tmp_path)


def test_every_suite_case_is_a_valid_shipped_problem():
    """The bench's cases are written once, as problems in problems/; every suite finds them."""
    for suite in SUITES.values():
        names = [*suite.cases, suite.grid_case, *suite.dof_cases]
        cases = load_cases(names, PROBLEMS)
        assert set(cases) == set(names)
        assert cases[suite.grid_case].task.value == "exit"


# -- MoveIt Servo's rule ------------------------------------------------------------------

def _kappa_2r(q2: float) -> float:
    """Condition number of the unit-link 2R Jacobian at q = (0, q2), numpy only."""
    jac = np.array([[-np.sin(q2), -np.sin(q2)], [1 + np.cos(q2), np.cos(q2)]])
    s = np.linalg.svd(jac, compute_uv=False)
    return s[0] / s[-1]


def test_servo_scaling_follows_moveit_rule():
    """17 < κ < 30: 1 − (κ−17)/13 towards the singularity, 1 − (κ−17)/26 away; κ < 17: 1."""
    robot = make_robot("planar2r")
    servo = ServoSingularityScaling(robot)
    lo, hi = 0.01, 1.0  # bisection for κ(q2) = 20 (κ decreases as q2 grows from 0)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _kappa_2r(mid) > 20 else (lo, mid)
    q = np.array([0.0, 0.5 * (lo + hi)])
    tip = robot.fk(q)
    outward = tip / np.linalg.norm(tip)  # stretching the arm raises κ
    s_towards, status_t, kappa = servo.scaling(q, outward)
    s_away, status_a, _ = servo.scaling(q, -outward)
    assert kappa == pytest.approx(20.0, rel=1e-9)
    assert status_t == "decelerate_approaching" and s_towards == pytest.approx(1 - 3 / 13, rel=1e-9)
    assert status_a == "decelerate_leaving" and s_away == pytest.approx(1 - 3 / 26, rel=1e-9)
    assert servo.scaling(np.array([0.0, 1.5]), outward)[:2] == (1.0, "no_warning")


def test_servo_halts_at_the_exact_singularity_in_both_variants():
    """κ = ∞ at full extension: zero velocity whatever the command's direction."""
    robot = make_robot("planar2r")
    for variant in ("rolling", "humble"):
        servo = ServoSingularityScaling(robot, variant=variant)
        for cmd in ([1.0, 0.0], [-1.0, 0.3]):
            scale, status, kappa = servo.scaling(np.zeros(2), np.array(cmd))
            assert (scale, status) == (0.0, "halt") and math.isinf(kappa)


def test_servo_rejects_bad_parameters():
    """Thresholds out of order and unknown variants are InvalidInput."""
    robot = make_robot("planar2r")
    with pytest.raises(InvalidInput):
        ServoSingularityScaling(robot, lower=30.0, hard_stop=17.0)
    with pytest.raises(InvalidInput):
        ServoSingularityScaling(robot, variant="iron")


# -- references and the IK baseline -----------------------------------------------------------

def test_radial_optimum_closed_form():
    """(2π/3)/1.5 + 1.5/10 for the paper-style radial exit (docs/method.md §6)."""
    t_star = radial_2r_optimum(1.0, 1.5, 10.0)["T"]
    assert t_star == pytest.approx(2 * math.pi / 3 / 1.5 + 0.15, rel=1e-12)


def test_velocity_optimum_matches_the_radial_joint_line():
    """Velocity limits only, radial line: q2 travels 2π/3 at 1.5 rad/s — the quad agrees."""
    ref = velocity_limited_2r_line_optimum([1.0, 0.0], [1.5, 1.5], 1.0)
    assert ref["T"] == pytest.approx(2 * math.pi / 3 / 1.5, rel=1e-9)


def test_velocity_optimum_bounds_feasplan_from_below():
    """feasplan's verified line exit (acceleration 1e4) is no faster than the optimum, and close."""
    robot = make_robot("planar2r")
    res = plan_exit(robot, [0, 0], [1.2, 0.6], velocity=[2, 2], acceleration=[1e4, 1e4], branch=1)
    assert res.ok
    elbow = float(np.sign(res.joint_plan.q[-1][1]))
    t_star = velocity_limited_2r_line_optimum([1.2, 0.6], [2.0, 2.0], elbow)["T"]
    assert t_star * (1 - 1e-6) <= res.duration <= 1.05 * t_star


def test_polyline_distance_against_a_line():
    """Distance of points to a densely sampled segment equals the perpendicular distance."""
    line = np.c_[np.linspace(0, 1, 7), np.zeros(7)]
    pts = np.array([[0.33, 0.2], [0.5, -0.1], [1.5, 0.0]])
    d = polyline_distance(pts, line)
    np.testing.assert_allclose(d, [[0, -0.2], [0, 0.1], [-0.5, 0]], atol=1e-15)


def test_ik_then_toppra_on_the_radial_exit_is_not_faster_than_the_optimum():
    """The baseline succeeds on the radial path; its duration is bounded below by T*."""
    robot = make_robot("planar2r")
    res = plan_exit(robot, [0, 0], [1, 0], velocity=[1.5, 1.5], acceleration=[10, 10], branch=1)
    base = ik_then_toppra(res.analysis.robot, res.trajectory.path, res.analysis.q,
                          np.array([1.5, 1.5]), np.array([10.0, 10.0]), lost=res.analysis.u_n[:, None])
    assert base.ok, base.message
    assert base.duration >= radial_2r_optimum()["T"] * (1 - 1e-3)
    np.testing.assert_allclose(robot.fk(base.q[-1]), [1.0, 0.0], atol=1e-8)


def test_smoke_online_section_compares_the_servo_with_the_baselines(smoke):
    """From σ_n = 0 the servo moves along sign(a)·u_n on the commanded line; MoveIt Servo's rule,
    J-PARSE and the pseudo-inverse do not move along it at all (their maps send u_n to 0)."""
    out, _, _ = smoke
    online = json.loads((out / "bench.json").read_text(encoding="utf-8"))["scaling"]["online"]
    rows = {row["method"]: row for row in online["exit"]}
    ours = rows["feasplan Servo (a = 30 rad/s²)"]
    assert ours["moved_m"] > 1e-4 and ours["off_line_m"] < 1e-9 and ours["peak_velocity_ratio"] <= 1.0
    for method in ("MoveIt Servo scaling", "J-PARSE (γ = 0.1)", "pseudo-inverse"):
        assert abs(rows[method]["moved_m"]) < 1e-12, method
    assert [row["joints"] for row in online["timing"]] == [6, 7]
    assert all(row["p99_ms"] >= row["median_ms"] > 0 for row in online["timing"])
