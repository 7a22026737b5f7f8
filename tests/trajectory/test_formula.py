"""Tests of feasplan.trajectory.formula: values and AD derivatives against closed forms, the grammar
(precedence, associativity, numbers), an independent evaluator on random expression trees,
rejection of malicious and malformed input with located messages, and proof that parsing
never executes anything."""

from __future__ import annotations

import builtins
import math

import casadi as ca
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from feasplan.errors import FeasplanError, InvalidFormula, InvalidInput
from feasplan.trajectory import formula as formula_module
from feasplan.trajectory.formula import (
    ALLOWED_CONSTANTS,
    ALLOWED_FUNCTIONS,
    MAX_DEPTH,
    MAX_EXPONENT,
    MAX_LENGTH,
    parse_formula,
)
from feasplan.trajectory.paths import FormulaPath

TIMES = np.array([0.3, 0.8, 1.4])


def value(text: str, t: float = 0.7, variable: str = "t") -> float:
    """Evaluate a formula at ``t`` through a casadi Function of its own (not FormulaPath's)."""
    sym = ca.SX.sym(variable)
    expr = parse_formula(text, variable, sym)
    return float(ca.Function("f", [sym], [expr])(t))


def rejection(text: str, **kwargs) -> InvalidFormula:
    """Parse ``text`` expecting InvalidFormula and return it."""
    with pytest.raises(InvalidFormula) as info:
        parse_formula(text, **kwargs)
    return info.value


def sech2(t):
    return 1.0 / np.cosh(t) ** 2


# (formula, x, xd, xdd, xddd) as numpy closed forms; None = not checked here
CLOSED_FORMS = [
    ("2 - t^2", lambda t: 2 - t**2, lambda t: -2 * t, lambda t: -2 + 0 * t, lambda t: 0 * t),
    (
        "sin(3*t)*exp(-t)",
        lambda t: np.exp(-t) * np.sin(3 * t),
        lambda t: np.exp(-t) * (3 * np.cos(3 * t) - np.sin(3 * t)),
        lambda t: np.exp(-t) * (-8 * np.sin(3 * t) - 6 * np.cos(3 * t)),
        lambda t: np.exp(-t) * (26 * np.sin(3 * t) - 18 * np.cos(3 * t)),
    ),
    ("t^2^3", lambda t: t**8, lambda t: 8 * t**7, lambda t: 56 * t**6, lambda t: 336 * t**5),
    ("t**2**3", lambda t: t**8, lambda t: 8 * t**7, lambda t: 56 * t**6, lambda t: 336 * t**5),
    ("-t^2", lambda t: -(t**2), lambda t: -2 * t, lambda t: -2 + 0 * t, lambda t: 0 * t),
    ("2*-t", lambda t: -2 * t, lambda t: -2 + 0 * t, lambda t: 0 * t, lambda t: 0 * t),
    ("1e-3*t", lambda t: 1e-3 * t, lambda t: 1e-3 + 0 * t, lambda t: 0 * t, lambda t: 0 * t),
    ("pi", lambda t: np.pi + 0 * t, lambda t: 0 * t, lambda t: 0 * t, lambda t: 0 * t),
    ("e", lambda t: np.e + 0 * t, lambda t: 0 * t, lambda t: 0 * t, lambda t: 0 * t),
    ("2.5E+2 * t^2", lambda t: 250 * t**2, lambda t: 500 * t, lambda t: 500 + 0 * t,
     lambda t: 0 * t),
    ("t^-1", lambda t: 1 / t, lambda t: -1 / t**2, lambda t: 2 / t**3, lambda t: -6 / t**4),
    ("sqrt(t)", np.sqrt, lambda t: 0.5 * t**-0.5, lambda t: -0.25 * t**-1.5,
     lambda t: 0.375 * t**-2.5),
    ("log(t)", np.log, lambda t: 1 / t, lambda t: -1 / t**2, lambda t: 2 / t**3),
    ("exp(2*t)", lambda t: np.exp(2 * t), lambda t: 2 * np.exp(2 * t),
     lambda t: 4 * np.exp(2 * t), lambda t: 8 * np.exp(2 * t)),
    ("cosh(t) - sinh(t)", lambda t: np.exp(-t), lambda t: -np.exp(-t), lambda t: np.exp(-t),
     lambda t: -np.exp(-t)),
    ("tanh(t)", np.tanh, sech2, lambda t: -2 * np.tanh(t) * sech2(t),
     lambda t: (6 * np.tanh(t) ** 2 - 2) * sech2(t)),
    ("tan(t)", np.tan, lambda t: 1 + np.tan(t) ** 2,
     lambda t: 2 * np.tan(t) * (1 + np.tan(t) ** 2),
     lambda t: (2 + 6 * np.tan(t) ** 2) * (1 + np.tan(t) ** 2)),
    ("atan2(t, 1)", np.arctan, lambda t: 1 / (1 + t**2), lambda t: -2 * t / (1 + t**2) ** 2,
     lambda t: (6 * t**2 - 2) / (1 + t**2) ** 3),
    ("atan(t)", np.arctan, lambda t: 1 / (1 + t**2), None, None),
    ("asin(t/2)", lambda t: np.arcsin(t / 2), lambda t: 1 / np.sqrt(4 - t**2), None, None),
    ("acos(t/2)", lambda t: np.arccos(t / 2), lambda t: -1 / np.sqrt(4 - t**2), None, None),
    ("cos(t)^2 + sin(t)^2", lambda t: 1 + 0 * t, lambda t: 0 * t, lambda t: 0 * t,
     lambda t: 0 * t),
    ("pow(t, 3)", lambda t: t**3, lambda t: 3 * t**2, lambda t: 6 * t, lambda t: 6 + 0 * t),
    ("abs(t - 1)", lambda t: np.abs(t - 1), lambda t: np.sign(t - 1), lambda t: 0 * t,
     lambda t: 0 * t),
    ("min(t, 1) + max(t, 1)", lambda t: t + 1, lambda t: 1 + 0 * t, lambda t: 0 * t,
     lambda t: 0 * t),
    ("1 - -t", lambda t: 1 + t, lambda t: 1 + 0 * t, lambda t: 0 * t, lambda t: 0 * t),
    ("(t - 1)*(t + 2)/4", lambda t: (t - 1) * (t + 2) / 4, lambda t: (2 * t + 1) / 4,
     lambda t: 0.5 + 0 * t, lambda t: 0 * t),
]


