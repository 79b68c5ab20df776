"""camlie's layers look only down, and no modules import each other in a circle.

Every ``import`` and ``from ... import`` in ``src/camlie`` is read with :mod:`ast`, wherever it is:
at the top, inside a function (the lazy imports that keep start-up fast), under ``TYPE_CHECKING``;
and ``importlib.import_module("camlie....")`` with a literal name. ``from camlie.x import y``
points at the module ``camlie.x.y`` when there is one, else at ``camlie.x``. Importing a module
runs its parent packages' ``__init__`` too; that is not counted as pointing at them (every module
would then point at the package ``camlie``). A package that picks one of its own modules by name
at run time (``importlib.import_module(f"camlie.curves.{name}")``, the writers' table) is the
package looking down at its members.

Each module's layer is in :data:`LAYER_OF`, one line per module or package; a module may import
its own layer and the ones below it, never one above, and :data:`SIBLINGS` that share a layer must
not import each other.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent / "src"

LAYERS = ("geometry", "keys", "interpolation", "io", "analysis", "entry")
"""Bottom to top. geometry: SO(3), SE(3), camera axes, the pinhole; keys: the keyframe value type
and the errors every layer raises; interpolation: methods, curves, timing, orientation, the solver
and the path it makes; io: keyframe files, the readers, the writers; analysis: metrics, comparing,
plotting, the validate report; entry: the package's public names and the CLI."""

LAYER_OF = {
    "camlie._version": "geometry",  # a leaf: the version string, wanted by writers and the CLI
    "camlie.choices": "geometry",  # a leaf: the closed choices (Literal types and their values), for every layer
    "camlie.so3": "geometry",
    "camlie.se3": "geometry",
    "camlie.soa": "geometry",  # rotations and poses as structures of arrays (quaternions), for the curves' kernels
    "camlie.axes": "geometry",
    "camlie.pinhole": "geometry",
    "camlie.lens": "geometry",  # focal length, sensor fit and fields of view for a render aspect
    "camlie.errors": "keys",
    "camlie.keyframes": "keys",
    "camlie.timing": "interpolation",
    "camlie.dolly": "interpolation",  # a dolly zoom's lens: the subject's image size kept along the path
    "camlie.channels": "interpolation",  # the lens, focus, f-stop and roll channels along the knots
    "camlie.methods": "interpolation",  # the package and every module in it
    "camlie.curves": "interpolation",
    "camlie.easing": "interpolation",  # the legs' own clocks: a key's ease into and out of it, stepped legs
    "camlie.orient": "interpolation",
    "camlie.shake": "interpolation",  # hand-held shake: a seeded C2 noise twist, zero at steady keys
    "camlie.spline": "interpolation",
    "camlie.path": "interpolation",
    "camlie.bspline": "interpolation",  # cumulative cubic B-splines on SE(3) and R^3 x SO(3), and their pullbacks
    "camlie.smoothing": "interpolation",  # the robust, penalised fit of a B-spline to a recording; its default scale
    "camlie.formats": "io",  # the format registry: what the readers, the writers and the CLI share
    "camlie.sources": "io",  # an input file's text within a size limit, and its JSON: for every reader
    "camlie.dcc": "io",  # the DCC files' conventions (.chan's Euler order and frames, USD's lens units): for a reader and a writer each
    "camlie.keyfile": "io",  # camlie's keyframe files: parsing, the schema and its fast path, to Keyframes
    "camlie.gltf": "io",  # glTF 2.0's numbers and reading an asset: shared by the glTF reader and the writers' scene=
    "camlie.readers": "io",
    "camlie.export": "io",
    "camlie.export.shortest": "io",  # repr's text of float64 arrays (and %d's) in numpy, for the text writers
    "camlie.resample": "io",  # the times a path is evaluated at when asked for (--at-times): lists, columns, trajectories
    "camlie.steps": "analysis",  # a dense path's checked poses and frame steps, shared by metrics and jumps
    "camlie.metrics": "analysis",
    "camlie.jumps": "analysis",
    "camlie.tables": "analysis",
    "camlie.comparison": "analysis",
    "camlie.plot": "analysis",
    "camlie.report": "analysis",
    "camlie.smoothed": "analysis",  # camlie.smooth: a smoothed recording and its report
    "camlie.view": "analysis",  # the preview page (camlie view) and the scene it embeds
    "camlie.generators": "analysis",  # paths fitted to a capture (orbit, ellipse, spiral, tour): reads captures, fits splines
    "camlie": "entry",  # the package itself: its public names, imported on first use
    "camlie.__main__": "entry",
    "camlie.cli": "entry",
}
"""The layer of each module; an entry for a package (but not ``camlie``) covers its modules."""

