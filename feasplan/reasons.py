r"""Why a plan, or one of its stages, ended as it did: a code, and the sentence rendered from it.

Every stage result carries a :class:`Why`: a :class:`Reason` (a stable code, such as
``"goal_needs_other_side"``) and the details its sentence is rendered from. Control flow
branches on the code; the prose is rendered, never parsed back. A result JSON carries the
code as ``reason`` beside the sentence as ``message``, so programs can branch on it too.

Each reason holds its words (toppra's ``ParameterizationReturnCode`` style):

- ``template`` — the sentence, a :meth:`str.format` template over the details;
- ``approach`` — the sentence in an approach's words where the exit's would mislead (an
  approach is planned as the exit it reverses and would otherwise speak of that exit's
  goal; acceleration keeps its direction when time is reversed);
- ``hint`` (and ``approach_hint``) — what to try next, appended to an infeasible result as
  ``"; next: …"``.

A :class:`Why` may hold other :class:`Why` s in its details (the cause a sentence quotes:
"the optimised path fails Section 3 at the singularity: {cause}"); they are rendered with
the same wording, and the next step is the reason's own hint, else its causes' (in the
order of the details), else :data:`DEFAULT_HINT`. ``prefix`` and ``suffix`` add context
that does not change the reason (``"branch +1: "``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from enum import Enum
from types import MappingProxyType

import numpy as np

from .status import Status

__all__ = ["Reason", "Why", "Outcome", "DEFAULT_HINT", "DEFAULT_APPROACH_HINT", "TRY_FREE", "TRY_LINE", "render_hint"]

TRY_FREE = "path: free"
"""The option of a hint that a request with a free path has just tried (left out of its
next step, :meth:`Why.next_step`)."""

TRY_LINE = "a line"
"""The option of a hint that a request with a line has just tried."""

DEFAULT_HINT = ("the other branch", TRY_FREE, "a nearer goal")
"""The next step of an infeasible result whose reasons give none (options, rendered
``"A, B, or C"``)."""

DEFAULT_APPROACH_HINT = ("the other branch", TRY_FREE, "a nearer q_start")
""":data:`DEFAULT_HINT` in an approach's words."""

_FEASIBLE_SIDE_HINT = "a goal on the feasible side sign(a)·u_n, or path: {waypoints: …} through it"
_PROP_32_HINT = (f"{TRY_LINE} (the self-motion is planned for lines)", "a direction inside Im J")
_LIFT_HINT = (TRY_FREE, "a nearer goal")


def render_hint(hint: str | tuple[str, ...], tried: tuple[str, ...] = ()) -> str:
    """A hint's options (a tuple, or one string) as one phrase, without those that start with
    an option in ``tried`` (what the request has just tried): ``"A, B, or C"``."""
    options = (hint,) if isinstance(hint, str) else hint
    kept = [o for o in options if o and not any(o.startswith(t) for t in tried)]
    if len(kept) <= 1:
        return kept[0] if kept else ""
    return ", ".join(kept[:-1]) + ", or " + kept[-1]


