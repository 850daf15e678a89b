"""The layout's rules (docs/design.md): the packages import downwards only (no cycle), a
project module is imported at the top of the module that needs it (CLI entry modules
may import lazily, to start fast), no module is over MAX_LINES lines, and nothing in
the code, configs or docs names a file outside the repository except through the data
root."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("topo_base", "extraction", "topo_gym", "agents")
#: each package may import only itself and those listed (the layering, bottom up)
MAY_IMPORT = {
    "topo_base": {"topo_base"},
    "extraction": {"topo_base", "extraction"},
    "topo_gym": {"topo_base", "extraction", "topo_gym"},
    "agents": {"topo_base", "extraction", "topo_gym", "agents"},
}
MAX_LINES = 450
#: modules whose functions may import project modules lazily: the CLIs' entry points
ENTRY_MODULES = re.compile(r"(^|\.)(cli|__main__|demo)$")
#: project modules that need an optional extra (torch, sb3) at import: imported where
#: they are used, so that what does not train needs no train extra
NEEDS_AN_EXTRA = {"agents.training.semi_mdp"}


def modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


def _absolute(name: str, module: str, level: int, is_package: bool) -> str:
    if level == 0:
        return name
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join(base + ([name] if name else []))


def imports(module: str, path: Path, known: dict[str, Path]):
    """(imported project module, line, at module level?) for every import in ``path``."""
    tree = ast.parse(path.read_text(), filename=str(path))
    is_package = path.name == "__init__.py"
    functions = (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)
    in_functions = {
        id(sub)
        for node in ast.walk(tree)
        if isinstance(node, functions)
        for sub in ast.walk(node)
        if isinstance(sub, (ast.Import, ast.ImportFrom))
    }
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(node.module or "", module, node.level, is_package)
            names = [
                f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names
            ]
        else:
            continue
        for name in names:
            while name and name not in known:
                name = name.rpartition(".")[0]
            if name:
                yield name, node.lineno, id(node) not in in_functions


@pytest.fixture(scope="module")
def graph():
    known = modules()
    return known, {m: list(imports(m, p, known)) for m, p in known.items()}


def test_every_package_imports_only_those_below_it(graph):
    _, edges = graph
    bad = [
        f"{m}:{line} imports {target}"
        for m, found in edges.items()
        for target, line, _ in found
        if target.split(".")[0] not in MAY_IMPORT[m.split(".")[0]]
    ]
    assert bad == []


def test_no_import_cycle(graph):
    known, edges = graph
    deps = {m: {t for t, _, top in found if top and t != m} for m, found in edges.items()}
    # a package's __init__ importing its own submodules is not a cycle through them
    state: dict[str, int] = {}
    cycles = []

    def visit(m: str, stack: list[str]) -> None:
        state[m] = 1
        for t in sorted(deps[m]):
            if m.startswith(t + ".") and known[t].name == "__init__.py":
                continue  # importing a submodule runs its package's __init__ first: not a cycle
            if state.get(t) == 1:
                cycles.append(" -> ".join(stack[stack.index(t) :] + [t]))
            elif t not in state:
                visit(t, stack + [t])
        state[m] = 2

    for m in sorted(deps):
        if m not in state:
            visit(m, [m])
    assert cycles == []


def test_project_modules_are_imported_at_the_top(graph):
    _, edges = graph
    lazy = [
        f"{m}:{line} imports {target} inside a function"
        for m, found in edges.items()
        for target, line, top in found
        if not top and not ENTRY_MODULES.search(m) and target not in NEEDS_AN_EXTRA
    ]
    assert lazy == []


def test_no_module_is_over_the_line_limit():
    long = {
        str(p.relative_to(ROOT)): n
        for p in modules().values()
        if (n := len(p.read_text().splitlines())) > MAX_LINES
    }
    assert long == {}


OUTSIDE = re.compile(
    r"\.\./shared|[\"']shared[/\"']|/shared\)|DESIGN\.md|ALGORITHMS\.md|EVG-THIN\.md|SOURCE\.md"
)
#: where the data root itself is defined, documented and tested
DATA_ROOT_FILES = (
    "topo_base/data.py",
    "docs/data.md",
    "Makefile",
    "tests/topo_base/test_data_root.py",
)


def test_nothing_names_a_file_outside_the_repository():
    """Data outside the repository is reached through the data root (TOPOPATROL_DATA)."""
    files = [
        p
        for pattern in ("**/*.py", "**/*.md", "**/*.yaml", "Makefile", "pyproject.toml")
        for p in ROOT.glob(pattern)
        if not any(part in (".venv", "out", "runs", ".git") for part in p.relative_to(ROOT).parts)
        and p.name != "test_architecture.py"
        and str(p.relative_to(ROOT)) not in DATA_ROOT_FILES
    ]
    hits = [
        f"{p.relative_to(ROOT)}:{i}: {line.strip()}"
        for p in files
        for i, line in enumerate(p.read_text(errors="replace").splitlines(), 1)
        if OUTSIDE.search(line)
    ]
    assert hits == []
