"""The shape of the code base: the import graph of the suite's own modules has no cycle,
no module imports another's private name, and no hand-written source file is longer than
``MAX_LINES`` (issue: "the house").

The graph counts every import of a module, at its top or inside a function (a lazy import
is still a dependency); ``"module:attr"`` strings (the task rows, the engine tables) are
references resolved at run time, not imports.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "hopper_envs"
#: generated files (by their own scripts, with a header that says so)
GENERATED = {PACKAGE / "baselines" / "hzd" / "_generated.py"}
MAX_LINES = 500


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _resolve(module: str, level: int, here: str, is_package: bool) -> str:
    if not level:
        return module or ""
    base = here.split(".")[: len(here.split(".")) - level + (1 if is_package else 0)]
    return ".".join(base + ([module] if module else []))


def _imports(name: str, path: Path, modules: dict) -> list[tuple[str, str | None]]:
    """``(module, imported name or None)`` for every import of a suite module in ``path``."""
    found = []
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(a.name, None) for a in node.names if a.name in modules]
        elif isinstance(node, ast.ImportFrom):
            module = _resolve(node.module, node.level, name, path.name == "__init__.py")
            for alias in node.names:
                sub = f"{module}.{alias.name}"
                if sub in modules:  # ``from package import module``
                    found.append((sub, None))
                elif module in modules:
                    found.append((module, alias.name))
    return found


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    graph = {}
    for name, path in modules.items():
        deps = {m for m, _ in _imports(name, path, modules)}
        # importing ``a.b.c`` runs ``a`` and ``a.b`` first, but those are packages whose
        # __init__ is itself in the graph; an edge to the module named is what matters
        graph[name] = deps - {name}
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as a path ``[a, b, ..., a]``, or None."""
    state, stack = {}, []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_the_suite_imports_without_a_cycle():
    graph = _graph()
    assert "hopper_envs.train.cli" in graph and graph["hopper_envs.train.sb3"]
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))


def _private_to(module: str) -> str | None:
    """The package a private module belongs to (``a.b`` for ``a.b._m``), or None."""
    head, _, leaf = module.rpartition(".")
    return head if leaf.startswith("_") and not leaf.startswith("__") else None


def test_no_module_imports_a_private_name_of_another():
    """A ``_name`` is its module's own; a ``_module`` is its package's own (``hopper_envs``'s
    ``_assets`` is imported within ``hopper_envs`` only)."""
    modules = _modules()
    private = []
    for name, path in modules.items():
        for module, attribute in _imports(name, path, modules):
            owner = _private_to(module)
            if owner is not None and name != owner and not name.startswith(owner + "."):
                private.append(f"{name} imports the private module {module}")
            if attribute and attribute.startswith("_") and not attribute.startswith("__"):
                private.append(f"{name} imports {module}:{attribute}")
    assert not private, "\n".join(private)


@pytest.mark.parametrize("folder", ["hopper_envs", "tests", "baselines", "train", "eval"])
def test_no_hand_written_file_is_over_the_limit(folder):
    long = {str(p.relative_to(ROOT)): n for p in (ROOT / folder).rglob("*.py")
            if p not in GENERATED and (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, f"over {MAX_LINES} lines: {long}"
