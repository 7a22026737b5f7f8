"""The cases of the analysis at a configuration (Propositions 3.1/3.2)."""

from __future__ import annotations

from enum import Enum

__all__ = ["Case", "CASES"]


class Case(str, Enum):
    """The case of the analysis at a configuration (Propositions 3.1/3.2), string-valued
    (``"a_nonzero"`` in JSON); :attr:`meaning` says it in the paper's terms."""

    REGULAR = "regular"
    A_NONZERO = "a_nonzero"
    A_ZERO_LINEAR = "a_zero_linear"
    A_ZERO_IMPOSED = "a_zero_imposed"
    A_ZERO_THIRD_ORDER = "a_zero_third_order"
    RANK_DEFICIENT = "rank_deficient_by_more_than_one"
    REDUNDANT_SINGULAR = "redundant_singular"

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)

    @property
    def a_zero(self) -> bool:
        """One of the ``a = 0`` cases of Proposition 3.2."""
        return self in (Case.A_ZERO_LINEAR, Case.A_ZERO_IMPOSED, Case.A_ZERO_THIRD_ORDER)

    @property
    def meaning(self) -> str:
        """One sentence in the paper's terms."""
        return CASES[self.value]


CASES = {
    "regular": "J is invertible: every trajectory can be followed with q̇ = J⁻¹ẋ",
    "a_nonzero": "Proposition 3.1: a ≠ 0, motion along u_n is feasible on the side sign(a)·u_n",
    "a_zero_linear": "Proposition 3.2: a = 0, B ≠ 0; feasibility depends on ẋ(0)ᵀB "
                     "(from rest no acceleration along u_n)",
    "a_zero_imposed": "Proposition 3.2: a = 0, B = 0; ÿ_n(0) = ẋᵀCẋ is imposed",
    "a_zero_third_order": "Proposition 3.2: a = 0, B = 0, C = 0; ÿ_n(0) = 0 for every trajectory, "
                          "the third derivative decides",
    "redundant_singular": "n > m and rank < m: lost task directions with a kernel of dimension n − rank larger "
                          "than their number; the vector form of eq. 7 on the kernel decides which lines can be "
                          "followed (docs/method.md §11)",
    "rank_deficient_by_more_than_one": "rank ≤ n − 2: several lost directions at once; the vector form "
                                       "of eq. 7, U0ᵀẍ = Q(z) + 2B(z, β) + C(β, β), decides which lines "
                                       "can be followed (docs/method.md §11)",
}
"""Each :class:`Case` (by value) and what it means."""
