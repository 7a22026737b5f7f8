"""The whitelist formula parser: user-written strings → casadi expressions.

A trajectory in a problem file or on the command line is written as one formula per task
coordinate, e.g. ``x: ["2 - t^2", "0.1*sin(3*t)*exp(-t)"]``. This module turns such a
string into a scalar ``casadi.SX`` in one variable (default ``t`` [s]) with a hand-written
tokenizer and a Pratt (precedence-climbing) parser. Nothing of Python is involved: no
``eval``, ``exec``, ``compile`` or ``ast``; the parser only ever *builds* casadi
expressions from a fixed table, so a formula cannot name, import or call anything else.

Grammar (``^`` and ``**`` are the same operator)::

    formula  := expr END
    expr     := expr ("+" | "-") expr          # left-assoc, binding power 10
              | expr ("*" | "/") expr          # left-assoc, binding power 20
              | ("+" | "-") expr               # prefix, binding power 30
              | expr ("^" | "**") expr         # right-assoc, binding power 40
              | NUMBER | VARIABLE | CONSTANT
              | FUNCTION "(" [expr ("," expr)*] ")"
              | "(" expr ")"
    NUMBER   := DIGITS ["." DIGITS] [("e"|"E") ["+"|"-"] DIGITS]
              | "." DIGITS [("e"|"E") ["+"|"-"] DIGITS]

So ``t^2^3`` is ``t^(2^3)``, ``-t^2`` is ``-(t^2)``, ``2*-t`` and ``t^-1`` are allowed and
``-2^2`` is ``-4`` (as in Python and in mathematics). A decimal point needs digits after
it (``.5`` and ``0.5`` are numbers, ``5.`` is not). Only ASCII is accepted; spaces,
tabs and line breaks separate tokens. Names are the variable, the constants of
:data:`ALLOWED_CONSTANTS` and the functions of :data:`ALLOWED_FUNCTIONS`.

Rejected, each with :class:`~feasplan.errors.InvalidFormula`: unknown names (``foo``,
``__import__``, ``lambda``), any character outside the grammar (``.`` outside a number,
``[ ] { }``, quotes, ``;``, ``=``, ``:``, non-ASCII), implicit multiplication (``2t``,
``t(1)``, ``2 3``), commas outside a call, trailing input, a function with the wrong number
of arguments or without parentheses, empty input, input longer than
:data:`MAX_LENGTH` characters, nesting deeper than :data:`MAX_DEPTH`, a constant exponent
of absolute value above :data:`MAX_EXPONENT` (``t^1000``, ``pow(t, 2^10)``) and any
constant (sub)expression that is not finite (``1e400``, ``1/0``, ``log(0)``,
``exp(1000)``).

Error messages. ``str(err)`` is three lines (one for errors without a position, such as a
formula that is not a str): a self-contained first line that quotes the formula, names the
offending token and its 1-based column and says what is allowed, then the formula (a
window of it if long) and a caret under the token::

    formula '2 + foo(t)': unknown name 'foo' at column 5; allowed: t, pi, e and ...
      2 + foo(t)
          ^

Every :class:`InvalidFormula` raised here also carries ``err.short`` (the first line
alone, for one-line displays such as the CLI), ``err.formula`` (the text),
``err.column`` (1-based, or ``None`` when the error has no position) and ``err.token``
(the offending token's text, or ``None``).
"""

from __future__ import annotations

import keyword
import math
from collections.abc import Callable
from dataclasses import dataclass
from types import MappingProxyType
from typing import NamedTuple, NoReturn

import casadi as ca

from ..errors import InvalidFormula, InvalidInput, did_you_mean

__all__ = [
    "ALLOWED_CONSTANTS",
    "ALLOWED_FUNCTIONS",
    "MAX_DEPTH",
    "MAX_EXPONENT",
    "MAX_LENGTH",
    "AllowedFunction",
    "parse_formula",
]

MAX_LENGTH = 2000
"""Longest accepted formula [characters]."""