SIBLINGS = (("camlie.readers", "camlie.export"),)
"""Packages in one layer that must not import each other: the readers and the writers."""

EXEMPT = {
    ("camlie.keyframes", "camlie.keyfile.document"):
        "Keyframes.from_document, deprecated for camlie.keyfile.document.keyframes_from_document; 0.4 removes it",
}
"""Known edges that break the rules, each with the change that removes it. An exemption whose edge
is gone fails the test too, so that the list only shrinks."""


@dataclass(frozen=True)
class Edge:
    importer: str
    imported: str
    where: str  # file:line

    def __str__(self) -> str:
        return f"{self.importer} -> {self.imported} ({self.where})"


def module_names(src: Path | None = None) -> dict[str, Path]:
    """``{dotted name: file}`` of every module under ``src/camlie`` (``camlie.x`` for ``x/__init__.py``)."""
    src = src or SRC
    names = {}
    for file in sorted((src / "camlie").rglob("*.py")):
        parts = file.relative_to(src).with_suffix("").parts
        names[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = file
    return names


def imports_of(module: str, source: str, is_package: bool, modules: Iterable[str], where: str = "") -> list[Edge]:
    """The camlie modules that ``source`` (the text of ``module``) imports, anywhere in it."""
    known = set(modules)
    package = module if is_package else module.rpartition(".")[0]
    edges: list[Edge] = []

    def add(target: str, node: ast.AST) -> None:
        if target == "camlie" or target.startswith("camlie."):
            while target not in known and "." in target:  # camlie.x.name, where name is not a module
                target = target.rpartition(".")[0]
            if target != module:
                edges.append(Edge(module, target, f"{where}:{getattr(node, 'lineno', 0)}"))

    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name, node)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                origin = ".".join(base + ([node.module] if node.module else []))
            else:
                origin = node.module or ""
            for alias in node.names:
                full = f"{origin}.{alias.name}"
                add(full if full in known else origin, node)
        elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "import_module"
              and node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
            add(node.args[0].value, node)
    return edges


def layer_of(module: str, table: Mapping[str, str] = LAYER_OF) -> str | None:
    """The layer of ``module``: its own entry, else that of the nearest package above it (not ``camlie``)."""
    name = module
    while True:
        if name in table:
            return table[name]
        name = name.rpartition(".")[0]
        if name in ("", "camlie"):
            return None


