"""Problem files and folders: a safe YAML loader, and every problem of a batch.

:func:`load_problems` takes files and folders (a folder: its ``*.yaml`` and ``*.yml``
files, sorted by name) and returns one :class:`LoadedProblem` per problem, in file order:
its request, or the one-line reason it is invalid. It never raises for a bad problem, and
one bad problem never hides the others in the same file.

YAML is read with a safe loader that accepts plain YAML only (no tags are executed or even
accepted), rejects duplicate keys, and reads ``1e-6`` as a number (as YAML 1.2 does;
PyYAML alone reads a string). File-level errors start with the file:
``problems/a.yaml: malformed YAML at line 3, column 7: …``.
"""

from __future__ import annotations

import os
import re
import stat
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from ..errors import FeasplanError, InvalidProblem
from ..request.base import Request
from ..util.arrays import short_repr
from .messages import one_line
from .problem import problem_from_mapping
from .schema import usable_name

__all__ = ["LoadedProblem", "PendingProblem", "ProblemOrigin", "load_problems", "iter_problems", "iter_files",
           "iter_pending", "problem_files", "rebuild", "MAX_FILE_BYTES",
           "MAX_DEPTH", "MAX_NODES", "parse_yaml", "YAML_SUFFIXES", "FILE_KEYS"]

YAML_SUFFIXES = (".yaml", ".yml")
"""File name endings picked up from a folder."""

FILE_KEYS = ("problems",)
"""Top-level keys of a file holding a list of problems."""


@dataclass(frozen=True)
class ProblemOrigin:
    """What a problem was built from, enough to build it again elsewhere (picklable: a
    worker process rebuilds the request — casadi objects do not pickle — without reading
    or parsing the file again).

    Attributes:
        document: the problem's mapping as parsed from YAML.
        name: its default name (the file stem, or ``stem-3`` in a list).
        source: ``"file.yaml"`` or ``"file.yaml#3"``.
        base_dir: the folder relative paths in it are resolved against.
    """

    document: object
    name: str
    source: str
    base_dir: str


@dataclass(frozen=True)
class LoadedProblem:
    """One entry of :func:`load_problems`: a problem's request or the reason it is invalid.

    Attributes:
        name: the problem's name (for an invalid one: its ``name:`` if usable, else the
            default from the file name).
        source: ``"file.yaml"`` or ``"file.yaml#3"`` (1-based index in the file's list).
        request: the request, or ``None`` if invalid.
        error: the one-line message, or ``None`` if valid. Exactly one of ``request`` and
            ``error`` is set.
        expect: the outcome the problem is meant to show (``ok`` unless it says ``expect:``).
    """

    name: str
    source: str
    request: Request | None
    error: str | None
    expect: str = "ok"
    origin: ProblemOrigin | None = field(default=None, repr=False, compare=False)
    """What it was built from (``None`` for a file-level error): :func:`rebuild` takes it."""

    def __post_init__(self) -> None:
        if (self.request is None) == (self.error is None):
            raise ValueError("LoadedProblem needs exactly one of request and error")

    @property
    def ok(self) -> bool:
        """True when the problem is valid."""
        return self.request is not None


class _SafeLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """The safe loader (libyaml's parser when PyYAML has it: ~5× faster) that rejects
    duplicate keys and reads ``1e-6`` as a float."""

    def construct_mapping(self, node: yaml.Node, deep: bool = False) -> dict:
        if isinstance(node, yaml.MappingNode):
            seen: set = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    duplicate = key in seen
                except TypeError:  # unhashable: the base class reports it
                    continue
                if duplicate:
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        f"duplicate key {key!r}", key_node.start_mark)
                seen.add(key)
        return super().construct_mapping(node, deep=deep)


_SafeLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^(?:[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+"
               r"|[-+]?\.[0-9][0-9_]*[eE][-+]?[0-9]+)$"),
    list("-+0123456789."))


def parse_yaml(text: str) -> object:
    """Plain YAML data from ``text`` with the loader's rules (no tags, no duplicate keys,
    ``1e-6`` a number); raises ``yaml.YAMLError``."""
    return yaml.load(text, Loader=_SafeLoader)  # noqa: S506 (a SafeLoader subclass)


