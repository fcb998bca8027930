# SPDX-License-Identifier: GPL-2.0-or-later
"""The fdem package's modules import each other without circles (issue 19: a layout that shows the
architecture), counting the imports inside functions too. A package's __init__ is its namespace
(fdem's loads its parts lazily), so the graph is over the modules that are not packages."""
import ast
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[1] / "py"


def modules():
    """{dotted name: (path, is a package)} of every module of fdem."""
    found = {}
    for path in (ROOT / "fdem").rglob("*.py"):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        package = path.name == "__init__.py"
        found[".".join(parts[:-1] if package else parts)] = (path, package)
    return found


def imported(name, path, package, known):
    """The modules of ``known`` that module ``name`` imports anywhere in its source."""
    here = name.split(".") if package else name.split(".")[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[:len(here) - (node.level - 1)]
                target = ".".join(base + (node.module.split(".") if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                out.add(sub if sub in known else target)
        elif isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
    return {m for m in out if m in known and m != name}


def circles(graph, packages):
    """Every circle a depth-first search meets, each as the list of modules round it."""
    state, found = {}, []

    def visit(u, stack):
        state[u] = "open"
        stack.append(u)
        for v in sorted(graph[u] - packages):
            if state.get(v) == "open":
                found.append(stack[stack.index(v):] + [v])
            elif v not in state:
                visit(v, stack)
        stack.pop()
        state[u] = "done"

    for u in sorted(set(graph) - packages):
        if u not in state:
            visit(u, [])
    return found


def test_the_package_modules_import_each_other_without_circles():
    known = modules()
    packages = {m for m, (_, package) in known.items() if package}
    graph = {m: imported(m, path, package, known) for m, (path, package) in known.items()}
    assert len(graph) > 40 and sum(len(v) for v in graph.values()) > 60  # the graph was read
    assert circles(graph, packages) == []


def test_a_circle_is_found():
    # the search itself: a -> b -> c -> a is reported, a package on the way is not a module
    graph = {"a": {"b"}, "b": {"c", "p"}, "c": {"a"}, "p": {"a"}}
    assert circles(graph, {"p"}) == [["a", "b", "c", "a"]]
