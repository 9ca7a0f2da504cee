"""The package's import graph, read from the source with ``ast`` (nothing is imported):

* no circles among the package's modules (module-level and function-level imports alike);
* the low-level modules (transforms, urdf, object, hand, kernels, and the containers and renderer they use)
  import no higher module (planner, stages, metrics, evaluate, cli, sim, data, ...);
* no ``_private`` name is imported from another module, nor read off an imported module;
* imports sit at module level, except the heavy optional ones (torch, ray, viser) and newton (seconds to
  import, simulation only), each with a comment saying so;
* a plain checkout maps ``warpgrasp.kernels`` and ``warpgrasp.assets`` onto the top-level folders and nothing
  else (``warpgrasp.bench``, ``warpgrasp.tests`` do not import).

Each check fails with the offending modules and lines.
"""

from __future__ import annotations

import ast
import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE_FOLDERS = {"warpgrasp": ROOT / "warpgrasp", "warpgrasp.kernels": ROOT / "kernels",
                   "warpgrasp.assets": ROOT / "assets"}
LOW = ("warpgrasp.transforms", "warpgrasp.urdf", "warpgrasp.object", "warpgrasp.hand", "warpgrasp.kernels")
"""Low-level modules (and packages): they import nothing above them."""
BASE = ("warpgrasp.assets", "warpgrasp.grasps", "warpgrasp.collision_host", "warpgrasp.render")
"""What the low-level modules may use besides each other (and the package root, for its version): the bundled
assets, the grasp container, the NumPy box tests and the renderer (hand pictures)."""
LAZY_ALLOWED = ("torch", "ray", "viser", "newton", "mujoco")
"""Imports that may sit inside a function (with a comment on the line or the line above): the optional extras
torch, ray and viser, and newton and mujoco (seconds to import on a CPU, needed by the simulation only)."""


def _in(name: str, prefixes) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def _modules(folders: dict = PACKAGE_FOLDERS) -> dict[str, Path]:
    """Module name -> file of every module of the packages ``folders`` (name -> folder; sub-folders without
    ``__init__.py`` hold scripts, not modules)."""
    out = {}
    for pkg, folder in folders.items():
        for path in sorted(folder.rglob("*.py")):
            rel = path.relative_to(folder)
            if not all((folder / Path(*rel.parts[:i]) / "__init__.py").is_file() for i in range(len(rel.parts))):
                continue
            parts = list(rel.with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join([pkg, *parts]) if parts else pkg] = path
    return out


MODULES = _modules()


class _Import:
    def __init__(self, module, target, name, node, nested, line):
        self.module, self.target, self.name = module, target, name
        self.node, self.nested, self.line = node, nested, line

    def __repr__(self):
        path = MODULES.get(self.module)
        where = path.relative_to(ROOT) if path is not None else self.module
        return f"{where}:{self.node.lineno}: {self.line.strip()}"


def _parents(tree):
    parent = {}
    for node in ast.walk(tree):
        for child in ast.iter_child_nodes(node):
            parent[child] = node
    return parent


def _imports(module: str, modules: dict | None = None) -> list[_Import]:
    """Every import of ``module`` (of ``modules``, the package's by default): importer, target module, imported
    name (None for a module), node, and whether it sits inside a function or class."""
    modules = MODULES if modules is None else modules
    path = modules[module]
    source = path.read_text()
    lines = source.splitlines()
    tree = ast.parse(source)
    parent = _parents(tree)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = []
    for node in ast.walk(tree):
        if not isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        up, nested = parent.get(node), False
        while up is not None:
            nested |= isinstance(up, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda))
            up = parent.get(up)
        line = lines[node.lineno - 1]
        if isinstance(node, ast.Import):
            for alias in node.names:
                out.append(_Import(module, alias.name, None, node, nested, line))
            continue
        base = node.module or ""
        if node.level:
            anchor = package.split(".")
            anchor = anchor[: len(anchor) - (node.level - 1)]
            base = ".".join(anchor + ([node.module] if node.module else []))
        for alias in node.names:
            sub = f"{base}.{alias.name}"
            out.append(_Import(module, sub, None, node, nested, line) if sub in modules
                       else _Import(module, base, alias.name, node, nested, line))
    return out


IMPORTS = {m: _imports(m) for m in MODULES}


def _project(imports):
    return [i for i in imports if _in(i.target, ("warpgrasp",))]


def _cycles(graph: dict[str, set]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan), and self-imports."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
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
            if len(comp) > 1 or v in graph.get(v, ()):
                out.append(sorted(comp))

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10 * len(graph)))
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_parser_sees_the_package():
    assert {"warpgrasp.planner", "warpgrasp.kernels.fk", "warpgrasp.hand.model", "warpgrasp.assets"} <= set(MODULES)
    assert not any("make_objects" in m for m in MODULES)  # assets/objects/ is a folder of data and a script
    planner = {i.target for i in _project(IMPORTS["warpgrasp.planner"])}
    assert "warpgrasp.stages" in planner and "warpgrasp.config" in planner


def _cycle_violations(modules, imports) -> list[list[str]]:
    graph = {m: {i.target for i in _project(imports[m]) if i.target in modules and i.target != m} for m in modules}
    for m, found in imports.items():  # an import of a module from itself is a cycle too
        if any(i.target == m for i in found):
            graph[m].add(m)
    return _cycles(graph)