@pytest.mark.parametrize("case", CLOSED_FORMS, ids=[c[0] for c in CLOSED_FORMS])
def test_values_and_derivatives_match_closed_forms(case):
    """x, ẋ, ẍ and x⃛ from casadi AD equal the hand-derived closed forms at several t."""
    text, *forms = case
    path = FormulaPath([text])
    for t in TIMES:
        outputs = path.derivatives(t)
        assert len(outputs) == 4
        for k, (out, form) in enumerate(zip(outputs, forms, strict=True)):
            assert out.shape == (1,)
            if form is not None:
                np.testing.assert_allclose(out[0], form(t), rtol=1e-10, atol=1e-10,
                                           err_msg=f"{text}: derivative {k} at t={t}")


@pytest.mark.parametrize(
    "text, expected",
    [
        ("1+2*3", 7.0), ("(1+2)*3", 9.0), ("2^3^2", 512.0), ("2**3**2", 512.0),
        ("2^3**2", 512.0), ("-2^2", -4.0), ("(-2)^2", 4.0), ("2*-3", -6.0), ("2^-1", 0.5),
        ("8/4/2", 1.0), ("8-4-2", 2.0), ("--2", 2.0), ("+2", 2.0), ("-+-2", 2.0),
        ("2 - -2", 4.0), ("1e3", 1000.0), ("1E3", 1000.0), (".5e1", 5.0), ("2.5E+2", 250.0),
        ("1e-2", 0.01), ("007", 7.0), ("3.25", 3.25), ("atan2(1, 1)", math.pi / 4),
        ("min(2, 3)", 2.0), ("max(2, 3)", 3.0), ("abs(-3)", 3.0), ("pow(2, 10)", 1024.0),
        ("pi", math.pi), ("e", math.e), ("e^1", math.e), ("2*pi*t", 2 * math.pi * 0.7),
        ("-t^2", -0.49), ("t^2^3", 0.7**8), ("\t( t )\n+ 1 ", 1.7), ("t^100", 0.7**100),
        ("10^-100", 1e-100), ("sqrt(2)^2", 2.0),
    ],
)
def test_precedence_associativity_and_numbers(text, expected):
    """Precedence, right-associative powers, unary signs and number syntax give the
    values of the written mathematics."""
    assert value(text) == pytest.approx(expected, rel=1e-12, abs=1e-300)