MAX_DEPTH = 100
"""Deepest accepted nesting of parentheses, calls, signs and powers."""

MAX_EXPONENT = 100.0
"""Largest accepted absolute value of a constant exponent (``t^100`` is fine, ``t^101`` not)."""


class AllowedFunction(NamedTuple):
    """One entry of :data:`ALLOWED_FUNCTIONS`.

    Attributes:
        arity: the number of arguments.
        apply: the casadi function building the expression from ``arity`` SX scalars.
        signature: how to call it, for help text (``"atan2(y, x)"``).
    """

    arity: int
    apply: Callable[..., ca.SX]
    signature: str


def _power(base: ca.SX, exponent: ca.SX) -> ca.SX:
    return base**exponent


ALLOWED_FUNCTIONS: MappingProxyType[str, AllowedFunction] = MappingProxyType(
    {
        "sin": AllowedFunction(1, ca.sin, "sin(x)"),
        "cos": AllowedFunction(1, ca.cos, "cos(x)"),
        "tan": AllowedFunction(1, ca.tan, "tan(x)"),
        "asin": AllowedFunction(1, ca.asin, "asin(x)"),
        "acos": AllowedFunction(1, ca.acos, "acos(x)"),
        "atan": AllowedFunction(1, ca.atan, "atan(x)"),
        "atan2": AllowedFunction(2, ca.atan2, "atan2(y, x)"),
        "sinh": AllowedFunction(1, ca.sinh, "sinh(x)"),
        "cosh": AllowedFunction(1, ca.cosh, "cosh(x)"),
        "tanh": AllowedFunction(1, ca.tanh, "tanh(x)"),
        "exp": AllowedFunction(1, ca.exp, "exp(x)"),
        "log": AllowedFunction(1, ca.log, "log(x)  (natural)"),
        "sqrt": AllowedFunction(1, ca.sqrt, "sqrt(x)"),
        "abs": AllowedFunction(1, ca.fabs, "abs(x)"),
        "min": AllowedFunction(2, ca.fmin, "min(a, b)"),
        "max": AllowedFunction(2, ca.fmax, "max(a, b)"),
        "pow": AllowedFunction(2, _power, "pow(x, y)  (= x^y)"),
    }
)
"""The only callable names: ``name -> (arity, casadi function, signature)``."""

ALLOWED_CONSTANTS: MappingProxyType[str, float] = MappingProxyType({"pi": math.pi, "e": math.e})
"""The only constant names: ``pi`` = π and ``e`` = exp(1)."""

# --------------------------------------------------------------------------- tokenizer

_NUM, _NAME, _OP, _END, _BAD = "number", "name", "operator", "end", "bad"
_DIGITS = frozenset("0123456789")
_NAME_START = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_")
_NAME_REST = _NAME_START | _DIGITS
_SPACE = frozenset(" \t\r\n")
_OPERATORS = frozenset("+-*/^(),")
_BAD_HINTS = {
    ".": "attribute access is not supported; a decimal point needs digits after it",
    "'": "strings are not supported",
    '"': "strings are not supported",
    "[": "brackets are not supported; group with ( )",
    "]": "brackets are not supported; group with ( )",
    "{": "braces are not supported; group with ( )",
    "}": "braces are not supported; group with ( )",
    ";": "a formula is a single expression",
    "=": "assignments and comparisons are not supported",
    "<": "comparisons are not supported",
    ">": "comparisons are not supported",
    "!": "comparisons are not supported",
    ":": "a formula is a single expression",
}
_ALLOWED_OPS_TEXT = "+ - * / ^ ** ( ) ,"


@dataclass(frozen=True)
class _Token:
    kind: str
    text: str
    pos: int  # 0-based index of the first character
    value: float = 0.0  # numbers only

    @property
    def end(self) -> int:
        return self.pos + len(self.text)


