"""Reasons are codes; prose is rendered from them, never parsed (feasplan.reasons)."""

from __future__ import annotations

import ast
import json
import re

import numpy as np
import pytest
from factories import planar2r
from paths import PACKAGE

from feasplan import ApproachRequest, ExitRequest, PlanResult, Reason, Status, Why, plan_exit
from feasplan.reasons import DEFAULT_APPROACH_HINT, render_hint
from feasplan.request import limits_from


def test_every_reason_renders_from_its_own_fields():
    """Each template names only fields it is given: rendered with a placeholder for each of
    its fields (and nothing else) it formats, in both wordings; codes are unique snake case."""
    codes = [r.value for r in Reason]
    assert len(codes) == len(set(codes))
    for reason in Reason:
        assert re.fullmatch(r"[a-z0-9_]+", reason.value), reason
        for approach in (False, True):
            template = reason.words(approach)
            fields = {name for _, name, _, _ in __import__("string").Formatter().parse(template) if name}
            values = {name: (1.0 if name not in ("branch", "wanted") else 1) for name in fields}
            text = Why(reason, values).render(approach)
            assert "{" not in text.replace("{waypoints", ""), (reason, text)


def test_approach_words_and_next_steps_come_with_the_reason():
    """The same refusal in an exit's and an approach's words; the next step is the reason's
    own hint, else its cause's, else the default."""
    side = Why(Reason.GOAL_NEEDS_OTHER_SIDE, {"side": "[1, 0]", "feasible": "[-1, 0]"})
    assert side.render().startswith("the goal needs acceleration along [1, 0]")
    assert side.render(approach=True).startswith("arriving from q_start's pose needs acceleration along [1, 0]")
    assert side.next_step() == "a goal on the feasible side sign(a)·u_n, or path: {waypoints: …} through it"
    assert "q_start" in side.next_step(approach=True)
    wrapped = Why(Reason.PATH_FAILS_SECTION_3, {"cause": side})
    assert wrapped.next_step() == side.next_step()  # the wrapper has none: its cause's
    assert Why(Reason.LINE_QP_FAILED, {"status": "x"}).next_step() == ""
    assert wrapped.within(prefix="branch +1: ").render().startswith("branch +1: the optimised path fails")
    assert wrapped.within(prefix="branch −1: ").same_as(wrapped)  # context aside
    assert not Why(Reason.LINE_QP_FAILED, {"status": "a"}).same_as(Why(Reason.LINE_QP_FAILED, {"status": "b"}))
    assert Why(Reason.CROSSES_SINGULAR, {"sigma": 0.5, "q": np.ones(2)}).same_as(
        Why(Reason.CROSSES_SINGULAR, {"sigma": 0.5, "q": np.ones(2)}))


def test_results_carry_the_code_their_message_is_rendered_from():
    """An infeasible exit and the same refusal as an approach: one code, the approach's
    message in approach words with its own next step; an ok plan is planned_and_verified."""
    robot = planar2r(1.0, 0.6)
    out = plan_exit(robot, [0, 0], [1.7, 0.0], velocity=[2, 2])  # outward: the wrong side
    assert out.status is Status.INFEASIBLE and out.reason is Reason.GOAL_NEEDS_OTHER_SIDE
    assert out.message == f"{out.why.render()}; next: {Reason.GOAL_NEEDS_OTHER_SIDE.hint}"
    ok = plan_exit(robot, [0, 0], [1.2, 0.6], velocity=[2, 2])
    assert ok.ok and ok.reason is Reason.PLANNED_AND_VERIFIED and ok.message.endswith(", verified")


def test_a_failed_verification_is_a_code_with_the_check():
    robot = planar2r()
    res = plan_exit(robot, [0, 0], [1.2, 0.6], velocity=[2, 2], initial_error=[0, 1e-3])
    assert res.status is Status.FAILED and res.reason is Reason.VERIFICATION_FAILED
    assert res.why.details["name"] == "final_task_error"


def test_the_default_hint_is_given_when_no_reason_has_one():
    """An infeasible result whose reasons give no next step ends with the default one, in
    the approach's words for an approach."""
    robot = planar2r()
    why = Why(Reason.LINE_QP_FAILED, {"status": "primal infeasible"})
    exit_ = ExitRequest(robot=robot, q_singular=[0, 0], goal=[1.2, 0.6], limits=limits_from(robot, [2, 2]))
    assert PlanResult(exit_, Status.INFEASIBLE, why).message == (
        "the line QP has no solution (osqp: primal infeasible); next: the other branch, path: free, or a nearer goal")
    approach = ApproachRequest(robot=robot, q_singular=[0, 0], q_start=[0.4, 1.2], limits=limits_from(robot, [2, 2]))
    assert PlanResult(approach, Status.INFEASIBLE, why).message.endswith(
        f"; next: {render_hint(DEFAULT_APPROACH_HINT)}")
    assert PlanResult(approach, Status.FAILED, why).message == why.render()  # no next step unless infeasible


