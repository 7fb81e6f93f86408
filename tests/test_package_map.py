"""The package map of docs/packages.md holds for every import in every module (function-level ones included).

The modules are parsed, not imported: each ``import``/``from ... import`` anywhere in a module is an edge to the
longest module name it names.  The allowed edges between packages are read from the table in docs/packages.md,
so the page and the code cannot drift apart.
"""
import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SUBPACKAGES = ("reduced", "fem", "compare", "meshes", "workflows", "measured")
FOLDERS = {"diskxval": "diskxval", **{f"diskxval.{s}": s for s in SUBPACKAGES}}


def _modules() -> dict:
    out = {}
    for pkg, folder in FOLDERS.items():
        for f in sorted((ROOT / folder).rglob("*.py")):
            rel = f.relative_to(ROOT / folder).with_suffix("").parts
            if "examples" in rel:  # scripts shipped as data (measured/examples/make_synthetic.py)
                continue
            name = ".".join((pkg, *rel))
            out[name.removesuffix(".__init__")] = f
    return out


MODULES = _modules()


def _targets(name: str, path: Path, node) -> list:
    """The module names one import statement names."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    base = node.module or ""
    if node.level:  # relative: from the module's package, up level - 1
        parts = name.split(".")[: None if path.name == "__init__.py" else -1]
        parts = parts[: len(parts) - node.level + 1]
        base = ".".join(parts + ([base] if base else []))
    return [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in node.names]


def _known(target: str):
    """The longest prefix of ``target`` that is one of ours, or None."""
    parts = target.split(".")
    return next((".".join(parts[:k]) for k in range(len(parts), 0, -1) if ".".join(parts[:k]) in MODULES), None)


def _graph() -> dict:
    graph = {}
    for name, path in MODULES.items():
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                deps |= {d for t in _targets(name, path, node) if (d := _known(t)) and d != name}
        graph[name] = deps
    return graph


GRAPH = _graph()


def _package(module: str) -> str:
    parts = module.split(".")
    return f"diskxval.{parts[1]}" if len(parts) > 1 and parts[1] in SUBPACKAGES else "diskxval"


def _allowed() -> dict:
    """docs/packages.md's table: installed name -> the packages it may import."""
    rows = {}
    for line in (ROOT / "docs/packages.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 4 and (m := re.fullmatch(r"`(diskxval[\w.]*)`", cells[1])):
            rows[m.group(1)] = set(re.findall(r"`(diskxval[\w.]*)`", cells[3]))
    return rows


def test_the_page_lists_every_package():
    assert set(_allowed()) == set(FOLDERS)


def test_every_import_follows_the_package_map():
    allowed = _allowed()
    bad = sorted(f"{m} -> {d}" for m, deps in GRAPH.items() for d in deps
                 if _package(d) != _package(m) and _package(d) not in allowed[_package(m)])
    assert bad == []


def test_the_models_are_independent():
    # the guide's independence rule, stated on its own so a relaxed table cannot hide it
    for m, deps in GRAPH.items():
        if _package(m) in ("diskxval.reduced", "diskxval.fem"):
            assert not {_package(d) for d in deps} & {"diskxval.reduced", "diskxval.fem", "diskxval.compare"} - {
                _package(m)}, m


def _cycles(graph: dict) -> list:
    """Strongly connected components of more than one module (Tarjan, iterative)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter[0]; counter[0] += 1; stack.append(root); on.add(root)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = counter[0]; counter[0] += 1; stack.append(w); on.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop(); on.discard(w); comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    out.append(sorted(comp))
    return out


def test_cycle_finder_finds_a_planted_circle():
    # the check itself can fail: a -> b -> c -> a is one circle, d hangs off it
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_circles():
    assert _cycles(GRAPH) == []


def _private_uses(path: Path) -> list:
    """``from ours import _x`` and ``ours_module._x`` (a module of ours bound by an import) in one file."""
    tree = ast.parse(path.read_text())
    name = next(k for k, v in MODULES.items() if v == path)
    bound, out = set(), []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = _targets(name, path, ast.ImportFrom(module=node.module, names=[ast.alias("_")], level=node.level))[0]
            for alias in node.names:
                full = f"{base}.{alias.name}"
                if _known(base) is None:
                    continue
                if full in MODULES:  # a module of ours, bound to a name
                    bound.add(alias.asname or alias.name)
                elif alias.name.startswith("_"):
                    out.append(f"{path.relative_to(ROOT)}:{node.lineno} imports {alias.name} from {base}")
        elif isinstance(node, ast.Import):
            bound |= {a.asname for a in node.names if a.asname and a.name in MODULES}
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in bound
                and node.attr.startswith("_") and not node.attr.startswith("__")):
            out.append(f"{path.relative_to(ROOT)}:{node.lineno} uses {node.value.id}.{node.attr}")
    return out


@pytest.mark.parametrize("package", sorted(FOLDERS))
def test_no_private_names_across_modules(package):
    found = [u for m, p in MODULES.items() if _package(m) == package for u in _private_uses(p)]
    assert found == []


MAX_MODULE_LINES = 500    # the guide: modules of a few hundred lines, one idea each
MAX_FUNCTION_LINES = 80   # lines of code: docstring, blank and comment lines not counted


def _function_sizes(path: Path):
    src = path.read_text()
    lines = src.splitlines()
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            first = node.body[0]
            docstring = isinstance(first, ast.Expr) and isinstance(getattr(first, "value", None), ast.Constant) \
                and isinstance(first.value.value, str)
            start = first.end_lineno + 1 if docstring else first.lineno
            code = [s for s in lines[start - 1:node.end_lineno] if s.strip() and not s.strip().startswith("#")]
            yield node.name, node.lineno, len(code)


def test_modules_and_functions_stay_small():
    big = [f"{p.relative_to(ROOT)}: {n} lines" for p in MODULES.values()
           if (n := len(p.read_text().splitlines())) > MAX_MODULE_LINES]
    long = [f"{p.relative_to(ROOT)}:{line} {name}: {n} lines of code" for p in MODULES.values()
            for name, line, n in _function_sizes(p) if n > MAX_FUNCTION_LINES]
    assert big + long == []
