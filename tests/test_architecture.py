"""The tree's shape, checked from its source: layers, circles, sizes, private names.

Run ``python tests/test_architecture.py`` for a report of everything that breaks a rule.

Layers, lowest first; a module may import only from its own package or a lower layer::

    version, errors, lazy  <  csvfiles, jsonfiles, results  <  robot  <  plan  <  kinematics  <  stability  <  viz
    <  engine  <  sim, servers  <  rcss  <  optimize  <  report, export  <  jobs  <  cli, gaitforge
"""

from __future__ import annotations

import ast
import sys
from collections import defaultdict
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
MAX_FILE_LINES = 500
MAX_FUNCTION_LINES = 80

LAYERS: dict[str, int] = {
    "version": 0, "errors": 0, "lazy": 0, "csvfiles": 1, "jsonfiles": 1, "results": 1, "gaits": 1,
    "robot": 2, "plan": 3, "kinematics": 4, "stability": 5, "viz": 6,
    "engine": 7, "sim": 8, "servers": 8, "rcss": 9, "optimize": 10,
    "report": 11, "export": 11, "jobs": 12, "cli": 13, "": 13,
}

#: Names that start with an underscore but are public API of the standard library.
PUBLIC_UNDERSCORE = {"os._exit", "sys._getframe"}


def modules() -> dict[str, Path]:
    """Every module of the package by dotted name."""
    found = {}
    for path in SRC.rglob("*.py"):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def _target(module: str, path: Path, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def scan() -> dict[str, list]:
    """Parse every module once and list what breaks a rule."""
    mods = modules()
    graph: dict[str, set[str]] = defaultdict(set)
    report: dict[str, list] = defaultdict(list)
    for name, path in sorted(mods.items()):
        text = path.read_text()
        if (lines := len(text.splitlines())) > MAX_FILE_LINES:
            report["long files"].append(f"{name}: {lines} lines")
        for node in ast.walk(ast.parse(text)):
            _check_node(name, path, node, mods, graph, report)
    report["circles"] = [" -> ".join(c) for c in _cycles(graph, mods)]
    for source, targets in sorted(graph.items()):
        for target in sorted(targets):
            if not _allowed(source, target):
                report["upward imports"].append(f"{source} -> {target}")
    return report


def _check_node(name, path, node, mods, graph, report) -> None:
    if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
        if (length := node.end_lineno - node.lineno + 1) > MAX_FUNCTION_LINES:
            report["long functions"].append(f"{name}.{node.name}: {length} lines")
    elif isinstance(node, ast.ImportFrom):
        target = _target(name, path, node)
        if target.split(".")[0] != "gaitforge":
            return
        for alias in node.names:
            full = f"{target}.{alias.name}"
            graph[name].add(full if full in mods else target)
            if alias.name.startswith("_") and not alias.name.startswith("__"):
                report["private imports"].append(f"{name}: {alias.name} from {target}")
    elif isinstance(node, ast.Import):
        graph[name].update(a.name for a in node.names if a.name.split(".")[0] == "gaitforge")
    elif isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
        attr, owner = node.attr, node.value.id
        if attr.startswith("_") and not attr.startswith("__") and owner not in ("self", "cls"):
            if f"{owner}.{attr}" not in PUBLIC_UNDERSCORE:
                report["private imports"].append(f"{name}: {owner}.{attr}")


def _package(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _allowed(source: str, target: str) -> bool:
    a, b = _package(source), _package(target)
    return a == b or LAYERS[b] < LAYERS[a]


def _cycles(graph: dict[str, set[str]], mods: dict[str, Path]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan, iteratively)."""
    edges = {k: sorted(t for t in v if t in mods and t != k) for k, v in graph.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    for root in sorted(edges):
        if root in index:
            continue
        work = [(root, iter(edges.get(root, ())))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(edges.get(child, ()))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


REPORT = scan()


def test_every_package_has_a_layer():
    packages = {_package(m) for m in modules()}
    assert packages <= set(LAYERS), sorted(packages - set(LAYERS))


def test_no_import_circle():
    assert REPORT["circles"] == []


def test_no_import_runs_up_the_layers():
    assert REPORT["upward imports"] == []


def test_no_source_file_over_500_lines():
    assert REPORT["long files"] == []


def test_no_function_over_80_lines():
    assert REPORT["long functions"] == []


def test_no_private_name_used_across_modules():
    assert REPORT["private imports"] == []


def test_every_module_has_its_test_file():
    """``src/gaitforge/a/b.py`` is tested in ``tests/a/test_b.py`` (a package's ``__init__`` is not a module here)."""
    tests = Path(__file__).resolve().parent
    missing = []
    for path in sorted((SRC / "gaitforge").rglob("*.py")):
        if path.name == "__init__.py":
            continue
        relative = path.relative_to(SRC / "gaitforge")
        if not (tests / relative.parent / f"test_{path.name}").is_file():
            missing.append(str(relative))
    assert missing == []


def _imports(path: Path, module: str) -> set[str]:
    """Every module ``path`` imports, at its top or inside a function."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            target = _target(module, path, node)
            out.add(target)
            out.update(f"{target}.{alias.name}" for alias in node.names)
    return out


def test_the_robocup_agent_never_imports_the_simulator():
    """Issue 11: the agent (``rcss``, ``servers``, ``jobs.agent``) walks the engine without ``gaitforge.sim``."""
    mods = modules()
    agent = {n: p for n, p in mods.items()
             if n.startswith(("gaitforge.rcss", "gaitforge.servers")) or n == "gaitforge.jobs.agent"}  # fmt: skip
    found = sorted(f"{n} imports {m}" for n, p in agent.items() for m in _imports(p, n)
                   if m == "gaitforge.sim" or m.startswith("gaitforge.sim."))  # fmt: skip
    assert len(agent) > 20 and found == []


def test_the_checker_sees_a_circle_and_an_upward_import():
    graph = {"gaitforge.plan.a": {"gaitforge.plan.b"}, "gaitforge.plan.b": {"gaitforge.plan.a"}}
    mods = {"gaitforge.plan.a": Path("a"), "gaitforge.plan.b": Path("b")}
    assert _cycles(graph, mods) == [["gaitforge.plan.a", "gaitforge.plan.b"]]
    assert not _allowed("gaitforge.robot.mjcf", "gaitforge.plan.walk")
    assert _allowed("gaitforge.plan.walk", "gaitforge.robot.mjcf")


if __name__ == "__main__":
    for rule, items in REPORT.items():
        print(f"{rule}: {len(items)}")
        for item in items:
            print("   ", item)
    sys.exit(1 if any(REPORT.values()) else 0)