def test_parse_formula_returns_scalar_sx_in_the_given_symbol():
    """The result is a (1, 1) SX depending on the given symbol only; a fresh symbol is made
    when none is given; any scalar SX can stand for the variable."""
    s = ca.SX.sym("s")
    expr = parse_formula("3*s + 1", variable="s", symbol=s)
    assert isinstance(expr, ca.SX) and expr.shape == (1, 1)
    assert ca.depends_on(expr, s)
    free = ca.symvar(parse_formula("t^2"))
    assert [str(x) for x in free] == ["t"]
    tau = ca.SX.sym("tau")
    scaled = parse_formula("t^2", symbol=2 * tau)
    assert float(ca.Function("f", [tau], [scaled])(1.5)) == pytest.approx(9.0)
    err = rejection("t + 1", variable="s")
    assert "'t'" in str(err) and "allowed: s, pi, e" in str(err)


@pytest.mark.parametrize("variable", ["", "pi", "e", "sin", "2x", "t-1", "tä", None, 3])
def test_bad_variable_names_are_rejected(variable):
    """The variable must be an ASCII identifier that is not a constant or function name."""
    with pytest.raises(InvalidFormula, match="variable must be an ASCII identifier"):
        parse_formula("1", variable=variable)


@pytest.mark.parametrize("symbol", [ca.SX.sym("v", 2), ca.MX.sym("t"), 1.0])
def test_bad_symbol_is_rejected(symbol):
    """symbol must be a scalar casadi.SX."""
    with pytest.raises(InvalidInput, match="symbol must be a scalar casadi.SX"):
        parse_formula("t", symbol=symbol)


@pytest.mark.parametrize("text", [None, 1.5, b"t", ["t"]])
def test_non_string_formula_is_rejected(text):
    """A formula must be a str; the error is an InvalidFormula with no position."""
    err = rejection(text)
    assert "formula must be a str" in str(err) and err.column is None