class Reason(str, Enum):
    """The outcome codes of every stage, with their words (see the module docstring).

    The value is the code (``Reason.GOAL_OUT_OF_REACH.value == "goal_out_of_reach"``); the
    words are attributes: ``template``, ``approach`` (or ``None``), ``hint``,
    ``approach_hint``.
    """

    template: str
    approach: str | None
    hint: str
    approach_hint: str

    def __new__(cls, code: str, template: str, hint: str | tuple[str, ...] = "", approach: str | None = None,
                approach_hint: str | tuple[str, ...] | None = None) -> Reason:
        member = str.__new__(cls, code)
        member._value_ = code
        member.template = template
        member.hint = hint
        member.approach = approach
        member.approach_hint = hint if approach_hint is None else approach_hint
        return member

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)

    def words(self, approach: bool = False) -> str:
        """The template, in an approach's words when ``approach`` and it has them."""
        return self.approach if approach and self.approach is not None else self.template

    def next_step(self, approach: bool = False, tried: tuple[str, ...] = ()) -> str:
        """What to try next (``""``: this reason gives none), without the options ``tried``."""
        return render_hint(self.approach_hint if approach else self.hint, tried)

    # -- done ----------------------------------------------------------------------------
    VERIFIED = "verified", "verified"
    PLANNED_AND_VERIFIED = "planned_and_verified", "{motion}, verified"
    TRACK_VERIFIED = ("track_verified", "track with {controller} on branch {branch:+d}: max task error "
                      "{max_task_error:.3g}, final {final_task_error:.3g}; {section3}")
    PLANNED = "planned", "{motion}"
    """Planned through stage 3, not yet verified (a candidate)."""

    # -- Section 3 at a configuration (analysis) -----------------------------------------
    REGULAR_START = ("regular_start", "regular configuration (σ_min = {sigma_min:.3g} > tolerance "
                     "{tolerance:.3g}): w = J⁻¹ẋ")
    SEVERAL_LOST_DIRECTIONS = ("several_lost_directions", "rank {rank} < n − 1 = {n_minus_1}: several lost "
                               "directions at once; Propositions 3.1/3.2 judge a trajectory with one, and feasplan "
                               "plans exits and approaches along lines from here (the vector form of eq. 7)",
                               "an exit or an approach along a line from this configuration")
    LOST_FROM_REST_REACHED = ("lost_from_rest_reached", "rank {rank}, {k} lost directions: the line along "
                              "{direction} leaves from rest, its lost part reached by kernel velocities "
                              "w(0) = V0 z with Q(z) = 2U0ᵀd ({count} found)")
    LOST_IN_IMAGE_REACHED = ("lost_in_image_reached", "rank {rank}, {k} lost directions: the line along {direction} "
                             "lies in Im J, its lost acceleration cancelled by kernel "
                             "velocities w(0) = J⁺d + V0 z with F(z) = 0 ({count} found)")
    LOST_CERTIFICATE_FROM_REST = ("lost_certificate_from_rest", "rank {rank}, {k} lost directions: every motion from "
                                  "rest has ℓᵀẍ(0) ≥ 0 along the lost direction ℓ = U0λ = {ell} (λ = {lam}, "
                                  "Σλ_iA_i ⪰ 0, smallest eigenvalue {margin:.3g}), and the line along {direction} "
                                  "needs ℓᵀẍ(0) < 0 (λᵀU0ᵀd/‖U0ᵀd‖ = {value:.3g})",
                                  "a goal whose lost part U0ᵀd lies in the cone Q(ℝᵈ) (feasplan analyze shows the "
                                  "forms), an escape, or a start off this configuration",
                                  "rank {rank}, {k} lost directions: every motion that arrives at rest has "
                                  "ℓᵀẍ ≥ 0 at the end along ℓ = U0λ = {ell} (λ = {lam}, Σλ_iA_i ⪰ 0, smallest "
                                  "eigenvalue {margin:.3g}), and the line from q_start along −{direction} needs "
                                  "ℓᵀẍ < 0 (λᵀU0ᵀd/‖U0ᵀd‖ = {value:.3g})",
                                  "a q_start whose line to q_s has its lost part in the cone Q(ℝᵈ)")
    LOST_CERTIFICATE_IN_IMAGE = ("lost_certificate_in_image", "rank {rank}, {k} lost directions: the line along "
                                 "{direction} lies in Im J, but every joint velocity that produces it has "
                                 "ℓᵀẍ(0) ≥ {value:.3g} > 0 along the lost direction ℓ = U0λ = {ell} (λ = {lam}, "
                                 "Σλ_iA_i ⪰ 0, smallest eigenvalue {margin:.3g}) where the line needs ℓᵀẍ(0) = 0, "
                                 "and no motion from rest produces it either: the pose leaves the workspace at "
                                 "second order",
                                 "a goal with a lost part in the cone Q(ℝᵈ), or an escape first")
    LOST_UNDECIDED_FROM_REST = ("lost_undecided_from_rest", "rank {rank}, {k} lost directions: the line along "
                                "{direction} leaves from rest; no kernel velocity reaches its lost part and no "
                                "certificate λ was found: undecided at second order",
                                "another goal direction (feasplan analyze shows the forms A_i)")
    LOST_UNDECIDED_IN_IMAGE = ("lost_undecided_in_image", "rank {rank}, {k} lost directions: the line along "
                               "{direction} lies in Im J; no kernel velocity cancels its lost acceleration and no "
                               "certificate λ was found: undecided at second order",
                               "another goal direction (feasplan analyze shows the forms A_i)")
    REDUNDANT_REGULAR = ("redundant_regular", "regular (rank {rank}) with a {d}-dimensional kernel: J⁺ẋ produces "
                         "the motion, and the plan chooses the kernel's")
    LOST_TRACK_VELOCITY_OUT_OF_IMAGE = ("lost_track_velocity_out_of_image", "rank {rank}, {k} lost directions: "
                                        "ẋ(0) = {xd} has a part {off:.3g} along the lost directions (must be 0)")
    LOST_TRACK_REACHED = ("lost_track_reached", "rank {rank}, {k} lost directions: the lost part of ẍ(0) is met by "
                          "kernel velocities w(0) = J⁺ẋ(0) + V0 z with F(z) = U0ᵀẍ(0) ({count} found)")
    LOST_TRACK_CERTIFICATE = ("lost_track_certificate", "rank {rank}, {k} lost directions: no joint velocity that "
                              "produces ẋ(0) = {xd} gives ẍ(0) = {xdd} its lost part: along ℓ = U0λ = {ell} "
                              "(λ = {lam}, Σλ_iA_i ⪰ 0, smallest eigenvalue {margin:.3g}) every one exceeds it by "
                              "at least {value:.3g}", "a trajectory whose ẍ(0) has its lost part in the image of F")
    LOST_TRACK_CERTIFICATE_FROM_REST = ("lost_track_certificate_from_rest", "rank {rank}, {k} lost directions: every "
                                        "motion from rest has ℓᵀẍ(0) ≥ 0 along ℓ = U0λ = {ell} (λ = {lam}, "
                                        "Σλ_iA_i ⪰ 0, smallest eigenvalue {margin:.3g}), and ẍ(0) = {xdd} has "
                                        "λᵀU0ᵀẍ(0)/‖U0ᵀẍ(0)‖ = {value:.3g} < 0",
                                        "a trajectory whose ẍ(0) has its lost part in the cone Q(ℝᵈ)")
    LOST_TRACK_UNDECIDED = ("lost_track_undecided", "rank {rank}, {k} lost directions: no kernel velocity gives ẍ(0) "
                            "its lost part and no certificate λ was found: undecided at second order")
    LOST_TRACK_ALONG_SET = ("lost_track_along_set", "rank {rank}, {k} lost directions: every joint velocity that "
                            "meets the track at t = 0 keeps {stay} of them lost, so the motion runs along a singular "
                            "set where the law's limit form fixes the kernel velocity only to √ε (docs/method.md "
                            "§11): feasplan does not verify such a track",
                            "an exit or an approach along a line (its joint path is found by continuation)")
    CONTINUATION_STOPS = ("continuation_stops", "the joint path stops at σ = {sigma:.3g}: no configuration near "
                          "q = {q} meets the path there (relative residual {residual:.3g}); the line leaves the "
                          "workspace, or the singular set it runs along", "a nearer goal")
    SELF_MOTION_TRAVEL = ("self_motion_travel", "the self-motion {way} swings {joint} {travel:.3g} rad, more than "
                          "self_motion.max_joint_travel = {bound:.3g} rad",
                          "a larger self_motion.max_joint_travel, the other way (branch), or another goal")
    CONTINUATION_CREEPS = ("continuation_creeps", "the joint path creeps: {steps} continuation steps by σ = "
                           "{sigma:.3g} (at q = {q}; the corrector keeps sliding along the kernel)",
                           "a nearer goal, or a lock that removes the redundancy")
    LOST_NO_SUCH_BRANCH = ("lost_no_such_branch", "branch {branch:+d} is not among the witnesses found ({branches})",
                           "one of those branches, or branch: null")
    LOST_CLOSED_LOOP = ("lost_closed_loop", "rank {rank}: the closed loop of Section 5 is built on one lost direction "
                        "u_n; plans from {k} lost directions are verified in open loop", "controller: open_loop")
    LOST_LINES_ONLY = ("lost_lines_only", "rank {rank}, {k} lost directions: feasplan plans lines from here "
                       "(path: {kind} is planned at rank n − 1)", "path: line")
    VELOCITY_NOT_IN_IMAGE = ("velocity_not_in_image", "the initial velocity {xd} is not in Im J: its component "
                             "along the degenerate direction u_n = {u_n} is {off:.3g} (must be 0)")
    ON_THE_BOUND = ("on_the_bound", "ÿ_n(0) = {ydd:.6g} lies on the bound ÿ* = {bound:.6g}: eq. 7 has a double root "
                    "and σ̇_n(0) = 0, so Theorem 4.1 does not apply (such a motion may exist, e.g. along the singular "
                    "surface, but feasplan does not plan it); move off the bound towards sign(a)·u_n = {feasible}")
    FROM_REST_WRONG_SIDE = ("from_rest_wrong_side", "from rest the acceleration must point along sign(a)·u_n = "
                            "{feasible}, but ÿ_n(0) = {ydd:.6g} points the other way")
    WRONG_SIDE_OF_BOUND = ("wrong_side_of_bound", "ÿ_n(0) = {ydd:.6g} is on the wrong side of the bound: need "
                           "ÿ_n(0) {side} ÿ* = {bound:.6g} (a = {a:.4g}, feasible side sign(a)·u_n = {feasible})")
    TWO_BRANCHES = "two_branches", "Proposition 3.1: ÿ_n(0) = {ydd:.6g} {side} ÿ* = {bound:.6g}; two branches"
    ONE_BRANCH = ("one_branch", "Proposition 3.2 (a = 0): eq. 7 is linear, ẋᵀB = {b:.4g} ≠ 0; one branch")
    A_ZERO_FROM_REST = ("a_zero_from_rest", "a = 0 (Proposition 3.2): no exit from rest with non-zero acceleration "
                        "along u_n = {u_n} (requested ÿ_n(0) = {ydd:.6g})", _PROP_32_HINT,
                        "a = 0 (Proposition 3.2): no approach that arrives at rest with non-zero acceleration "
                        "along u_n = {u_n} (requested ÿ_n(0) = {ydd:.6g})")
    A_ZERO_IMPOSED = ("a_zero_imposed", "a = 0 and ẋᵀB = 0 (Proposition 3.2): ÿ_n(0) = ẋᵀCẋ = {c:.6g} is imposed, "
                      "requested {ydd:.6g}", _PROP_32_HINT)
    THIRD_ORDER_DECIDES = ("third_order_decides", "a = 0 and ẋᵀB = 0 (Proposition 3.2): ÿ_n(0) = ẋᵀCẋ = {c:.3g} is "
                           "met but z is not determined at second order; the third derivative decides",
                           _PROP_32_HINT)
    ALONG_SINGULAR_SET = ("along_singular_set", "along the singular set: ẋ(0) lies in Im J, a = ẋᵀB = 0 and the third "
                          "derivative is met for every z, so q̇ = J⁺ẋ (z = 0) keeps the arm singular all the way")
    THIRD_ORDER_VERDICT = "third_order_verdict", "{second}; at third order: {third}"
    THIRD_ORDER_ANY_Z = "third_order_any_z", "the third derivative is met for every z (a higher order decides)"
    THIRD_ORDER_NO_REAL_Z = ("third_order_no_real_z", "a = ẋᵀB = 0: the third derivative decides, and u_nᵀξ⃛(0) = "
                             "{target:.4g} is reached by no real z (no motion with this ξ⃛(0))")
    THIRD_ORDER_ROOTS = ("third_order_roots", "a = ẋᵀB = 0: the third derivative decides: u_nᵀξ⃛(0) = {target:.4g} "
                         "for z = {roots} (σ̇_n(0) = 0: feasplan does not plan it)")

    # -- a track ---------------------------------------------------------------------------
    TRACK_FAILS_SECTION_3 = ("track_fails_section_3", "the trajectory fails Section 3 at t = 0: {cause}",
                             "a trajectory that starts at rest with its acceleration along sign(a)·u_n")

    # -- the request as a whole (planner) --------------------------------------------------
    GOAL_OUT_OF_REACH = ("goal_out_of_reach", "the goal {goal} is out of reach (it is {distance:.3g} from the "
                         "singular pose)", "a goal within the arm's reach")
    START_ON_OTHER_SIDE = ("start_on_other_side", "the {start} lies on branch {wanted:+d}'s side of the singular set; "
                           "branch {branch:+d} would cross it; allowed: branch {wanted:+d} or null",
                           "the branch named, or branch: null")

    # -- stage 1: the task path -------------------------------------------------------------
    PATH_PLANNED = "path_planned", "{kind} path ({solver}); {section3}"
    GOAL_IS_SINGULAR_POSE = "goal_is_singular_pose", "the goal is the singular pose itself: nothing to plan"
    GOAL_NEEDS_OTHER_SIDE = ("goal_needs_other_side", "the goal needs acceleration along {side} (its component "
                             "along u_n), but at this singularity only sign(a)·u_n = {feasible} is feasible",
                             _FEASIBLE_SIDE_HINT,
                             "arriving from q_start's pose needs acceleration along {side} (its component along "
                             "u_n), but at this singularity only sign(a)·u_n = {feasible} is feasible",
                             "a q_start whose pose lies on the feasible side sign(a)·u_n, or path: {waypoints: …} "
                             "through it")
    LINE_ALONG_LOST_DIRECTION = ("line_along_lost_direction", "a = 0 (Proposition 3.2, case {case}): no exit from "
                                 "rest with non-zero acceleration along u_n = {u_n}; the line has a component "
                                 "{along:.3g} along it", _PROP_32_HINT,
                                 "a = 0 (Proposition 3.2, case {case}): no approach that arrives at rest with "
                                 "non-zero acceleration along u_n = {u_n}; the line has a component {along:.3g} "
                                 "along it")
    A_ZERO_NO_EXIT_FROM_REST = ("a_zero_no_exit_from_rest", "a = 0 (Proposition 3.2, case {case}): no exit from "
                                "rest with non-zero acceleration along u_n = {u_n}", _PROP_32_HINT,
                                "a = 0 (Proposition 3.2, case {case}): no approach that arrives at rest with "
                                "non-zero acceleration along u_n = {u_n}")
    LINE_IN_IMAGE_INFEASIBLE = ("line_in_image_infeasible", "the line leaves along {direction} inside Im J with no "
                                "acceleration along u_n: {cause}")
    LINE_QP_FAILED = "line_qp_failed", "the line QP has no solution (osqp: {status})"
    WAYPOINTS_COINCIDE = "waypoints_coincide", "two consecutive points of the path coincide"
    WAYPOINTS_QP_FAILED = ("waypoints_qp_failed", "no smooth path through the waypoints leaves on the feasible side "
                           "sign(a)·u_n = {feasible} (osqp: {status})")
    FREE_APPROACH_FAILED = ("free_approach_failed", "no joint path from q_start arrives on branch {branch:+d} "
                            "(osqp: {status})")
    FREE_EXIT_FAILED = "free_exit_failed", "no joint path reaches the goal on branch {branch:+d} (ipopt: {status})"
    FREE_EXIT_MISSES_GOAL = "free_exit_misses_goal", "ipopt stopped {residual:.2g} from the goal"
    PATH_FAILS_SECTION_3 = ("path_fails_section_3", "the optimised path fails Section 3 at the singularity: {cause}")
    GOAL_OUT_OF_REACH_ON_BRANCH = ("goal_out_of_reach_on_branch", "the goal {goal} is out of reach on branch "
                                   "{branch:+d} (no inverse-kinematics solution on that side of the singularity)",
                                   "a goal within the arm's reach")

    # -- stage 2: the joint path -------------------------------------------------------------
    LIFTED = "lifted", "residual {residual:.2g}"
    LIFT_BROKE_DOWN = "lift_broke_down", "the lift broke down: {error}"
    LIFT_STOPS = ("lift_stops", "the lift stops at σ = {sigma:.3f}: the path runs into a singularity or out of the "
                  "workspace ({solver})", _LIFT_HINT, None, (TRY_FREE, "a nearer q_start"))
    LIFT_STOPS_AT_SINGULAR = ("lift_stops_at_singular", "the lift stops at σ = {sigma:.3f}: the path runs into a "
                              "singularity or out of the workspace at the singular configuration q = {q} "
                              "(σ_n/σ₁ = {ratio:.1g}), its velocity with a component {along:.3g} along the "
                              "degenerate direction u_n = {u_n} there: no finite joint velocity produces it",
                              _LIFT_HINT, None, (TRY_FREE, "a nearer q_start"))
    JOINT_PATH_MISSES_TASK = "joint_path_misses_task", "the joint path misses ξ(σ) by {residual:.2g} at σ = {sigma:.4f}"
    JOINT_PATH_OTHER_BRANCH = "joint_path_other_branch", "the joint path leaves on the other branch than requested"
    CROSSES_SINGULAR = ("crosses_singular", "the path crosses another singular configuration at σ = {sigma:.4f} "
                        "(q = {q})", "path: free or {waypoints: …} around that configuration")
    LEAVES_JOINT_LIMITS = ("leaves_joint_limits", "joint {joint} leaves its limits [{lower:.4g}, {upper:.4g}] at "
                           "σ = {sigma:.3f} (q = {value:.4g})",
                           ("the other branch", f"{TRY_FREE} (it keeps the joint position limits)"))
    APPROACH_MISSES_START = ("approach_misses_start", "the {kind} path from q_start does not arrive on this branch "
                             "(its lift ends at {end}, {gap:.3g} from q_start)")

    # -- stage 3: the time law ------------------------------------------------------------------
    TIMED_TOPPRA = "timed_toppra", "toppra on {points} grid points"
    TIMED_RUCKIG = "timed_ruckig", "ruckig on a straight joint line (exact)"
    TIMED_JERK = "timed_jerk", "jerk-limited, time-optimal on {nodes} nodes (ipopt)"
    TOPPRA_FAILED = "toppra_failed", "toppra found no parameterisation ({code})"
    TOPPRA_MISMATCH = "toppra_mismatch", "time law mismatch with toppra ({ours} vs {theirs})"
    TOPPRA_EXCEEDS_LIMITS = ("toppra_exceeds_limits", "toppra's timing exceeds the limits between grid points "
                             "(×{ratio:.4f})")
    JERK_NO_START = "jerk_no_start", "no jerk-free timing to start from: {cause}"
    JERK_EXCEEDS_LIMITS = ("jerk_exceeds_limits", "no jerk-limited timing: the limits are exceeded between nodes "
                           "(×{ratio:.4f})")
    JERK_FAILED = "jerk_failed", "no jerk-limited timing: ipopt found no jerk-limited timing"

    # -- stage 4: the verification ------------------------------------------------------------
    VERIFICATION_FAILED = "verification_failed", "verification failed: {check}{hint}"

    # -- the self-motion of an a = 0 singularity -------------------------------------------------
    ON_SELF_MOTION = "on_self_motion", "q_s lies on a self-motion: {ways}"
    NO_SELF_MOTION_AT_RANK = "no_self_motion_at_rank", "no self-motion is traced at rank {rank} (case {case})"
    NO_SELF_MOTION_A_NONZERO = "no_self_motion_a_nonzero", "a ≠ 0: motion along v_n moves the tool (no self-motion)"
    NO_SELF_MOTION = "no_self_motion", "no self-motion through q_s: {stop}"
    SELF_MOTION_REFUSED = "self_motion_refused", "{refused}; {cause}"
    """The direct plan's refusal, then why the self-motion does not help either (the cause's
    reason is the result's)."""
    SELF_MOTION_DOES_NOT_HELP = ("self_motion_does_not_help", "the direction {direction} lies in Im J all along the "
                                 "self-motion through q_s, so moving along it does not help")
    SELF_MOTION_REACHES_NO_POINT = ("self_motion_reaches_no_point", "the self-motion through q_s (joints {joints}) "
                                    "reaches no configuration where the direction {direction} can be produced, "
                                    "{ways}, within {arc:.3g} rad and the joint position limits")

    # -- escapes --------------------------------------------------------------------------------
    NOTHING_TO_ESCAPE = "nothing_to_escape", "nothing to escape: the start already has κ = {kappa:.3g} ≤ {target:g}"
    ESCAPE_CANNOT_HOLD_ORIENTATION = ("escape_cannot_hold_orientation", "the escape direction is a pure rotation "
                                      "here, so it cannot hold the orientation; allowed: hold_orientation: false, "
                                      "or a direction with a position part")
    ESCAPE_NO_DIRECTION = "escape_no_direction", "no escape direction: the direction is zero"
    ESCAPE_PROBE_FAILED = ("escape_probe_failed", "escape: the line along {direction} does not reach κ ≤ {target:g}: "
                           "{cause}; try another goal.escape.direction")
    ESCAPE_NOT_REACHED = ("escape_not_reached", "escape: the line along {direction} does not reach κ ≤ {target:g} "
                          "within {reach:.3g}; try another goal.escape.direction")

    # -- problems that were not planned (batches) ------------------------------------------------
    INVALID_INPUT = "invalid_input", "{message}"
    TIMED_OUT = "timed_out", "{message}"
    WORKER_LOST = "worker_lost", "{message}"
    INTERNAL_ERROR = "internal_error", "{message}"


