"""The package's layers import in one direction only, with no cycles (lazy imports included).

Layers, bottom to top (docs/architecture.md):

    flows -> hydro -> chain -> tables -> dynamics -> chainslit (the public facade) -> measure
    -> figures -> cli

``chainslit.flows`` (ambient flows) and ``chainslit.contacts`` (contact models), numpy only,
are the bottom layer. The dashboard,
``chainslit.app``, sits beside figures: it may use every layer below figures and nothing imports
it but the CLI's ``serve``. Every ``import`` statement of every module counts, wherever it stands
(module top, function body, ``if`` block), so a lazy import cannot hide an upward edge or a cycle.

Parent packages count too: importing ``chainslit.a.b`` first runs ``chainslit/__init__.py`` and
``chainslit/a/__init__.py``, so a module also imports whatever its parent packages import when
they load (their import statements outside function bodies). An eager facade would therefore
show up as ``chainslit.hydro.* -> chainslit.chain.*``; the facade's lazy imports (inside its
PEP 562 ``__getattr__``) run only when a name is asked of it, which is an import of
``chainslit`` of its own.
"""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RANK = {"flows": -1, "contacts": -1, "hydro": 0, "chain": 1, "tables": 2, "dynamics": 3, "": 4,
        "measure": 5, "figures": 6, "app": 6, "cli": 7, "__main__": 8}


def module_files():
    """{module name: path} of every module of the package (engine/ is chainslit, app/ chainslit.app)."""
    out = {}
    for base, prefix in ((ROOT / "engine", "chainslit"), (ROOT / "app", "chainslit.app")):
        for path in base.rglob("*.py"):
            parts = list(path.relative_to(base).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join([prefix, *parts])] = path
    return out


MODULES = module_files()


def layer(name):
    """The layer of a module: its first sub-package under chainslit ('' for the facade)."""
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else ""


def resolve(package, node):
    """Modules of the package named by one import statement (absolute or relative)."""
    if isinstance(node, ast.Import):
        targets = [a.name for a in node.names]
    else:
        if node.level:
            base = package.split(".")[: len(package.split(".")) - node.level + 1]
            mod = ".".join(base + ([node.module] if node.module else []))
        else:
            mod = node.module or ""
        targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in MODULES else mod for a in node.names]
    out = set()
    for t in targets:
        while t and t not in MODULES and t.startswith("chainslit"):
            t = t.rpartition(".")[0]
        if t in MODULES:
            out.add(t)
    return out