def _private_violations(modules, imports) -> list:
    bad = [i for m in modules for i in _project(imports[m])
           if i.name and i.name.startswith("_") and not i.name.startswith("__") and i.target != m]
    for m, path in modules.items():  # ``mod._name`` on a module imported as ``mod``
        tree = ast.parse(path.read_text())
        aliases = {}
        for i in _project(imports[m]):
            if i.name is None and i.target in modules and i.target != m:
                for alias in i.node.names:
                    if isinstance(i.node, ast.Import):
                        aliases[alias.asname or alias.name.split(".")[0]] = i
                    elif i.target.endswith("." + alias.name):
                        aliases[alias.asname or alias.name] = i
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
                    and node.attr.startswith("_") and not node.attr.startswith("__")):
                bad.append(f"{path}:{node.lineno}: {node.value.id}.{node.attr}")
    return bad


def _nested_violations(modules, imports) -> list:
    bad = []
    for m, found in imports.items():
        lines = modules[m].read_text().splitlines()
        for i in found:
            if not i.nested:
                continue
            above = lines[i.node.lineno - 2] if i.node.lineno > 1 else ""
            commented = "#" in i.line or above.strip().startswith("#")
            if not (_in(i.target, LAZY_ALLOWED) and commented):
                bad.append(i)
    return bad


def test_no_import_cycles():
    cycles = _cycle_violations(MODULES, IMPORTS)
    assert not cycles, "import cycles among the package's modules: " + "; ".join(" <-> ".join(c) for c in cycles)


def test_low_level_modules_import_nothing_above_them():
    low = [m for m in MODULES if _in(m, LOW + BASE)]
    bad = [i for m in low for i in _project(IMPORTS[m]) if not _in(i.target, LOW + BASE) and i.target != "warpgrasp"]
    bad += [i for m in low for i in _project(IMPORTS[m]) if i.target == "warpgrasp" and i.name != "__version__"]
    assert not bad, "low-level modules importing higher ones:\n" + "\n".join(sorted(set(map(repr, bad))))


def test_no_private_names_across_modules():
    bad = _private_violations(MODULES, IMPORTS)
    assert not bad, "private names used across modules:\n" + "\n".join(sorted(set(map(str, bad))))


def test_imports_are_at_module_level():
    bad = _nested_violations(MODULES, IMPORTS)
    assert not bad, ("imports inside functions (only torch, ray, viser and newton may be, with a comment):\n"
                     + "\n".join(sorted(set(map(repr, bad)))))


def test_the_checks_catch_violations(tmp_path):
    """The checkers on a small package that breaks every rule: a circle, a private import and a private
    attribute across modules, a project import inside a function, an uncommented lazy newton import."""
    pkg = tmp_path / "warpgrasp"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from .b import helper\n\n_secret = 1\n")
    (pkg / "b.py").write_text("from . import a\n\n\ndef helper():\n    from .a import _secret\n    import newton\n"
                              "    return a._secret\n")
    (pkg / "c.py").write_text("def ok():\n    import torch  # optional extra\n")
    modules = _modules({"warpgrasp": pkg})
    imports = {m: _imports(m, modules) for m in modules}
    assert _cycle_violations(modules, imports) == [["warpgrasp.a", "warpgrasp.b"]]
    private = list(map(str, _private_violations(modules, imports)))
    assert any("_secret" in p and "from .a import" in p for p in private) and any("a._secret" in p for p in private)
    nested = sorted(i.line.strip() for i in _nested_violations(modules, imports))
    assert nested == ["from .a import _secret", "import newton"]


@pytest.mark.skipif(not (ROOT / "warpgrasp" / "__init__.py").is_file(), reason="not a source checkout")
def test_checkout_exposes_kernels_and_assets_only():
    import warpgrasp
    import warpgrasp.assets
    import warpgrasp.kernels

    if Path(warpgrasp.__file__).resolve().parent != ROOT / "warpgrasp":
        pytest.skip("warpgrasp is imported from elsewhere")
    installed = (ROOT / "warpgrasp" / "kernels").exists()
    for sub, module in (("kernels", warpgrasp.kernels), ("assets", warpgrasp.assets)):
        assert Path(module.__file__).resolve().parent == (ROOT / "warpgrasp" / sub if installed else ROOT / sub)
    for name in ("warpgrasp.bench", "warpgrasp.tests", "warpgrasp.README"):
        assert importlib.util.find_spec(name) is None, name


def test_every_subpackage_is_installed():
    """pyproject.toml's ``packages`` lists every folder of the package that has an ``__init__.py`` (a plain
    checkout and an editable install import a missing one anyway; a wheel would lack it)."""
    tomllib = pytest.importorskip("tomllib")
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {"warpgrasp." + ".".join(p.parent.relative_to(ROOT / "warpgrasp").parts) if p.parent != ROOT / "warpgrasp"
             else "warpgrasp" for p in (ROOT / "warpgrasp").rglob("__init__.py")}
    assert found - listed == set(), f"packages missing from pyproject.toml: {sorted(found - listed)}"
