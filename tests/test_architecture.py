"""Import contracts: the package's core never loads jsbsim or matplotlib; the law imports no simulator."""

import subprocess
import sys


def _loaded_after(stmt):
    code = f"import sys; {stmt}; print(','.join(sorted(m for m in sys.modules if m.split('.')[0] in "
    code += "('jsbsim', 'matplotlib', 'filterpy', 'scipy'))))"
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout


def test_import_package_loads_neither_jsbsim_nor_matplotlib():
    loaded = _loaded_after("import pncag_fdm")
    assert "jsbsim" not in loaded and "matplotlib" not in loaded


def test_guidance_and_point_mass_do_not_load_simulators():
    loaded = _loaded_after(
        "import pncag_fdm.guidance, pncag_fdm.guidance.pncag2d, pncag_fdm.guidance.law, "
        "pncag_fdm.dynamics.point_mass, pncag_fdm.sim.loop, pncag_fdm.evaluation.metrics, pncag_fdm.cli"
    )
    assert "jsbsim" not in loaded and "matplotlib" not in loaded


def test_only_the_fdm_package_imports_jsbsim():
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "pncag_fdm"
    offenders = [
        str(p.relative_to(root))
        for p in root.rglob("*.py")
        if "import jsbsim" in p.read_text() and p.relative_to(root).parts[0] != "fdm"
    ]
    assert offenders == []


# The package's layers, lowest first: the pipeline from the scenario through the loop to its evaluation, its
# outputs and the studies that drive many flights. A component is a subpackage (``guidance``, ``fdm``, ...)
# or, inside the role folders (``core``, ``sim``, ``evaluation``, ``outputs``, ``studies``), one module of
# it. A component may import from its own layer and from lower layers, never from a higher one; the
# components' imports must not form a cycle.
ROLE_FOLDERS = ("core", "sim", "evaluation", "outputs", "studies")
LAYERS = (
    # the role folders' own __init__: they import nothing, but core's runs numba's cache guard, which imports
    # nothing of the package either
    {"core", "sim", "evaluation", "outputs", "studies", "core.jitcache"},
    {"core.units", "core.errors", "core.version", "core.limits", "core.frames", "core.state", "core.randomness",
     "core.keys", "core.atomic", "core.progress", "core.geodesy", "core.toml", "core.standards"},
    {"guidance"},
    {"dynamics", "sensors", "tracking", "fdm"},
    {"scenarios"},
    {"encounters"},
    {"sim.seams", "sim.result", "sim.sources"},
    {"sim.continuous"},
    {"sim.loop"},
    {"sim.traffic"},
    {"evaluation.statistics", "evaluation.metrics", "evaluation.rows", "evaluation.traffic"},
    {"outputs.runio", "outputs.parts"},
    {"outputs.plotting", "outputs.export"},
    {"studies.compiled", "studies.conflicts", "studies.pool", "studies.cluster"},
    {"studies.compare", "studies.campaign", "studies.traffic"},
    {"studies.sweep"},
    {"studies.paper"},
    {"cli", "__init__", "__main__"},
)  # fmt: skip


def _import_graph():
    """``(importer, imported)`` pairs of the package's modules, from their source (every import, lazy ones too)."""
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "pncag_fdm"
    edges = set()
    for p in root.rglob("*.py"):
        parts = list(p.with_suffix("").relative_to(root.parent).parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mod = ".".join(parts)
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    pkg = parts if p.name == "__init__.py" else parts[:-1]
                    pkg = pkg[: len(pkg) - (node.level - 1)]
                    target = ".".join(pkg + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                names = [a.name for a in node.names]
            elif isinstance(node, ast.Import):
                target, names = None, []
                for a in node.names:
                    if a.name.startswith("pncag_fdm"):
                        edges.add((mod, a.name, ()))
                continue
            else:
                continue
            if target.startswith("pncag_fdm"):
                edges.add((mod, target, tuple(names)))
    return edges


def _component(module: str) -> str:
    parts = module.split(".")
    if len(parts) == 1:
        return "__init__"
    return ".".join(parts[1:3]) if parts[1] in ROLE_FOLDERS and len(parts) > 2 else parts[1]


def test_every_module_is_in_a_layer():
    rank = {c: i for i, layer in enumerate(LAYERS) for c in layer}
    missing = {_component(m) for m, _, _ in _import_graph()} - set(rank)
    assert missing == set()


def test_nothing_imports_upward():
    """The guidance law imports nothing above it (units, frames, errors only); fdm imports no simulation."""
    rank = {c: i for i, layer in enumerate(LAYERS) for c in layer}
    upward = sorted(f"{a} -> {b}" for a, b, _ in _import_graph() if rank[_component(b)] > rank[_component(a)])
    assert upward == []


def test_no_import_cycle_between_components():
    graph: dict[str, set[str]] = {}
    for a, b, _ in _import_graph():
        if _component(a) != _component(b):
            graph.setdefault(_component(a), set()).add(_component(b))

    def reaches(start, goal, seen=()):
        return any(n == goal or (n not in seen and reaches(n, goal, (*seen, n))) for n in graph.get(start, ()))

    cycles = sorted(c for c in graph if reaches(c, c))
    assert cycles == []


def test_no_private_name_is_imported_across_modules():
    private = sorted(
        f"{a} <- {b}.{n}"
        for a, b, names in _import_graph()
        for n in names
        if n.startswith("_") and not n.startswith("__")
    )
    assert private == []