def import_statements(tree, eager=False):
    """The import statements of a module: all of them, or (``eager``) only those that run when
    the module loads, i.e. those outside function bodies."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if eager and isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        stack.extend(ast.iter_child_nodes(node))


def imported(name, tree, eager=False):
    """Package modules the module ``name`` (parsed as ``tree``) imports (see import_statements)."""
    package = name if MODULES.get(name, Path()).name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in import_statements(tree, eager):
        out |= resolve(package, node)
    return out - {name}


def edges(eager=False):
    """{module: set of package modules it imports anywhere in its body (``eager``: at load)}."""
    return {name: imported(name, ast.parse(path.read_text(), filename=str(path)), eager)
            for name, path in MODULES.items()}


def parents(name):
    """The packages Python runs before ``name``: chainslit.a.b -> [chainslit, chainslit.a]."""
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def with_parents(graph, eager):
    """``graph`` plus the edges that parent packages imply: importing a module runs each of its
    parent packages' ``__init__`` first, so the module also imports what they import at load
    time (``eager``, {module: modules imported outside function bodies})."""
    out = {}
    for name, targets in graph.items():
        implied = set().union(*(eager.get(p, set()) for p in parents(name)))
        out[name] = (set(targets) | implied) - {name}
    return out


EAGER = edges(eager=True)
GRAPH = with_parents(edges(), EAGER)


def test_every_module_is_in_a_known_layer():
    unknown = sorted(m for m in MODULES if layer(m) not in RANK)
    assert not unknown, f"modules outside the layers {sorted(RANK)}: {unknown}"


def test_modules_found():
    # the walk sees the whole package (guards against a silent empty graph)
    assert {"chainslit.hydro.greens", "chainslit.chain.registry", "chainslit.tables.table",
            "chainslit.dynamics.stepper", "chainslit.measure.bench", "chainslit.figures.paper",
            "chainslit.cli.main", "chainslit.app.main"} <= set(MODULES)
    assert sum(len(v) for v in GRAPH.values()) > 50


LIBRARY = ("hydro", "chain", "tables", "dynamics", "measure", "figures")
"""The library layers, across which a module's file name is unique (cli and app modules are
named after their command or view)."""


def test_library_module_names_are_unique():
    owners = {}
    for name in MODULES:
        parts = name.split(".")
        if len(parts) == 3 and parts[1] in LIBRARY:
            owners.setdefault(parts[2], []).append(name)
    shared = {k: sorted(v) for k, v in owners.items() if len(v) > 1}
    assert not shared, f"module file names used in more than one library layer: {shared}"


def against_layers(graph):
    """Edges of ``graph`` that go up or sideways in the layer order ("src -> dst")."""
    bad = []
    for src, targets in graph.items():
        for dst in targets:
            a, b = layer(src), layer(dst)
            if a == b:
                continue
            allowed = RANK[b] < RANK[a] and not (a == "app" and b == "figures")
            if b == "__main__" or (b == "cli" and a != "__main__") or (b == "app" and a != "cli"):
                allowed = False
            if not allowed:
                bad.append(f"{src} -> {dst}")
    return sorted(bad)


def cycles(graph):
    """Import cycles of ``graph`` found by depth-first search (each a closed path)."""
    state, stack, found = {}, [], []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                found.append([*stack[stack.index(nxt):], nxt])
            elif nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node)
    return found


def test_no_upward_or_sideways_import():
    bad = against_layers(GRAPH)
    assert not bad, "imports against the layer order:\n" + "\n".join(bad)


def test_no_import_cycles():
    found = cycles(GRAPH)
    assert not found, "import cycles:\n" + "\n".join(" -> ".join(c) for c in found)


def test_checkers_catch_planted_faults():
    # the detectors must be able to fail: a two-module cycle, an upward edge, app -> figures
    graph = {"chainslit.hydro.a": {"chainslit.chain.b"}, "chainslit.chain.b": {"chainslit.hydro.a"},
             "chainslit.app.v": {"chainslit.figures.f"}, "chainslit.cli.m": {"chainslit.app.v"}}
    assert against_layers(graph) == ["chainslit.app.v -> chainslit.figures.f",
                                     "chainslit.hydro.a -> chainslit.chain.b"]
    assert cycles(graph) == [["chainslit.chain.b", "chainslit.hydro.a", "chainslit.chain.b"]]
    assert resolve("chainslit.hydro", ast.parse("from . import fts").body[0]) == {
        "chainslit.hydro.fts"}
    assert resolve("chainslit.chain", ast.parse(
        "from chainslit.chain.registry import chain_response").body[0]) == {
        "chainslit.chain.registry"}


def test_checkers_catch_an_eager_facade():
    # importing chainslit.hydro.fts runs the facade first: an eager facade import of a chain
    # module is an upward edge from hydro (and a cycle); the same import made lazily is not
    graph = {"chainslit": {"chainslit.chain.direct"}, "chainslit.chain": set(),
             "chainslit.hydro": set(), "chainslit.hydro.fts": set(),
             "chainslit.chain.direct": {"chainslit.hydro.fts"}}
    eager = with_parents(graph, {"chainslit": {"chainslit.chain.direct"}})
    assert against_layers(eager) == ["chainslit.hydro -> chainslit.chain.direct",
                                      "chainslit.hydro.fts -> chainslit.chain.direct"]
    assert ["chainslit.chain.direct", "chainslit.hydro.fts", "chainslit.chain.direct"] in cycles(eager)
    lazy = with_parents(graph, {"chainslit": set()})
    assert against_layers(lazy) == [] and cycles(lazy) == []
    # only imports outside function bodies run at load time
    tree = ast.parse("import chainslit.chain.direct\n"
                     "def __getattr__(name):\n    import chainslit.tables.table\n")
    assert imported("chainslit", tree, eager=True) == {"chainslit.chain.direct"}
    assert imported("chainslit", tree) == {"chainslit.chain.direct", "chainslit.tables.table"}
    assert parents("chainslit.hydro.fts") == ["chainslit", "chainslit.hydro"]


def test_package_inits_import_no_other_layer_when_they_load():
    # every chainslit.* import runs chainslit/__init__.py (and its subpackage's __init__), so
    # these must stay lazy: the facade imports nothing at load time, a subpackage only itself
    bad = sorted(f"{name} -> {dst}" for name, path in MODULES.items() if path.name == "__init__.py"
                 for dst in EAGER[name] if layer(dst) != layer(name))
    assert not bad, "package __init__ modules importing other layers at load time:\n" + "\n".join(bad)


@pytest.mark.parametrize("library", ["matplotlib"])
def test_only_figures_import_matplotlib(library):
    users = []
    for name, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                hit = any(a.name.split(".")[0] == library for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                hit = (node.module or "").split(".")[0] == library and not node.level
            else:
                continue
            if hit and layer(name) != "figures":
                users.append(name)
    assert not users, f"{library} imported outside chainslit.figures: {sorted(set(users))}"
