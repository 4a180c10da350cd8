"""The architecture map of ``docs/architecture.md`` held against the code's imports.

Every ``import`` of a ``mbs_gearbox`` module (at module level or inside a function) is an arrow from the
importing package to the imported one. The test fails when a package imports one that the map does not
allow it to (an arrow running back up a floor, or across to a package it must know nothing of), and when
modules import each other in a circle. It reads the source with ``ast`` only, so it catches a new arrow
before anything runs.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "mbs_gearbox"

#: what each package may import, floor by floor (the table in docs/architecture.md)
ALLOWED: dict[str, set[str]] = {
    # floor 0: physics of parts, the model file, recording, signal analysis; nothing above them
    "model": set(),
    "gears": set(),
    "bearings": set(),
    "flex": {"version"},
    "record": set(),
    "analysis": set(),
    "threads": set(),
    "version": set(),
    # floor 1: the model turned into physics inputs; readers of recorded and measured data
    "parts": {"model", "gears", "bearings", "flex"},
    "measured": {"analysis", "record"},
    "report": {"analysis", "record"},
    # floor 2: the engine assembly, the frequency domain, simulation-vs-test comparison
    "mbs": {"model", "gears", "bearings", "flex", "parts", "record"},
    "frequency": {"model", "gears", "bearings", "flex", "parts", "analysis", "record", "threads"},
    "compare": {"measured", "analysis", "record", "report"},
    # floor 3: time integration of operating points and run-ups
    "simulate": {"model", "gears", "bearings", "flex", "parts", "mbs", "frequency", "record", "analysis", "threads"},
    # floor 4: studies orchestrate simulate
    "studies": {"model", "parts", "flex", "simulate", "record", "analysis", "report", "threads"},
    # floor 5: the faces (command line, info table, part checks)
    "summary": {"model", "parts"},
    "part_modes": {"model", "flex", "parts", "report"},
    "cli": None,  # the face may use everything
    "__main__": None,  # python -m mbs_gearbox: the command line
}


def _module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Names of the ``mbs_gearbox`` modules that ``path`` imports (relative imports resolved)."""
    module = _module_name(path)
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if node.module is None:  # from . import x: x may be a module
                out |= {f"{target}.{a.name}" for a in node.names}
            else:
                out.add(target)
    return {n for n in out if n == "mbs_gearbox" or n.startswith("mbs_gearbox.")}


def _unit(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def _modules() -> dict[str, set[str]]:
    return {_module_name(p): _imports(p) for p in PACKAGE.rglob("*.py")}


def test_every_package_is_on_the_map():
    units = {_unit(m) for m in _modules()} - {None}
    assert units <= set(ALLOWED), f"packages missing from the architecture map: {sorted(units - set(ALLOWED))}"


def test_no_package_imports_above_its_floor():
    bad = []
    for module, imported in _modules().items():
        unit = _unit(module)
        allowed = ALLOWED.get(unit)
        if unit is None or allowed is None:
            continue
        for target in imported:
            t = _unit(target)
            if t is not None and t != unit and t not in allowed:
                bad.append(f"{module} imports {target} ({unit} -> {t})")
    assert not bad, "imports not allowed by docs/architecture.md:\n" + "\n".join(sorted(bad))


def test_no_import_circles_between_modules():
    graph = _modules()
    known = set(graph)

    def resolve(name: str) -> str | None:
        # "mbs_gearbox.parts.derive" (a name from a package) -> the module that defines it
        while name and name not in known:
            name = name.rsplit(".", 1)[0] if "." in name else ""
        return name or None

    edges = {m: {r for r in map(resolve, targets) if r and r != m} for m, targets in graph.items()}
    state: dict[str, int] = {}
    circles = []

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for n in sorted(edges[m]):
            if state.get(n) == 1:
                circles.append(" -> ".join(path[path.index(n) :] + [n]))
            elif n not in state:
                visit(n, path + [n])
        state[m] = 2

    for m in sorted(edges):
        if m not in state:
            visit(m, [m])
    assert not circles, "modules importing each other in a circle:\n" + "\n".join(circles)