def _yaml_message(path: str, exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None)
    if not problem:
        return one_line(f"{path}: malformed YAML: {exc}")
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    hint = ""
    if "could not determine a constructor" in problem:
        hint = " (tags are not allowed; plain mappings, lists, strings and numbers only)"
    return one_line(f"{path}: malformed YAML{where}: {problem}{hint}")


@dataclass(frozen=True)
class PendingProblem:
    """A problem parsed but not yet built (:func:`iter_pending`): what a batch needs to make a
    job of it — the builder of the request (validation, the robot) runs where the job runs,
    under its timeout.

    Attributes:
        name: its ``name:`` if usable, else the default from the file name.
        source: ``"file.yaml"`` or ``"file.yaml#3"``.
        expect: its ``expect:`` if a string, else ``ok`` (the build checks it).
        task: its ``task:`` if a string, else ``""``.
        origin: what the worker builds it from (:func:`rebuild`).
    """

    name: str
    source: str
    expect: str
    task: str
    origin: ProblemOrigin


def _pending_checked(item: object, name: str, source: str, base_dir: str) -> LoadedProblem | PendingProblem:
    """The problem as a :class:`PendingProblem` after the shape limits (an error item past
    them, or when it is not a mapping at all)."""
    if _shape_error(item) is not None or not isinstance(item, Mapping):
        return _load_checked(item, name, source, base_dir)
    label = usable_name(item.get("name")) or name
    expect = item.get("expect") if isinstance(item.get("expect"), str) else "ok"
    task = item.get("task") if isinstance(item.get("task"), str) else ""
    return PendingProblem(label, source, expect, task, ProblemOrigin(item, name, source, base_dir))


def _file_error(path: str, stem: str, message: str) -> LoadedProblem:
    return LoadedProblem(stem, path, None, one_line(message))


def rebuild(origin: ProblemOrigin) -> LoadedProblem:
    """The problem built again from its :class:`ProblemOrigin` (in a worker process)."""
    return _load_one(origin.document, origin.name, origin.source, origin.base_dir)


def _load_one(item: object, name: str, source: str, base_dir: str) -> LoadedProblem:
    origin = ProblemOrigin(item, name, source, base_dir)
    label = usable_name(item.get("name")) if isinstance(item, Mapping) else None
    label = label or name
    expect = item.get("expect") if isinstance(item, Mapping) else None
    expect = expect if isinstance(expect, str) else "ok"
    try:
        request, expect = problem_from_mapping(item, name=name, source=source, base_dir=base_dir)
    except InvalidProblem as exc:
        return LoadedProblem(label, source, None, one_line(str(exc)), expect, origin)
    except FeasplanError as exc:  # a lower layer's error not attributed to a field
        return LoadedProblem(label, source, None, one_line(f"problem {label!r} ({source}): {exc}"), expect,
                             origin)
    return LoadedProblem(request.name, source, request, None, expect, origin)


MAX_FILE_BYTES = 16 * 1024 * 1024
"""A problem file larger than this is refused unread (16 MiB: ~50,000 problems)."""

MAX_DEPTH = 32
"""Deepest nesting of lists and mappings a problem file may have (a problem needs 4)."""

MAX_NODES = 200_000
"""Most values one problem may hold once its YAML aliases are expanded (1,000 waypoints of
a 6-DOF arm are 7,000): bounds the memory and time an alias bomb can take."""


def _shape_error(data: object) -> str | None:
    """Why ``data`` is too deep, too large once expanded, or recursive (``None`` if fine).
    Walks the expanded tree at most :data:`MAX_NODES` steps."""
    stack: list[tuple[object, int, tuple[int, ...]]] = [(data, 0, ())]
    count = 0
    while stack:
        value, depth, ancestors = stack.pop()
        count += 1
        if count > MAX_NODES:
            return (f"it expands to more than {MAX_NODES:,} values (YAML aliases repeating data); "
                    "allowed: plain data without alias bombs")
        if isinstance(value, (dict, list)):
            if id(value) in ancestors:
                return "it holds a recursive YAML alias (a value containing itself); allowed: plain data"
            if depth >= MAX_DEPTH:
                return f"it nests lists and mappings deeper than {MAX_DEPTH} levels; allowed: plain problem data"
            children = list(value.keys()) + list(value.values()) if isinstance(value, dict) else value
            inner = (*ancestors, id(value))
            stack.extend((child, depth + 1, inner) for child in children)
    return None


