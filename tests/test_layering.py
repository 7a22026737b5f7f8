"""The package's shape: no import cycle, lower rooms never import higher ones, no module
cites a file outside the repository."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest
from paths import ROOT

PACKAGE = ROOT / "feasplan"


def _modules() -> dict[str, Path]:
    out = {}
    for f in PACKAGE.rglob("*.py"):
        parts = list(f.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = f
    return out


def _imports(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """Every feasplan module ``name`` imports, at module level or inside functions."""
    is_pkg = path.name == "__init__.py"
    deps = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if is_pkg else name.split(".")[:-1]
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:
                deps.add(f"{target}.{alias.name}" if f"{target}.{alias.name}" in modules else target)
        elif isinstance(node, ast.Import):
            deps.update(alias.name for alias in node.names)
    return {d for d in deps if d in modules and d != name}


GRAPH = {name: _imports(name, path, _modules()) for name, path in _modules().items()}


def test_no_import_cycle():
    """Depth-first search over every import (function-level ones too): no module reaches
    itself again."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for dep in sorted(GRAPH[node]):
            if state.get(dep) == 1:
                cycle = stack[stack.index(dep):] + [dep]
                pytest.fail("import cycle: " + " → ".join(cycle))
            if dep not in state:
                visit(dep)
        stack.pop()
        state[node] = 2

    for node in sorted(GRAPH):
        if node not in state:
            visit(node)


def _reaches(start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for dep in GRAPH[todo.pop()]:
            if dep not in seen:
                seen.add(dep)
                todo.append(dep)
    return seen


ROOMS = (
    ("feasplan.util", "feasplan.errors", "feasplan.status", "feasplan.reasons", "feasplan.checks", "feasplan._version"),
    ("feasplan.robots",),
    ("feasplan.trajectory",),
    ("feasplan.analysis",),
    ("feasplan.control",),
    ("feasplan.simulation",),
    ("feasplan.request",),
    ("feasplan.planning",),
    ("feasplan.online",),
    ("feasplan.io",),
    ("feasplan.report",),
    ("feasplan.batch",),
    ("feasplan.bench", "feasplan.cli"),
)
"""The rooms from the bottom up (the pipeline of the README's design section): a room may
import its own modules and those of the rooms below it."""


def _room(name: str) -> int | None:
    for level, rooms in enumerate(ROOMS):
        if any(name == r or name.startswith(r + ".") for r in rooms):
            return level
    return None


def test_every_module_has_a_room():
    """A new module lands in one of the rooms (or is the package root's ``__init__``/``__main__``)."""
    homeless = sorted(n for n in GRAPH if _room(n) is None and n not in ("feasplan", "feasplan.__main__"))
    assert not homeless, homeless


@pytest.mark.parametrize("level", range(len(ROOMS)), ids=[rooms[0].split(".")[-1] for rooms in ROOMS])
def test_lower_rooms_never_import_higher_ones(level):
    """What a room reaches through its imports, directly or not, lies in it or below it."""
    for name in (n for n in GRAPH if _room(n) == level):
        bad = sorted(d for d in _reaches(name) if _room(d) is not None and _room(d) > level)
        assert not bad, f"{name} reaches {bad}"


def test_the_core_imports_no_plotting_and_no_yaml():
    """matplotlib only in plots.py, YAML only in the loader (and the bench's batch writer)."""
    for name, path in _modules().items():
        text = path.read_text(encoding="utf-8")
        if re.search(r"^\s*(import|from) matplotlib", text, re.M):
            assert name == "feasplan.report.png", name
        if re.search(r"^\s*import yaml", text, re.M):
            assert name in ("feasplan.io.loader", "feasplan.bench.scaling"), name


def test_no_reference_outside_the_repository():
    """The code, the tests, the examples, the README and docs/ cite docs/method.md, never a
    file outside the repository."""
    files = [*PACKAGE.rglob("*.py"), ROOT / "README.md", *(ROOT / "docs").rglob("*.md"),
             *(ROOT / "tests").rglob("*.py"), *(ROOT / "examples").rglob("*.py")]
    for f in files:
        text = f.read_text(encoding="utf-8")
        for pattern in (r"MATH\.md", r"\.\./shared", r"DEPENDENCIES\.md", r"ARCHITECTURE\.md", r"seeds\/"):
            assert not re.search(pattern, text), f"{f.relative_to(ROOT)} cites {pattern}"
    assert (ROOT / "docs" / "method.md").is_file()


def test_method_sections_cited_exist():
    """Every 'docs/method.md §N' cited in the code names a section of docs/method.md."""
    sections = set(re.findall(r"^## §(\d+)", (ROOT / "docs" / "method.md").read_text(encoding="utf-8"), re.M))
    cited = set()
    for f in [*PACKAGE.rglob("*.py"), ROOT / "README.md"]:
        cited |= set(re.findall(r"docs/method\.md §(\d+)", f.read_text(encoding="utf-8")))
    assert cited and cited <= sections, cited - sections
