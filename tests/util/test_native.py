"""Native code from casadi Functions: compiled with the system's compiler, cached on disk, the
same numbers as casadi's virtual machine; off, failed or in the background, the machine runs."""

from __future__ import annotations

import os
import time

import casadi as ca
import numpy as np
import pytest

from feasplan.util import native


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("FEASPLAN_CACHE", str(tmp_path))
    monkeypatch.delenv("FEASPLAN_NATIVE", raising=False)
    return tmp_path


def sample_function(name: str = "sample") -> ca.Function:
    x = ca.SX.sym("x", 3)
    return ca.Function(name, [x], [ca.vertcat(ca.sin(x[0]) * ca.exp(x[1]), x[2] ** 3 / (1 + x[0] ** 2)),
                                   ca.mtimes(x, x.T)])


needs_compiler = pytest.mark.skipif(native.compiler() is None, reason="no C compiler on PATH")


@needs_compiler
def test_compiled_once_cached_and_the_same_numbers(cache):
    function = sample_function()
    compiled = native.native_function(function)
    assert compiled is not None
    (library,) = [p for p in os.listdir(cache) if p.endswith(".so")]
    stamp = os.path.getmtime(cache / library)
    x = np.array([0.3, -1.2, 2.5])
    for a, b in zip(function(x), compiled(x)):
        assert np.array_equal(np.asarray(a), np.asarray(b))  # bit for bit
    assert native.native_function(sample_function()) is not None  # the same expression: the cache
    assert os.path.getmtime(cache / library) == stamp and len(os.listdir(cache)) == 1


@needs_compiler
def test_in_the_background_the_machine_runs_until_the_library_is_there(cache):
    holder = native.NativeWhenReady(sample_function("background"))
    assert holder.native is None and holder.current() is holder.function
    deadline = time.monotonic() + 60
    while holder.current() is holder.function and time.monotonic() < deadline:
        time.sleep(0.2)
    assert holder.current() is not holder.function
    assert not [p for p in os.listdir(cache) if p.endswith(".lock") or p.startswith(".build-")]


def test_off_or_failing_gives_none_and_leaves_nothing(cache, monkeypatch, caplog):
    monkeypatch.setenv("FEASPLAN_NATIVE", "0")
    assert native.native_function(sample_function()) is None
    monkeypatch.setenv("FEASPLAN_NATIVE", "1")
    monkeypatch.setenv("CC", "false")  # a "compiler" that always fails
    assert native.native_function(sample_function("fails")) is None
    assert "compiling fails failed" in caplog.text
    assert not [p for p in os.listdir(cache) if p.endswith((".so", ".part"))]