def _within(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def exemption(edge: Edge, exempt: Mapping[tuple[str, str], str] = EXEMPT) -> tuple[str, str] | None:
    return next((pair for pair in exempt if _within(edge.importer, pair[0]) and _within(edge.imported, pair[1])), None)


def upward(edges: Iterable[Edge], table: Mapping[str, str] = LAYER_OF,
           siblings: Iterable[tuple[str, str]] = SIBLINGS) -> list[str]:
    """A message for every edge that points to a higher layer or joins two siblings."""
    found = []
    pairs = [*siblings, *((b, a) for a, b in siblings)]
    for edge in edges:
        low, high = layer_of(edge.imported, table), layer_of(edge.importer, table)
        assert low is not None and high is not None
        if LAYERS.index(low) > LAYERS.index(high):
            found.append(f"{edge}: {edge.importer} is in layer '{high}' and imports '{low}', a layer above it "
                         f"({' < '.join(LAYERS)}); move what it needs down, or the importer up")
        elif any(_within(edge.importer, a) and _within(edge.imported, b) for a, b in pairs):
            found.append(f"{edge}: {edge.importer} and {edge.imported} share the layer '{low}' but must not "
                         "import each other (readers and writers meet only in what both import)")
    return found


def cycles(edges: Iterable[Edge]) -> list[list[Edge]]:
    """One circle of imports through each strongly connected group of modules (Tarjan)."""
    graph: dict[str, dict[str, Edge]] = {}
    for edge in edges:
        graph.setdefault(edge.importer, {}).setdefault(edge.imported, edge)
        graph.setdefault(edge.imported, {})
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    groups: list[set[str]] = []

    def visit(node: str) -> None:  # the tree is small: recursion is fine
        index[node] = low[node] = len(index)
        stack.append(node)
        for nxt in graph[node]:
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            group = set()
            while True:
                member = stack.pop()
                group.add(member)
                if member == node:
                    break
            if len(group) > 1:
                groups.append(group)

    for node in sorted(graph):
        if node not in index:
            visit(node)
    found = []
    for group in groups:  # the shortest circle from the group's first module back to it
        start = min(group)
        trail, queue, path = {start: [start]}, [start], None
        while path is None:
            node = queue.pop(0)
            for nxt in sorted(graph[node]):
                if nxt == start:
                    path = trail[node]
                    break
                if nxt in group and nxt not in trail:
                    trail[nxt] = trail[node] + [nxt]
                    queue.append(nxt)
        found.append([graph[a][b] for a, b in zip(path, [*path[1:], start])])
    return found


def all_edges(src: Path | None = None) -> list[Edge]:
    """Every import between camlie's modules in the tree ``src`` (default: this repository's)."""
    src = src or SRC
    modules = module_names(src)
    edges = []
    for name, file in modules.items():
        edges += imports_of(name, file.read_text(encoding="utf-8"), file.name == "__init__.py", modules,
                            str(file.relative_to(src.parent)))
    return edges


# --- the tree -------------------------------------------------------------------------------------


def test_every_module_has_a_layer():
    missing = [f"{name} ({file.relative_to(SRC.parent)})" for name, file in module_names().items() if layer_of(name) is None]
    assert missing == [], "modules without a layer; add each to LAYER_OF in tests/test_layers.py: " + ", ".join(missing)
    assert set(LAYER_OF.values()) <= set(LAYERS)


def test_no_import_points_up():
    edges = [edge for edge in all_edges() if exemption(edge) is None]
    problems = upward(edges)
    assert problems == [], "imports against the layers:\n" + "\n".join(problems)


def test_no_import_circle():
    edges = [edge for edge in all_edges() if exemption(edge) is None]
    found = cycles(edges)
    assert found == [], "import circles:\n" + "\n".join(" -> ".join([c[0].importer, *(e.imported for e in c)])
                                                        + "\n    " + "\n    ".join(map(str, c)) for c in found)


def test_every_exemption_is_still_needed():
    edges = all_edges()
    stale = [f"{a} -> {b}: {why}" for (a, b), why in EXEMPT.items()
             if not any(exemption(edge, {(a, b): why}) for edge in edges)]
    assert stale == [], "exempt edges that no longer exist; remove them from EXEMPT:\n" + "\n".join(stale)


# --- the checker itself ---------------------------------------------------------------------------


MODULES = ("camlie", "camlie.so3", "camlie.keyframes", "camlie.metrics", "camlie.curves", "camlie.curves.c2",
           "camlie.export", "camlie.export.text", "camlie.readers", "camlie.readers.csv")


def test_imports_are_found_inside_functions_under_type_checking_and_relative():
    source = (
        "from __future__ import annotations\n"
        "import numpy as np\n"
        "from typing import TYPE_CHECKING\n"
        "from camlie import so3\n"                      # a module of the package
        "from camlie.curves import Shape\n"             # a name of a package
        "if TYPE_CHECKING:\n    from camlie.export import text\n"
        "def f():\n    from camlie.metrics import path_metrics\n    import camlie.keyframes\n"
        "def g():\n    import importlib\n    return importlib.import_module('camlie.readers.csv')\n"
        "from . import c2\n"                            # relative, from inside camlie.curves
    )
    edges = imports_of("camlie.curves.piecewise", source, False, [*MODULES, "camlie.curves.piecewise"])
    assert sorted((int(e.where.rpartition(":")[2]), e.imported) for e in edges) == [
        (4, "camlie.so3"), (5, "camlie.curves"), (7, "camlie.export.text"), (9, "camlie.metrics"),
        (10, "camlie.keyframes"), (13, "camlie.readers.csv"), (14, "camlie.curves.c2")]


def test_an_import_up_and_one_between_siblings_are_reported():
    edges = [Edge("camlie.curves.c2", "camlie.metrics", "c2.py:3"), Edge("camlie.metrics", "camlie.so3", "metrics.py:1"),
             Edge("camlie.readers.csv", "camlie.export.text", "csv.py:9")]
    problems = upward(edges)
    assert len(problems) == 2
    assert problems[0].startswith("camlie.curves.c2 -> camlie.metrics (c2.py:3): camlie.curves.c2 is in layer "
                                  "'interpolation' and imports 'analysis', a layer above it")
    assert "share the layer 'io' but must not import each other" in problems[1]


def test_a_circle_is_reported_with_its_imports():
    edges = [Edge("camlie.export.text", "camlie.export", "text.py:2"), Edge("camlie.export", "camlie.so3", "__init__.py:5"),
             Edge("camlie.export", "camlie.export.text", "__init__.py:7"), Edge("camlie.so3", "camlie.keyframes", "so3.py:1")]
    assert [[str(e) for e in c] for c in cycles(edges)] == [
        ["camlie.export -> camlie.export.text (__init__.py:7)", "camlie.export.text -> camlie.export (text.py:2)"]]
    assert cycles(edges[1:]) == []