def test_the_next_step_is_not_the_one_just_tried():
    """A free path that fails is not told to try path: free; a line refused by Proposition
    3.2 is not told to try a line (the options of a hint, filtered by the request)."""
    robot = planar2r()
    free = ExitRequest(robot=robot, q_singular=[0, 0], goal=[1.2, 0.6], limits=limits_from(robot, [2, 2]),
                       path="free")
    lift = Why(Reason.LIFT_STOPS, {"sigma": 0.5, "solver": "dop853"})
    assert PlanResult(free, Status.INFEASIBLE, Why(Reason.LINE_QP_FAILED, {"status": "x"})).message.endswith(
        "; next: the other branch, or a nearer goal")
    assert PlanResult(free, Status.INFEASIBLE, lift).message.endswith("; next: a nearer goal")
    line = free.replace(path="line")
    assert PlanResult(line, Status.INFEASIBLE, lift).message.endswith("; next: path: free, or a nearer goal")
    imposed = Why(Reason.A_ZERO_IMPOSED, {"c": 1.0, "ydd": 0.0})
    assert PlanResult(line, Status.INFEASIBLE, imposed).message.endswith("; next: a direction inside Im J")
    assert PlanResult(free, Status.INFEASIBLE, imposed).message.endswith(
        "; next: a line (the self-motion is planned for lines), or a direction inside Im J")


_READS_TEXT = re.compile(r"""(["'][^"']*["']\s+(not\s+)?in\s+[\w.]*(message|reason|why|text)\b)"""
                         r"""|(\b(message|reason)\.(startswith|endswith|split|removesuffix|removeprefix|find|index)\()""")


def test_no_control_flow_reads_a_message():
    """No library module tests a substring of a message or a reason, or splits one: the code
    of a Why is what control flow reads."""
    offenders = []
    for path in PACKAGE.rglob("*.py"):
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if _READS_TEXT.search(line):
                offenders.append(f"{path.relative_to(PACKAGE)}:{number}: {line.strip()}")
    assert not offenders, offenders


def test_stage_results_carry_a_why():
    """Every stage result type holds a Why (not a sentence) where it says why it ended."""
    from feasplan.analysis.self_motion import SelfMotion
    from feasplan.analysis.singularity import Feasibility
    from feasplan.planning.result import PlanResult
    from feasplan.planning.stages.branch import Candidate
    from feasplan.planning.stages.lift import JointPathPlan
    from feasplan.planning.stages.path import TaskPathPlan
    from feasplan.planning.timing.toppra import Timing

    for cls in (Feasibility, SelfMotion, TaskPathPlan, JointPathPlan, Timing, Candidate, PlanResult):
        hints = {f.name: f.type for f in __import__("dataclasses").fields(cls)}
        assert hints.get("why") in ("Why", Why), cls
        assert "reason" not in hints and "message" not in hints, cls


@pytest.fixture(scope="module")
def documents(shipped_plans):
    """The result document of every shipped problem (as the batch writes it), by name."""
    from feasplan.report.summary import result_document

    return {name: result_document(result, "problems", "ok") for name, (_, result) in shipped_plans.items()}


@pytest.mark.parametrize("name", ["infeasible-outward", "exit-2r-radial", "paper-section6"])
def test_result_documents_carry_the_reason_code(documents, shipped_plans, name):
    """The JSON of a shipped problem has a reason code from the one enum, beside the message."""
    doc = documents[name]
    assert Reason(doc["reason"]) is shipped_plans[name][1].reason
    assert doc["message"] == shipped_plans[name][1].message


def test_every_shipped_document_has_a_reason(documents):
    for name, doc in documents.items():
        assert doc["reason"] in {r.value for r in Reason}, name
        assert json.dumps(doc["reason"])


def test_no_sentence_is_parsed_by_ast_either():
    """No call of str.split/str.replace/startswith on an attribute named message or reason
    anywhere in the library (an AST check, beside the regular expression above)."""
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr in ("split", "replace", "startswith", "endswith", "removesuffix")
                    and isinstance(node.func.value, ast.Attribute)
                    and node.func.value.attr in ("message", "reason")):
                pytest.fail(f"{path.relative_to(PACKAGE)}:{node.lineno} parses a {node.func.value.attr}")