def _scan_number(text: str, i: int) -> int:
    """Return the end of the number starting at ``i`` (a digit, or '.' before a digit)."""
    n = len(text)
    j = i
    while j < n and text[j] in _DIGITS:
        j += 1
    if j + 1 < n and text[j] == "." and text[j + 1] in _DIGITS:
        j += 1
        while j < n and text[j] in _DIGITS:
            j += 1
    if j < n and text[j] in "eE":
        k = j + 1
        if k < n and text[k] in "+-":
            k += 1
        if k < n and text[k] in _DIGITS:
            while k < n and text[k] in _DIGITS:
                k += 1
            j = k
    return j


def _tokenize(text: str) -> list[_Token]:
    """Split ``text`` into tokens; characters outside the grammar become ``_BAD`` tokens.

    The tokenizer never raises: the parser reports a bad token when it reaches it, so the
    first problem *from the left* is the one named.
    """
    tokens: list[_Token] = []
    n = len(text)
    i = 0
    while i < n:
        c = text[i]
        if c in _SPACE:
            i += 1
        elif c in _DIGITS or (c == "." and i + 1 < n and text[i + 1] in _DIGITS):
            j = _scan_number(text, i)
            word = text[i:j]
            tokens.append(_Token(_NUM, word, i, float(word)))  # ASCII digits only
            i = j
        elif c in _NAME_START:
            j = i + 1
            while j < n and text[j] in _NAME_REST:
                j += 1
            tokens.append(_Token(_NAME, text[i:j], i))
            i = j
        elif c == "*" and text.startswith("**", i):
            tokens.append(_Token(_OP, "**", i))
            i += 2
        elif c in _OPERATORS:
            tokens.append(_Token(_OP, c, i))
            i += 1
        else:
            tokens.append(_Token(_BAD, c, i))
            i += 1
    tokens.append(_Token(_END, "", n))
    return tokens


# --------------------------------------------------------------------------- messages


def _shorten(text: str, width: int = 60) -> str:
    return text if len(text) <= width else text[: width - 3] + "..."


