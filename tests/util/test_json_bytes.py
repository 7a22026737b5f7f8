"""feasplan.util.json_bytes: orjson and the standard library write the same document."""

from __future__ import annotations

import json
import math

import numpy as np

import feasplan.util.json_bytes as jb

DOC = {"name": "exit", "t": [0.0, 1e-05, 0.25, 1.0], "q": [[-0.0, 1.5707963267948966]], "n": 3, "ok": True,
       "none": None, "nested": {"k": [1, 2.5e300, -7e-300]}, "text": "σ_n = 0 — ü"}


def test_both_encoders_give_the_same_document(monkeypatch):
    fast = jb.json_bytes(DOC)
    monkeypatch.setattr(jb, "_orjson", None)
    slow = jb.json_bytes(DOC)
    assert json.loads(fast) == json.loads(slow) == DOC
    assert b"\n" not in fast and b"\n" not in slow  # one line each


def test_non_finite_numbers_are_null_and_numpy_is_lists(monkeypatch):
    doc = {"a": math.nan, "b": [math.inf, -math.inf, 1.0], 3: "int key"}
    for encoder in ("orjson", "json"):
        if encoder == "json":
            monkeypatch.setattr(jb, "_orjson", None)
        assert json.loads(jb.json_bytes(doc)) == {"a": None, "b": [None, None, 1.0], "3": "int key"}
    monkeypatch.undo()
    assert json.loads(jb.json_bytes({"x": np.array([1.5, 2.0])})) == {"x": [1.5, 2.0]}