# (formula, what the message must name, 1-based column)
REJECTIONS = [
    ("__import__('os').system('touch /tmp/pwned')", "'__import__'", 1),
    ("t.real", "'.'", 2),
    ("().__class__", "')'", 2),
    ("[1]", "'['", 1),
    ("'a'", "\"'\"", 1),
    ('"a"', "'\"'", 1),
    ("lambda: 1", "'lambda'", 1),
    ("import os", "'import'", 1),
    ("os.system('ls')", "'os'", 1),
    ("2t", "'t'", 2),
    ("2 3", "'3'", 3),
    ("t(2)", "'('", 2),
    ("0x10", "'x10'", 2),
    ("1.2.3", "'.3'", 4),
    ("t if t else 1", "'if'", 3),
    ("sin()", "'sin'", 1),
    ("atan2(t)", "'atan2'", 1),
    ("min(t, 1, 2)", "'min'", 1),
    ("sin", "'sin'", 1),
    ("sin t", "'sin'", 1),
    ("t ^ 1000", "'1000'", 5),
    ("t ** -101", "'-101'", 6),
    ("pow(t, 2^10)", "'2^10'", 8),
    ("2^2^2^2^2", "'2^2^2^2'", 3),
    ("1e400", "'1e400'", 1),
    ("1e308*10", "'1e308*10'", 1),
    ("1/0", "'1/0'", 1),
    ("log(0)", "'log(0)'", 1),
    ("sqrt(-1)", "'sqrt(-1)'", 1),
    ("exp(1000)", "'exp(1000)'", 1),
    ("(" * 1000 + "t" + ")" * 999, "nesting deeper than 100", 101),
    ("-" * 150 + "t", "'-'", 101),
    ("", "end of input", 1),
    ("   ", "end of input", 4),
    ("t;1", "';'", 2),
    ("t = 1", "'='", 3),
    ("t == 1", "'='", 3),
    ("t < 1", "'<'", 3),
    ("t @ t", "'@'", 3),
    ("t % 2", "'%'", 3),
    ("{}", "'{'", 1),
    ("sinx", "'sinx'", 1),
    ("Sin(t)", "'Sin'", 1),
    ("x", "'x'", 1),
    ("t²", "'²'", 2),
    ("t\u200b+1", "U+200B", 2),
    ("ｔ", "U+FF54", 1),
    ("t\x00", "U+0000", 2),
    ("t,1", "','", 2),
    ("(t, 1)", "','", 3),
    ("(t", "'('", 1),
    ("sin(t", "'('", 4),
    ("sin(t;", "';'", 6),
    ("t)", "')'", 2),
    ("t+", "end of input", 3),
    ("*t", "'*'", 1),
    ("t***2", "'*'", 4),
    ("t^", "end of input", 3),
    ("1e", "'e'", 2),
]


@pytest.mark.parametrize("text, token, column", REJECTIONS,
                         ids=[repr(r[0])[:30] for r in REJECTIONS])
def test_rejections_name_token_and_column_with_caret(text, token, column):
    """Malicious and malformed formulas raise InvalidFormula whose first line quotes the
    formula, names the offending token and its column, followed by a caret display."""
    err = rejection(text)
    assert isinstance(err, FeasplanError) and isinstance(err, ValueError)
    first, shown, caret = str(err).split("\n")
    assert first == err.short
    assert first.startswith(f"formula {formula_module._shorten(text)!r}: ")
    assert token in first
    assert f"column {column}" in first
    assert err.column == column and err.formula == text
    assert caret.strip() == "^"
    if len(text) <= 72 and text.isascii() and text.isprintable():
        assert shown == "  " + text
        assert caret.index("^") == 2 + column - 1


def test_message_format_of_the_documented_example():
    """The module docstring's example, character for character (first line prefix)."""
    err = rejection("2 + foo(t)")
    lines = str(err).split("\n")
    assert lines[0].startswith(
        "formula '2 + foo(t)': unknown name 'foo' at column 5; allowed: t, pi, e and the "
        "functions sin, cos, "
    )
    assert lines[1:] == ["  2 + foo(t)", "      ^"]
    assert err.token == "foo"
    for name in [*ALLOWED_CONSTANTS, *ALLOWED_FUNCTIONS]:
        assert name in lines[0]


def test_suggestions_for_near_misses():
    """Misspelt and wrongly-cased names get a 'did you mean' hint."""
    assert "did you mean 'sin'" in str(rejection("sinx(t)"))
    assert "did you mean 'sqrt'" in str(rejection("sqr(t)"))
    assert "did you mean 't'" in str(rejection("T"))
    assert "keywords" in str(rejection("lambda"))


def test_too_long_input_is_rejected_before_parsing():
    """Over MAX_LENGTH characters is rejected with the length, the limit and a short quote."""
    err = rejection("t+" * 2500)
    assert "5000 characters" in err.short and f"at most {MAX_LENGTH}" in err.short
    assert err.column == MAX_LENGTH + 1
    assert len(err.short) < 200
    assert value("+".join(["t"] * 1000)) == pytest.approx(700.0)  # 1999 chars: fine


