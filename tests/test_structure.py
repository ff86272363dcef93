"""The code's shape (docs/DESIGN notes, issue "one home for each law"): no import cycles, no
reaching into another module's private names, io independent of the lab tests, every
docstring reference inside the repository.

The import graph is read from the source (every ``import`` statement, including the ones
inside functions, which hide cycles from a plain import), one node per module.
"""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "rockdem"


def _modules():
    out = {}
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC.parent).with_suffix("")
        parts = list(rel.parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out[".".join(parts)] = (path, is_pkg)
    return out


MODULES = _modules()


def _resolve(module, is_pkg, node):
    """Absolute target module names of one import statement (rockdem modules only)."""
    if isinstance(node, ast.Import):
        return [(a.name, None) for a in node.names]
    base = module.split(".") if is_pkg else module.split(".")[:-1]
    if node.level:
        base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
        prefix = ".".join(base + ([node.module] if node.module else []))
    else:
        prefix = node.module or ""
    out = []
    for a in node.names:
        sub = f"{prefix}.{a.name}"
        out.append((sub, None) if sub in MODULES else (prefix, a.name))
    return out


def _imports():
    """{module: [(target module, imported name or None, line)]}."""
    graph = {}
    for mod, (path, is_pkg) in MODULES.items():
        tree = ast.parse(path.read_text())
        edges = []
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for target, name in _resolve(mod, is_pkg, node):
                    if target.split(".")[0] == "rockdem" and target in MODULES:
                        edges.append((target, name, node.lineno))
        graph[mod] = edges
    return graph


GRAPH = _imports()


def _cycles():
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w, _, _ in GRAPH.get(v, ()):
            if w == v:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in GRAPH:
        if v not in index:
            visit(v)
    return out


def test_the_module_list_is_read():
    assert "rockdem.engine" in MODULES and "rockdem.kernels.laws" in MODULES and len(MODULES) > 50


def test_no_import_cycles():
    assert _cycles() == []


def test_the_cycle_finder_finds_a_cycle():
    """The check itself can fail: a planted edge closing a loop is reported."""
    GRAPH["rockdem.kernels.jit"] = GRAPH["rockdem.kernels.jit"] + [("rockdem.engine", None, 0)]
    try:
        assert any("rockdem.engine" in c and "rockdem.kernels.jit" in c for c in _cycles())
    finally:
        GRAPH["rockdem.kernels.jit"] = GRAPH["rockdem.kernels.jit"][:-1]


def test_no_module_imports_another_modules_private_names():
    bad = []
    for mod, edges in GRAPH.items():
        for target, name, line in edges:
            private_module = any(p.startswith("_") and p not in ("__init__", "__main__", "_version")
                                 for p in target.split(".")[1:])  # fmt: skip
            private_name = name is not None and name.startswith("_") and name != "__version__"
            if target != mod and (private_module or private_name):
                bad.append(f"{mod}:{line} imports {target}{'.' + name if name else ''}")
    assert bad == []


def test_io_does_not_depend_on_the_tests_or_studies():
    bad = [(m, t) for m, edges in GRAPH.items() if m.startswith("rockdem.io")
           for t, _, _ in edges if t.startswith(("rockdem.labtests", "rockdem.studies", "rockdem.cli"))]  # fmt: skip
    assert bad == []


def test_kernels_import_only_kernels_and_the_state_layout():
    bad = [(m, t) for m, edges in GRAPH.items() if m.startswith("rockdem.kernels")
           for t, _, _ in edges if not t.startswith(("rockdem.kernels", "rockdem.state"))]  # fmt: skip
    assert bad == []


DOC_REF = re.compile(r"\b((?:docs/)?[A-Za-z0-9_./-]+\.md)\b")


@pytest.mark.parametrize("root", ["src", "tests", "benchmarks", "README.md", "docs"])
def test_every_markdown_reference_is_a_file_in_the_repository(root):
    base = ROOT / root
    files = [base] if base.is_file() else [p for p in base.rglob("*") if p.suffix in (".py", ".md")]
    missing = []
    for f in files:
        for m in DOC_REF.finditer(f.read_text()):
            ref = m.group(1)
            cands = [ROOT / ref, f.parent / ref, ROOT / "docs" / ref]
            if not any(c.is_file() for c in cands):
                missing.append(f"{f.relative_to(ROOT)}: {ref}")
    assert missing == []