def _load_checked(item: object, name: str, source: str, base_dir: str) -> LoadedProblem:
    """:func:`_load_one` after the shape limits (:data:`MAX_DEPTH`, :data:`MAX_NODES`): a
    problem past them is invalid on its own, without its values in the message."""
    shape = _shape_error(item)
    if shape is None:
        return _load_one(item, name, source, base_dir)
    label = usable_name(item.get("name")) if isinstance(item, Mapping) else None
    return LoadedProblem(label or name, source, None, one_line(f"problem {label or name!r} ({source}): {shape}"))


def _outside_link(path: str) -> str | None:
    """Where ``path`` points when it is a symbolic link out of the folder that holds it (a
    batch of a folder must not read, and echo in its messages, files planted elsewhere);
    ``None`` otherwise."""
    if not os.path.islink(path):
        return None
    folder = os.path.realpath(os.path.dirname(os.path.abspath(path)))
    target = os.path.realpath(path)
    return None if os.path.commonpath([folder, target]) == folder else target


def _load_file(path: str, pending: bool = False) -> list[LoadedProblem] | list[LoadedProblem | PendingProblem]:
    """The problems of one file: built (:class:`LoadedProblem`), or with ``pending`` parsed
    only (:class:`PendingProblem`; file-level and shape errors are error items either way)."""
    check = _pending_checked if pending else _load_checked
    stem = Path(path).stem
    base_dir = os.path.dirname(path) or "."
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):  # /dev/zero, a FIFO: read until memory runs out
            return [_file_error(path, stem, f"{path}: not a problem file (not a regular file); allowed: a "
                                            f"YAML or JSON file")]
        outside = _outside_link(path)
        if outside:
            return [_file_error(path, stem, f"{path}: not read: a symbolic link out of its folder (to "
                                            f"{outside!r}); give the file itself")]
        size = info.st_size
        if size > MAX_FILE_BYTES:
            return [_file_error(path, stem, f"{path}: the file is {size / 2**20:.1f} MiB; allowed: at most "
                                            f"{MAX_FILE_BYTES // 2**20} MiB per problem file (split it)")]
        text = Path(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        return [_file_error(path, stem, f"{path}: cannot read the file: {exc}")]
    try:
        data = parse_yaml(text)
    except yaml.YAMLError as exc:
        return [_file_error(path, stem, _yaml_message(path, exc))]
    except (ValueError, RecursionError) as exc:  # huge integers, absurd nesting
        return [_file_error(path, stem, f"{path}: unreadable YAML: {exc}")]
    allowed = "one problem (a mapping) or a list of problems under the key problems"
    if data is None:
        return [_file_error(path, stem, f"{path}: the file is empty; allowed: {allowed}")]
    if isinstance(data, Mapping) and "problems" in data:
        extra = [k for k in data if k not in FILE_KEYS]
        if extra:
            return [_file_error(path, stem, f"{path}: unknown top-level key {extra[0]!r} next "
                                            "to 'problems'; allowed: problems only (a "
                                            "problem's keys go inside its list item)")]
        items = data["problems"]
        if not isinstance(items, list) or not items:
            return [_file_error(path, stem, f"{path}: problems must be a non-empty list of "
                                            f"problems, got {short_repr(items)}; allowed: "
                                            f"{allowed}")]
        return [check(item, f"{stem}-{i}", f"{path}#{i}", base_dir)
                for i, item in enumerate(items, start=1)]
    if isinstance(data, Mapping):
        return [check(data, stem, path, base_dir)]
    return [_file_error(path, stem, f"{path}: expected a mapping, got {short_repr(data)}; "
                                    f"allowed: {allowed}")]


def _expand(paths: Sequence[str | os.PathLike]) -> list[str]:
    files: list[str] = []
    seen: set[str] = set()
    for given in paths:
        path = os.fspath(given)
        if os.path.isdir(path):
            found = [os.path.join(path, f) for f in sorted(os.listdir(path))
                     if f.endswith(YAML_SUFFIXES) and not f.startswith(".")
                     and os.path.isfile(os.path.join(path, f))]
        elif os.path.exists(path):
            found = [path]
        else:
            raise InvalidProblem(f"problem path {path!r} does not exist; give problem files "
                                 f"({', '.join('*' + s for s in YAML_SUFFIXES)}) or folders "
                                 "holding them")
        for f in found:
            key = os.path.realpath(f)
            if key not in seen:
                seen.add(key)
                files.append(f)
    return files


def load_problems(paths: Sequence[str | os.PathLike] | str | os.PathLike) -> list[LoadedProblem]:
    """Load problems from files and folders (a folder: its ``*.yaml``/``*.yml``, sorted).

    Never raises for a bad problem: each invalid one is a :class:`LoadedProblem` with its
    one-line ``error``, and one bad problem never hides the others in the same file (a
    file that is not valid YAML is one error item). Names must be unique in the batch;
    a later problem reusing a name is invalid ("duplicate problem name 'x' (also in
    FILE)", appended to its own error if it has one), so error items may repeat a name
    (their ``source`` tells them apart). A file given twice (also through its folder) is
    loaded once.

    Args:
        paths: problem files and folders (a single path is accepted too).

    Returns:
        One :class:`LoadedProblem` per problem, in file order.

    Raises:
        InvalidProblem: a path does not exist (the message names it), or no problem file
            was found at all.
    """
    return list(iter_problems(paths))


def problem_files(paths: Sequence[str | os.PathLike] | str | os.PathLike) -> list[str]:
    """The problem files of ``paths`` (a folder: its ``*.yaml``/``*.yml``, sorted; each file
    once).

    Raises:
        InvalidProblem: a path does not exist (the message names it), or no problem file
            was found at all.
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    paths = list(paths)
    if not paths:
        raise InvalidProblem("no problem paths given; give problem files or folders")
    files = _expand(paths)
    if not files:
        raise InvalidProblem(f"no problem files ({', '.join('*' + s for s in YAML_SUFFIXES)}) "
                             f"found in {', '.join(repr(os.fspath(p)) for p in paths)}")
    return files


def iter_problems(paths: Sequence[str | os.PathLike] | str | os.PathLike) -> Iterator[LoadedProblem]:
    """:func:`load_problems` one problem at a time (a file at a time in memory): a batch of
    10,000 problems need not hold 10,000 requests. The paths are checked before the first
    problem is yielded (the same :class:`InvalidProblem` errors)."""
    return iter_files(problem_files(paths))


def iter_files(files: Sequence[str]) -> Iterator[LoadedProblem]:
    """The problems of ``files`` (from :func:`problem_files`), one at a time, names checked
    for uniqueness across them."""
    return _unique_names(files, pending=False)  # type: ignore[return-value]


def iter_pending(files: Sequence[str]) -> Iterator[LoadedProblem | PendingProblem]:
    """:func:`iter_files` without building: each valid-looking problem as a
    :class:`PendingProblem` (a batch's workers build them), every file-level, shape or
    duplicate-name error as an error :class:`LoadedProblem`."""
    return _unique_names(files, pending=True)


def _unique_names(files: Sequence[str], pending: bool) -> Iterator[LoadedProblem | PendingProblem]:
    first: dict[str, str] = {}
    for f in files:
        for item in _load_file(f, pending):
            if item.name in first:
                duplicate = (f"duplicate problem name {item.name!r} (also in {first[item.name]}); "
                             "names must be unique in a batch")
                valid = isinstance(item, PendingProblem) or item.ok
                error = (f"problem {item.name!r} ({item.source}): {duplicate}" if valid
                         else f"{item.error}; also: {duplicate}")
                item = LoadedProblem(item.name, item.source, None, error, item.expect, item.origin)
            else:
                first[item.name] = item.source
            yield item