def test_limits_are_inclusive():
    """MAX_DEPTH levels and |exponent| = MAX_EXPONENT are accepted, one more is not."""
    assert value("(" * (MAX_DEPTH - 1) + "t" + ")" * (MAX_DEPTH - 1)) == pytest.approx(0.7)
    rejection("(" * MAX_DEPTH + "t" + ")" * MAX_DEPTH)
    assert value(f"t^{MAX_EXPONENT:g}") == pytest.approx(0.7**100)
    assert value(f"t^-{MAX_EXPONENT:g}") == pytest.approx(0.7**-100)
    rejection(f"t^{MAX_EXPONENT + 1:g}")


def test_parsing_executes_nothing(tmp_path):
    """With eval, exec, compile and open booby-trapped and __import__ spied on, parsing
    valid and malicious formulas calls none of the traps, imports nothing but the numpy
    that casadi's own C wrappers look up, and never creates a sentinel file that the
    attacks would create if executed."""
    sentinel = tmp_path / "pwned"
    calls: list[str] = []
    imported: list[str] = []
    real_import = builtins.__import__

    def trap(name):
        def raiser(*args, **kwargs):
            calls.append(name)
            raise AssertionError(f"{name} called during parsing")
        return raiser

    def spy(name, *args, **kwargs):
        imported.append(name)
        return real_import(name, *args, **kwargs)

    attacks = [
        f"__import__('os').system('touch {sentinel}')",
        f"open('{sentinel}', 'w')",
        f"exec(\"open('{sentinel}','w')\")",
        "eval('1')+t",
        "compile('1', 'x', 'eval')",
        "().__class__.__bases__[0].__subclasses__()",
        "t.__class__",
        "globals()",
        "breakpoint()",
        "os.system('touch /tmp/pwned')",
    ]
    traps = {name: trap(name) for name in ("eval", "exec", "compile", "open")}
    traps["__import__"] = spy
    saved = {name: getattr(builtins, name) for name in traps}
    try:
        for name, replacement in traps.items():  # plain setattr: monkeypatch imports lazily
            setattr(builtins, name, replacement)
        expr = parse_formula("sin(3*t)*exp(-t) + atan2(t, 2)^2 - pi*e")
        results = []
        for attack in attacks:
            try:
                parse_formula(attack)
                results.append("parsed")
            except InvalidFormula:
                results.append("rejected")
    finally:
        for name, original in saved.items():
            setattr(builtins, name, original)
    assert calls == []
    assert set(imported) <= {"numpy"}
    assert results == ["rejected"] * len(attacks)
    assert expr.shape == (1, 1)
    assert not sentinel.exists()


# ---------------------------------------------------------------- FormulaPath


def test_formula_path_shapes_and_many_times():
    """evaluate(s) gives (m,) arrays; evaluate_many(N times) gives (N, m) arrays whose rows
    equal the scalar evaluations."""
    path = FormulaPath(["2 - t^2", "sin(3*t)*exp(-t)", "pi"], s_end=2.0)
    assert path.dim == 3 and path.formulas == ("2 - t^2", "sin(3*t)*exp(-t)", "pi")
    assert [a.shape for a in path.evaluate(0.5)] == [(3,)] * 3
    batch = path.evaluate_many(TIMES)
    assert [a.shape for a in batch] == [(3, 3)] * 3
    for j, t in enumerate(TIMES):
        for k in range(3):
            np.testing.assert_allclose(batch[k][j], path.evaluate(t)[k], rtol=1e-14)


def test_derivatives_agree_with_finite_differences():
    """AD derivatives of compound formulas agree with central differences of the values
    (an independent check beyond the closed forms)."""
    path = FormulaPath(["sqrt(1 + t^2)*cos(t)/(2 + sin(t))", "atan2(sin(t), 1 + t)*tanh(t)"], s_end=2.0)
    h = 1e-5
    for t in TIMES:
        _, xd, xdd = path.evaluate(t)
        xp, xdp, _ = path.evaluate(t + h)
        xm, xdm, _ = path.evaluate(t - h)
        np.testing.assert_allclose(xd, (xp - xm) / (2 * h), rtol=1e-7, atol=1e-8)
        np.testing.assert_allclose(xdd, (xdp - xdm) / (2 * h), rtol=1e-7, atol=1e-8)


