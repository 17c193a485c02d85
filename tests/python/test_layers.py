"""The eps package reads one way, as the Rust library does (src/lib.rs,
the_layers_import_one_way): every import of every module of python/eps, read from its
syntax tree (those inside functions too), is checked against one table of layers. A module
imports only modules of the layers below its own, and within its layer only the parts it is
declared to build on; no module imports the package's face; there is no circle. Every
module has at most 500 lines, and the face names things and defines none. Each rule is also
shown to fail on a planted import."""

import ast
from pathlib import Path

import pytest

from eps.fmu import ROOT

PACKAGE = ROOT / "python" / "eps"
# from the bottom up; docs/architecture.md draws the same table
LAYERS = [
    ("the FMU, and the commands' text", ["fmu", "cli"]),
    ("the masters' machinery", ["native", "schedules"]),
    ("the rig descriptions and the other masters", ["system", "osp_run", "ecos_run"]),
    ("the rig's shared pieces", ["rig", "law", "linear_plant"]),
    ("the scenarios", ["parking", "parking_udp", "parking_osp", "parking_plots", "cornering", "on_centre", "assisted_parking",
                       "assisted_cornering", "eps_step_response", "front_assembly_sweep", "track"]),
    ("the studies' definitions", ["montecarlo_study", "calibrate_targets"]),
    ("the studies' cluster", ["montecarlo_cluster"]),
    ("the studies' runs", ["montecarlo_report", "calibrate_search"]),
    ("the studies", ["montecarlo", "calibrate_report", "real_time"]),
    ("the commands", ["calibrate", "montecarlo_scaling", "master_speed", "commands", "block_page"]),
]
# what a module may import of its own layer: a scenario's parts, an assisted variant's base
BUILDS_ON = {"parking": {"parking_udp", "parking_osp", "parking_plots"}, "assisted_parking": {"parking"},
             "assisted_cornering": {"cornering"}}
MAX_LINES = 500
FACE_LINES = 40


def sources() -> dict[str, str]:
    return {p.stem: p.read_text() for p in sorted(PACKAGE.glob("*.py"))}


def imports(name: str, text: str, modules: set[str]) -> list[tuple[int, str]]:
    """(line, module) of each import of the package in a module's text: `eps.x` for a
    module x, `eps` for the face."""
    out = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "eps" or a.name.startswith("eps."):
                    out.append((node.lineno, a.name))
        elif isinstance(node, ast.ImportFrom) and node.module and (node.module == "eps" or node.module.startswith("eps.")):
            if node.module == "eps":
                for a in node.names:
                    out.append((node.lineno, f"eps.{a.name}" if a.name in modules else "eps"))
            else:
                out.append((node.lineno, node.module))
    return out


def violations(texts: dict[str, str]) -> list[str]:
    """What breaks the table, each a line naming the module, the line and the rule."""
    layer = {m: i for i, (_, ms) in enumerate(LAYERS) for m in ms}
    modules = set(texts) - {"__init__"}
    out = [f"{m}.py: not in the table of layers" for m in sorted(modules - set(layer))]
    out += [f"{m}: in the table, not in python/eps" for m in sorted(set(layer) - modules)]
    graph: dict[str, set[str]] = {}
    for m in sorted(modules & set(layer)):
        for line, target in imports(m, texts[m], modules):
            if target == "eps":
                out.append(f"{m}.py:{line} imports the package's face (eps): import the module that defines the name")
                continue
            t = target.removeprefix("eps.").split(".")[0]
            if t not in layer:
                out.append(f"{m}.py:{line} imports {target}, which is not a module of the table")
                continue
            graph.setdefault(m, set()).add(t)
            if t == m:
                continue
            if layer[t] > layer[m]:
                out.append(f"{m}.py:{line} imports {t} of a higher layer ({LAYERS[layer[t]][0]} above "
                           f"{LAYERS[layer[m]][0]})")
            elif layer[t] == layer[m] and t not in BUILDS_ON.get(m, set()):
                out.append(f"{m}.py:{line} imports {t} of its own layer ({LAYERS[layer[m]][0]}), which it does "
                           f"not build on")
    # no circle, by any way round
    state: dict[str, int] = {}

    def visit(m, path):
        state[m] = 1
        for t in sorted(graph.get(m, ())):
            if t == m:
                continue
            if state.get(t) == 1:
                out.append("a circle: " + " -> ".join(path[path.index(t):] + [t]))
            elif t not in state:
                visit(t, path + [t])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    return out


def test_the_package_imports_one_way():
    assert violations(sources()) == []


def test_the_table_itself_reads_one_way():
    layer = {m: i for i, (_, ms) in enumerate(LAYERS) for m in ms}
    assert len(layer) == sum(len(ms) for _, ms in LAYERS), "a module listed twice"
    for m, bases in BUILDS_ON.items():
        for b in bases:
            assert layer[b] == layer[m] and m not in BUILDS_ON.get(b, set()), (m, b)


@pytest.mark.parametrize("module, planted, message", [
    ("fmu", "from eps import montecarlo\n", "fmu.py:{n} imports montecarlo of a higher layer"),
    ("rig", "import eps.parking\n", "rig.py:{n} imports parking of a higher layer"),
    ("on_centre", "from eps.cornering import run\n", "on_centre.py:{n} imports cornering of its own layer"),
    ("system", "def f():\n    from eps.calibrate import main\n", "system.py:{m} imports calibrate of a higher layer"),
    ("law", "import eps\n", "law.py:{n} imports the package's face"),
    ("parking_udp", "from eps import parking\n", "a circle: parking -> parking_udp -> parking"),
])
def test_the_check_sees_a_planted_import(module, planted, message):
    texts = sources()
    n = texts[module].count("\n") + 1
    texts[module] += planted
    got = violations(texts)
    want = message.format(n=n, m=n + 1)
    assert any(want in v for v in got), got


def test_a_module_outside_the_table_is_named():
    texts = {**sources(), "newthing": "x = 1\n"}
    assert violations(texts) == ["newthing.py: not in the table of layers"]


def test_every_module_is_short_and_the_face_defines_nothing():
    texts = sources()
    long = {m: t.count("\n") for m, t in texts.items() if t.count("\n") > MAX_LINES}
    assert long == {}, f"modules over {MAX_LINES} lines: {long}"
    face = texts["__init__"]
    assert face.count("\n") <= FACE_LINES
    tree = ast.parse(face)
    kinds = {type(node).__name__ for node in tree.body}
    assert kinds <= {"Expr", "ImportFrom", "Import", "Assign"}, kinds
    assigned = [t.id for node in tree.body if isinstance(node, ast.Assign) for t in node.targets]
    assert assigned == ["__all__"]
    # and what it names is there
    import eps

    assert all(hasattr(eps, n) for n in eps.__all__)