def _display(text: str, pos: int, width: int = 72) -> str:
    """The formula (a window of it if long) and a caret under index ``pos``."""
    shown = "".join(c if " " <= c <= "~" else (" " if c in _SPACE else "?") for c in text)
    start = 0
    if len(shown) > width:
        start = max(0, min(pos - width // 2, len(shown) - width))
    window = shown[start : start + width]
    prefix = "..." if start > 0 else ""
    suffix = "..." if start + width < len(shown) else ""
    caret = " " * (len(prefix) + pos - start) + "^"
    return f"  {prefix}{window}{suffix}\n  {caret}"


def _describe(token: _Token) -> str:
    """How a token is named in a message."""
    if token.kind == _END:
        return "end of input"
    if token.kind == _BAD:
        c = token.text
        if c in _BAD_HINTS:
            return f"character {c!r}"
        if ord(c) > 127:
            return f"non-ASCII character {c!r} (U+{ord(c):04X})"
        if not " " <= c <= "~":
            return f"control character {c!r} (U+{ord(c):04X})"
        return f"character {c!r}"
    if token.kind == _NUM:
        return f"number {_shorten(token.text, 40)!r}"
    if token.kind == _NAME:
        return f"name {_shorten(token.text, 40)!r}"
    return f"{token.text!r}"


def _make_error(text: str, pos: int | None, token: str | None, message: str) -> InvalidFormula:
    """Build an InvalidFormula with the house format and its ``short``/``column`` fields."""
    first = f"formula {_shorten(text)!r}: {message}"
    full = first if pos is None else f"{first}\n{_display(text, pos)}"
    err = InvalidFormula(full)
    err.short = first  # type: ignore[attr-defined]
    err.formula = text  # type: ignore[attr-defined]
    err.column = None if pos is None else pos + 1  # type: ignore[attr-defined]
    err.token = token  # type: ignore[attr-defined]
    return err


def _plain_error(message: str, text: object = None) -> InvalidFormula:
    """An InvalidFormula without a position (bad argument types, bad variable name)."""
    err = InvalidFormula(message)
    err.short = message  # type: ignore[attr-defined]
    err.formula = text if isinstance(text, str) else None  # type: ignore[attr-defined]
    err.column = None  # type: ignore[attr-defined]
    err.token = None  # type: ignore[attr-defined]
    return err


def _allowed_names(variable: str) -> str:
    constants = ", ".join(ALLOWED_CONSTANTS)
    return f"{variable}, {constants} and the functions {', '.join(ALLOWED_FUNCTIONS)}"


# --------------------------------------------------------------------------- parser


@dataclass(frozen=True)
class _Node:
    expr: ca.SX
    start: int  # span [start, end) in the text, for messages
    end: int


_INFIX_BP = {"+": 10, "-": 10, "*": 20, "/": 20, "^": 40, "**": 40}
_PREFIX_BP = 30
_POWER_BP = 40


class _Parser:
    """Pratt parser over the token list; builds SX while it parses."""

    def __init__(self, text: str, variable: str, symbol: ca.SX):
        self.text = text
        self.variable = variable
        self.symbol = symbol
        self.tokens = _tokenize(text)
        self.i = 0

    # -- helpers
    def peek(self) -> _Token:
        return self.tokens[self.i]

    def advance(self) -> _Token:
        token = self.tokens[self.i]
        if token.kind != _END:
            self.i += 1
        return token

    def fail(self, token: _Token, message: str) -> NoReturn:
        raise _make_error(self.text, token.pos, token.text or None, message)

    def fail_span(self, node: _Node, message: str) -> NoReturn:
        raise _make_error(self.text, node.start, self.text[node.start : node.end], message)

    def at(self, token: _Token) -> str:
        return f"{_describe(token)} at column {token.pos + 1}"

    def fail_bad(self, token: _Token) -> NoReturn:
        hint = _BAD_HINTS.get(token.text, "it is not part of the formula grammar")
        self.fail(
            token,
            f"unsupported {self.at(token)} ({hint}); allowed: numbers, names and "
            f"{_ALLOWED_OPS_TEXT}",
        )

    def check_finite(self, node: _Node) -> _Node:
        """Reject a constant (t-independent) subexpression that is inf or nan."""
        if node.expr.is_constant():
            value = float(node.expr)
            if not math.isfinite(value):
                piece = _shorten(self.text[node.start : node.end], 40)
                self.fail_span(
                    node,
                    f"constant subexpression {piece!r} at column {node.start + 1} evaluates "
                    f"to {value} (overflow, division by zero or outside the domain)",
                )
        return node

    def check_exponent(self, node: _Node) -> None:
        if node.expr.is_constant():
            value = float(node.expr)
            if abs(value) > MAX_EXPONENT:
                piece = _shorten(self.text[node.start : node.end], 40)
                self.fail_span(
                    node,
                    f"exponent {piece!r} at column {node.start + 1} is {value:g}; constant "
                    f"exponents must be at most {MAX_EXPONENT:g} in absolute value",
                )

    # -- grammar
    def parse(self) -> ca.SX:
        first = self.peek()
        if first.kind == _END:
            self.fail(first, f"is empty: expected an expression in {self.variable} but found "
                             f"{self.at(first)}")
        node = self.expression(0, 1)
        token = self.peek()
        if token.kind != _END:
            if token.text == ")":
                self.fail(token, f"unmatched {self.at(token)}")
            if token.text == ",":
                self.fail(token, f"unexpected {self.at(token)}; commas only separate "
                                 "function arguments")
            self.fail(token, f"unexpected {self.at(token)} after a complete expression")
        return node.expr

    def expression(self, rbp: int, depth: int) -> _Node:
        token = self.peek()
        if depth > MAX_DEPTH:
            self.fail(token, f"nesting deeper than {MAX_DEPTH} levels at {self.at(token)}")
        left = self.prefix(self.advance(), depth)
        while True:
            token = self.peek()
            if token.kind == _BAD:
                self.fail_bad(token)
            if token.kind in (_NUM, _NAME) or token.text == "(":
                self.fail(
                    token,
                    f"unexpected {self.at(token)}: implicit multiplication is not supported;"
                    " write '*' between factors",
                )
            bp = _INFIX_BP.get(token.text, 0) if token.kind == _OP else 0
            if bp <= rbp:
                return left
            self.advance()
            left = self.infix(token, left, depth)

    def prefix(self, token: _Token, depth: int) -> _Node:
        if token.kind == _NUM:
            if not math.isfinite(token.value):
                self.fail(token, f"{self.at(token)} overflows to inf; numbers must be finite")
            return _Node(ca.SX(token.value), token.pos, token.end)
        if token.kind == _NAME:
            return self.name(token, depth)
        if token.text == "(":
            inner = self.expression(0, depth + 1)
            close = self.peek()
            if close.text != ")":
                self.fail_expected_close(token, close)
            self.advance()
            return _Node(inner.expr, token.pos, close.end)
        if token.text in ("+", "-"):
            operand = self.expression(_PREFIX_BP, depth + 1)
            expr = -operand.expr if token.text == "-" else operand.expr
            return _Node(expr, token.pos, operand.end)
        if token.kind == _BAD:
            self.fail_bad(token)
        if token.kind == _END:
            self.fail(token, f"ends too early: expected a number, name or '(' but found "
                             f"{self.at(token)}")
        self.fail(token, f"expected a number, name or '(' but found {self.at(token)}")

    def fail_expected_close(self, opener: _Token, found: _Token) -> NoReturn:
        if found.kind == _END:
            self.fail(opener, f"unclosed '(' at column {opener.pos + 1}; expected ')' before "
                              "the end of input")
        if found.text == ",":
            self.fail(found, f"unexpected {self.at(found)}; commas only separate function "
                             "arguments")
        self.fail(found, f"expected ')' to close '(' at column {opener.pos + 1} but found "
                         f"{self.at(found)}")

    def name(self, token: _Token, depth: int) -> _Node:
        word = token.text
        if word == self.variable:
            return _Node(self.symbol, token.pos, token.end)
        if word in ALLOWED_CONSTANTS:
            return _Node(ca.SX(ALLOWED_CONSTANTS[word]), token.pos, token.end)
        if word in ALLOWED_FUNCTIONS:
            return self.call(token, ALLOWED_FUNCTIONS[word], depth)
        names = [self.variable, *ALLOWED_CONSTANTS, *ALLOWED_FUNCTIONS]
        folded = {n.lower(): n for n in names}
        if word.lower() in folded:
            hint = f" (did you mean {folded[word.lower()]!r}? names are case-sensitive)"
        else:
            hint = did_you_mean(word, names)
        if keyword.iskeyword(word) or keyword.issoftkeyword(word):
            hint += " (keywords are not part of the formula grammar)"
        allowed = _allowed_names(self.variable)
        self.fail(token, f"unknown {self.at(token)}{hint}; allowed: {allowed}")

    def call(self, token: _Token, function: AllowedFunction, depth: int) -> _Node:
        opener = self.peek()
        if opener.text != "(":
            self.fail(token, f"function {token.text!r} at column {token.pos + 1} must be called "
                             f"with parentheses: {function.signature}")
        self.advance()
        args: list[_Node] = []
        if self.peek().text != ")":
            while True:
                args.append(self.expression(0, depth + 1))
                sep = self.peek()
                if sep.text == ",":
                    self.advance()
                    continue
                if sep.text == ")":
                    break
                if sep.kind == _END:
                    self.fail(opener, f"unclosed '(' of {token.text!r} at column "
                                      f"{opener.pos + 1}; expected ')' before the end of input")
                self.fail(sep, f"expected ',' or ')' in the call of {token.text!r} but found "
                               f"{self.at(sep)}")
        close = self.advance()
        if len(args) != function.arity:
            plural = "argument" if function.arity == 1 else "arguments"
            self.fail(token, f"function {token.text!r} at column {token.pos + 1} takes "
                             f"{function.arity} {plural} ({function.signature}), got {len(args)}")
        if function.apply is _power:
            self.check_exponent(args[1])
        node = _Node(function.apply(*(a.expr for a in args)), token.pos, close.end)
        return self.check_finite(node)

    def infix(self, token: _Token, left: _Node, depth: int) -> _Node:
        op = token.text
        bp = _INFIX_BP[op]
        if op in ("^", "**"):
            right = self.expression(_POWER_BP - 1, depth + 1)  # right-associative
            self.check_exponent(right)
            expr = left.expr**right.expr
        else:
            right = self.expression(bp, depth + 1)
            if op == "+":
                expr = left.expr + right.expr
            elif op == "-":
                expr = left.expr - right.expr
            elif op == "*":
                expr = left.expr * right.expr
            else:
                expr = left.expr / right.expr
        return self.check_finite(_Node(expr, left.start, right.end))


# --------------------------------------------------------------------------- public API


def _check_variable(variable: object) -> str:
    ok = (
        isinstance(variable, str)
        and variable != ""
        and variable[0] in _NAME_START
        and all(c in _NAME_REST for c in variable)
        and variable not in ALLOWED_CONSTANTS
        and variable not in ALLOWED_FUNCTIONS
    )
    if not ok:
        raise _plain_error(
            f"variable must be an ASCII identifier other than "
            f"{', '.join([*ALLOWED_CONSTANTS, *ALLOWED_FUNCTIONS])}, got {variable!r}"
        )
    return variable  # type: ignore[return-value]


def parse_formula(text: str, variable: str = "t", symbol: ca.SX | None = None) -> ca.SX:
    """Parse a whitelist formula into a scalar casadi expression.

    The formula :math:`x(t)` may use numbers, the variable, ``pi``, ``e``, ``+ - * /``,
    ``^`` / ``**`` (right-associative, tighter than unary minus), parentheses and the
    functions of :data:`ALLOWED_FUNCTIONS`; see the module docstring for the grammar.

    Args:
        text: the formula, at most :data:`MAX_LENGTH` ASCII characters, e.g.
            ``"0.1*sin(3*t)*exp(-t)"``.
        variable: the name of the free variable in ``text`` (an ASCII identifier that is
            not a constant or function name).
        symbol: the scalar ``casadi.SX`` (shape ``(1, 1)``) substituted for the variable;
            usually a symbol, but any scalar SX works (e.g. ``s * T`` to rescale time).
            ``None`` creates ``casadi.SX.sym(variable)``.

    Returns:
        The expression, a ``casadi.SX`` of shape ``(1, 1)`` depending on ``symbol`` only.

    Raises:
        InvalidFormula: the text is not a str or breaks the grammar; the message quotes
            the formula, names the offending token and its column, and shows a caret
            (``err.short`` is the one-line form).
        InvalidInput: ``symbol`` is not a scalar ``casadi.SX``.
    """
    variable = _check_variable(variable)
    if symbol is None:
        symbol = ca.SX.sym(variable)
    elif not isinstance(symbol, ca.SX) or symbol.shape != (1, 1):
        shape = getattr(symbol, "shape", None)
        raise InvalidInput(
            f"symbol must be a scalar casadi.SX of shape (1, 1), got {type(symbol).__name__}"
            f"{'' if shape is None else f' of shape {shape}'}"
        )
    if not isinstance(text, str):
        raise _plain_error(
            f"formula must be a str, got {type(text).__name__}: {_shorten(repr(text))}"
        )
    if len(text) > MAX_LENGTH:
        raise _make_error(
            text, MAX_LENGTH, None,
            f"is too long: {len(text)} characters, at most {MAX_LENGTH} allowed (the "
            f"excess starts at column {MAX_LENGTH + 1})",
        )
    return _Parser(text, variable, symbol).parse()