def test_formula_path_errors_name_the_coordinate():
    """A bad formula is reported under its field path trajectory.x[i], with its column."""
    with pytest.raises(InvalidFormula) as info:
        FormulaPath(["t", "2 + foo(t)"])
    err = info.value
    assert str(err).startswith("trajectory.x[1]: formula '2 + foo(t)': unknown name 'foo' at column 5")
    assert err.short.startswith("trajectory.x[1]: ") and "\n" not in err.short
    assert err.column == 5 and err.token == "foo" and err.field == "trajectory.x[1]"
    for texts in ("t", [], None):
        with pytest.raises(InvalidInput, match="trajectory.x"):
            FormulaPath(texts)
    with pytest.raises(InvalidInput, match=r"trajectory.x\[0\]: must be a formula"):
        FormulaPath([[1.0]])
    assert FormulaPath([1.5, 2]).formulas == ("1.5", "2")  # numbers are constant formulas


def test_tables_are_documented_and_read_only():
    """Every allowed function has an arity matching its signature and the tables are
    immutable."""
    for name, entry in ALLOWED_FUNCTIONS.items():
        assert entry.signature.startswith(name + "(")
        assert entry.signature.split(")")[0].count(",") + 1 == entry.arity
        arguments = ", ".join(["0.5"] * entry.arity)
        assert math.isfinite(value(f"{name}({arguments})"))
    assert set(ALLOWED_CONSTANTS) == {"pi", "e"}
    with pytest.raises(TypeError):
        ALLOWED_FUNCTIONS["eval"] = None  # type: ignore[index]
    with pytest.raises(TypeError):
        ALLOWED_CONSTANTS["x"] = 1.0  # type: ignore[index]


# ---------------------------------------------------------------- property tests

# An expression tree is a tuple: ("num", v), ("var",), ("const", name), ("neg", a),
# ("bin", op, a, b), ("pow", a, exponent), ("call", name, *args).
UNARY_FUNCS = ["sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp",
               "log", "sqrt", "abs"]
BINARY_FUNCS = ["atan2", "min", "max", "pow"]
MATH = {
    "sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin, "acos": math.acos,
    "atan": math.atan, "sinh": math.sinh, "cosh": math.cosh, "tanh": math.tanh,
    "exp": math.exp, "log": math.log, "sqrt": math.sqrt, "abs": abs, "atan2": math.atan2,
    "min": min, "max": max, "pow": math.pow,
}

numbers = st.one_of(
    st.integers(0, 20).map(float),
    st.floats(0, 10, allow_nan=False, allow_infinity=False),
    st.sampled_from([1e-3, 2.5e2, 0.125, 1e-5]),
).map(lambda v: ("num", v))
leaves = st.one_of(numbers, st.just(("var",)), st.sampled_from([("const", "pi"), ("const", "e")]))
small_literal = st.sampled_from([0.0, 1.0, 2.0, 3.0, 0.5, 1.5]).map(lambda v: ("num", v))
exponents = st.one_of(
    small_literal,
    small_literal.map(lambda n: ("neg", n)),
    st.tuples(st.just("pow"), small_literal, small_literal),  # exercises right-assoc
)


def extend(children):
    return st.one_of(
        st.tuples(st.just("neg"), children),
        st.tuples(st.just("bin"), st.sampled_from("+-*/"), children, children),
        st.tuples(st.just("pow"), children, exponents),
        st.tuples(st.just("call"), st.sampled_from(UNARY_FUNCS), children),
        st.tuples(st.just("call"), st.sampled_from(BINARY_FUNCS), children, children),
    )


trees = st.recursive(leaves, extend, max_leaves=10)


def precedence(node) -> int:
    kind = node[0]
    if kind == "pow":
        return 40
    if kind == "neg":
        return 30
    if kind == "bin":
        return 20 if node[1] in "*/" else 10
    return 100


