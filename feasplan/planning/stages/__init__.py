"""The stages of one motion: the task path (1), the joint path (2), the verification (4),
and stages 1–3 on one branch."""
