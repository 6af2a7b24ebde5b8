"""The Python's floors (doc/architecture.md): `dmpvalve` (paths, the LAMMPS runner) imports
nothing of the checkout, `geometry` only `dmpvalve`, `analysis` no `bench`; and no module
imports itself round a circle. Read from every import statement of the sources (function
bodies included), so a lazy import counts as much as one at the top."""
import ast
import os

from dmpvalve.paths import ROOT

PACKAGES = ("dmpvalve", "geometry", "analysis", "bench")
# what each package may import of the checkout besides itself
ALLOWED = {"dmpvalve": set(), "geometry": {"dmpvalve"}, "analysis": {"dmpvalve", "geometry"},
           "bench": {"dmpvalve", "geometry", "analysis"}}


def modules():
    """{dotted name: file} of every module of the checkout's packages."""
    out = {}
    for pkg in PACKAGES:
        for name in sorted(os.listdir(os.path.join(ROOT, pkg))):
            if name.endswith(".py"):
                mod = pkg if name == "__init__.py" else f"{pkg}.{name[:-3]}"
                out[mod] = os.path.join(ROOT, pkg, name)
    return out


def imports(path, known):
    """The checkout's modules one file imports: `from P import M` names module P.M where
    that is one, else P."""
    with open(path) as fh:
        tree = ast.parse(fh.read(), path)
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in known
                     else node.module for a in node.names]
        else:
            continue
        found.update(n for n in names if n.split(".")[0] in PACKAGES)
    return found


def graph():
    known = modules()
    return {mod: imports(path, known) - {mod} for mod, path in known.items()}


def find_cycles(edges):
    """The import circles of a graph {module: set of modules}: its strongly connected
    components of more than one module (Tarjan's algorithm), each sorted."""
    index, low, stack, on, cycles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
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
                cycles.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return cycles


def test_cycle_finder_sees_a_circle():
    edges = {"a.x": {"a.y"}, "a.y": {"a.z"}, "a.z": {"a.x"}, "a.w": {"a.x"}}
    assert find_cycles(edges) == [["a.x", "a.y", "a.z"]]
    assert find_cycles({"a.x": {"a.y"}, "a.y": set()}) == []


def test_reads_lazy_imports():
    g = graph()
    # geometry.scene.generate() imports the writers inside the function
    assert "geometry.writers" in g["geometry.scene"]
    assert "dmpvalve.paths" in g["dmpvalve.lmp"]


def test_no_import_circle():
    assert find_cycles(graph()) == []


def test_floors():
    wrong = sorted(f"{mod} imports {dep}" for mod, deps in graph().items() for dep in deps
                   if dep.split(".")[0] != mod.split(".")[0]
                   and dep.split(".")[0] not in ALLOWED[mod.split(".")[0]])
    assert wrong == []