def render(node, full: bool, power: str, space: str) -> str:
    """Write a tree as text: minimal parentheses from the documented precedences (or all of
    them when ``full``)."""
    def wrap(child, needed):
        text = render(child, full, power, space)
        return f"({text})" if needed or (full and precedence(child) < 100) else text

    kind = node[0]
    if kind == "num":
        return repr(node[1])
    if kind == "var":
        return "t"
    if kind == "const":
        return node[1]
    if kind == "neg":
        return "-" + wrap(node[1], precedence(node[1]) < 30)
    if kind == "bin":
        p = precedence(node)
        left = wrap(node[2], precedence(node[2]) < p)
        right = wrap(node[3], precedence(node[3]) <= p)
        return f"{left}{space}{node[1]}{space}{right}"
    if kind == "pow":
        base = wrap(node[1], precedence(node[1]) <= 40)
        exponent = wrap(node[2], precedence(node[2]) < 30)  # -2 and 2^3 need none
        return f"{base}{power}{exponent}"
    args = f",{space}".join(render(a, full, power, space) for a in node[2:])
    return f"{node[1]}({args})"


class Discard(Exception):
    """The independent evaluator met a domain error or a non-finite intermediate."""


def evaluate_tree(node, t: float, sizes: list[float]) -> float:
    """Evaluate a tree with the math module; record |intermediate| values in ``sizes``."""
    kind = node[0]
    try:
        if kind == "num":
            result = node[1]
        elif kind == "var":
            result = t
        elif kind == "const":
            result = {"pi": math.pi, "e": math.e}[node[1]]
        elif kind == "neg":
            result = -evaluate_tree(node[1], t, sizes)
        elif kind == "bin":
            a = evaluate_tree(node[2], t, sizes)
            b = evaluate_tree(node[3], t, sizes)
            if node[1] == "+":
                result = a + b
            elif node[1] == "-":
                result = a - b
            elif node[1] == "*":
                result = a * b
            else:
                result = a / b
        elif kind == "pow":
            result = math.pow(evaluate_tree(node[1], t, sizes), evaluate_tree(node[2], t, sizes))
        else:
            args = [evaluate_tree(a, t, sizes) for a in node[2:]]
            if node[1] == "pow" and abs(args[1]) > MAX_EXPONENT:
                raise Discard
            if node[1] == "atan2" and args[0] == 0.0 and args[1] <= 0.0:
                raise Discard  # branch cut: the sign of a zero decides ±π, and casadi
                #                folds -0 and 0*t to +0 at build time
            result = MATH[node[1]](*args)
    except (ValueError, OverflowError, ZeroDivisionError):
        raise Discard from None
    if not math.isfinite(result) or abs(result) > 1e150:
        raise Discard
    sizes.append(abs(result))
    return result


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tree=trees, t=st.floats(-3, 3), full=st.booleans(), power=st.sampled_from(["^", "**"]),
       space=st.sampled_from(["", " "]))
def test_random_trees_match_an_independent_evaluator(tree, t, full, power, space):
    """Random expression trees written as text (minimal or full parentheses, ^ or **)
    parse to expressions whose value equals a direct evaluation of the tree."""
    sizes: list[float] = []
    try:
        expected = evaluate_tree(tree, t, sizes)
    except Discard:
        assume(False)
    text = render(tree, full, power, space)
    if len(text) > MAX_LENGTH:
        assume(False)
    got = value(text, t)
    scale = 1.0 + max(sizes)
    assert abs(got - expected) <= 1e-9 * scale, (text, got, expected)


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=" t0123456789.eE+-*/^(),sinqrtapoxw_;='[]²\t", max_size=30))
def test_fuzzed_text_either_parses_or_raises_invalid_formula(text):
    """Arbitrary text never crashes the parser: it returns a scalar SX or raises
    InvalidFormula with a column inside the text (or just past its end)."""
    try:
        expr = parse_formula(text)
    except InvalidFormula as err:
        assert 1 <= err.column <= len(text) + 1
        assert err.short.startswith("formula ") and "\n" not in err.short
    else:
        assert isinstance(expr, ca.SX) and expr.shape == (1, 1)