def _same(a: object, b: object) -> bool:
    if isinstance(a, Why) and isinstance(b, Why):
        return a.same_as(b)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return bool(np.shape(a) == np.shape(b) and np.array_equal(a, b))
    return bool(a == b)


@dataclass(frozen=True, eq=False)
class Why:
    """A :class:`Reason` with the details its sentence is rendered from.

    Attributes:
        reason: the code.
        details: the template's fields (numbers, words, vectors already rendered, or the
            :class:`Why` of a cause), read-only.
        prefix: context rendered before the sentence (``"branch +1: "``).
        suffix: context rendered after it.
    """

    reason: Reason
    details: Mapping[str, object] = field(default_factory=dict)
    prefix: str = ""
    suffix: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.details, MappingProxyType):
            object.__setattr__(self, "details", MappingProxyType(dict(self.details)))

    def render(self, approach: bool = False) -> str:
        """The sentence (``approach``: in an approach's words), causes rendered alike."""
        values = {k: (v.render(approach) if isinstance(v, Why) else v) for k, v in self.details.items()}
        return f"{self.prefix}{self.reason.words(approach).format(**values)}{self.suffix}"

    @property
    def message(self) -> str:
        """:meth:`render` in an exit's words."""
        return self.render()

    def causes(self) -> list[Why]:
        """The :class:`Why` s among the details, in their order."""
        return [v for v in self.details.values() if isinstance(v, Why)]

    def next_step(self, approach: bool = False, tried: tuple[str, ...] = ()) -> str:
        """This reason's hint, else its causes' (depth first), else ``""``; options that start
        with one of ``tried`` (:data:`TRY_FREE`, :data:`TRY_LINE`: what the request has just
        tried) are left out, so the next step is never the one just taken."""
        own = self.reason.next_step(approach, tried)
        if own:
            return own
        return next((step for step in (c.next_step(approach, tried) for c in self.causes()) if step), "")

    def within(self, prefix: str = "", suffix: str = "") -> Why:
        """The same reason with more context around its sentence."""
        return replace(self, prefix=prefix + self.prefix, suffix=self.suffix + suffix)

    def same_as(self, other: Why) -> bool:
        """The same reason for the same details (context aside)."""
        return (self.reason is other.reason and self.details.keys() == other.details.keys()
                and all(_same(v, other.details[k]) for k, v in self.details.items()))


class Outcome:
    """What a stage result says of itself, from its ``status`` and ``why`` fields (a mixin of
    the stage result dataclasses: the task path, the joint path, the timing)."""

    status: Status
    why: Why

    @property
    def ok(self) -> bool:
        """The stage produced its result."""
        return self.status is Status.OK

    @property
    def reason(self) -> Reason:
        """The code of :attr:`why`."""
        return self.why.reason

    @property
    def message(self) -> str:
        """:attr:`why` in one sentence (an exit's words)."""
        return self.why.message
