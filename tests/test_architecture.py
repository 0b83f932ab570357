"""The package's layering, read from its own source: no import cycle, no import from a lower
layer to a higher one, function-local imports only where they are meant to be.

Layers, low to high (docs/architecture.md says what each holds and may import):
errors, io, core -> config, runs -> sim -> envs, gym -> agents, collection -> policies ->
evaluation -> train, report, experiments, bench -> commands -> cli.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "pegrl"

LAYERS: list[tuple[str, ...]] = [
    ("pegrl.errors", "pegrl.io", "pegrl.core"),
    ("pegrl.config", "pegrl.runs"),
    ("pegrl.sim",),
    ("pegrl.envs", "pegrl.gym"),
    ("pegrl.agents", "pegrl.collection"),
    ("pegrl.policies",),
    ("pegrl.evaluation",),
    ("pegrl.train", "pegrl.report", "pegrl.experiments", "pegrl.bench"),
    ("pegrl.commands",),
    ("pegrl.cli", "pegrl.__main__"),
]
"""One folder per layer (the root keeps only errors, io, gym, cli, __main__ and __init__)."""
LAZY_IMPORTS_ALLOWED = ("pegrl.commands", "pegrl.cli")
"""Where imports may sit inside functions without a comment (CLI start-up time)."""


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES: dict[str, Path] = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _within(module: str, prefix: str) -> bool:
    return module == prefix or module.startswith(prefix + ".")


def layer_of(module: str) -> int | None:
    """The layer index of a pegrl module (None: the package root `pegrl`)."""
    for index, prefixes in enumerate(LAYERS):
        if any(_within(module, p) for p in prefixes):
            return index
    return None


def _target(node: ast.Import | ast.ImportFrom, alias: ast.alias) -> str | None:
    """The pegrl module an import statement's name refers to (or None: not pegrl)."""
    if isinstance(node, ast.Import):
        name = alias.name
    else:
        if node.level or not node.module:
            return None
        candidate = f"{node.module}.{alias.name}"
        name = candidate if candidate in MODULES else node.module
    if not _within(name, "pegrl"):
        return None
    while name not in MODULES and "." in name:
        name = name.rsplit(".", 1)[0]
    return name


def _imports(module: str) -> list[tuple[str, int, bool, bool]]:
    """(target, line, inside a function, has a comment) for each pegrl import."""
    path = MODULES[module]
    source = path.read_text()
    lines = source.splitlines()
    tree = ast.parse(source)
    out: list[tuple[str, int, bool, bool]] = []

    def visit(node: ast.AST, in_function: bool, type_checking: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                visit(child, True, type_checking)
            elif isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                visit(child, in_function, True)
            elif isinstance(child, (ast.Import, ast.ImportFrom)):
                line = child.lineno
                commented = "#" in lines[line - 1] or lines[line - 2].strip().startswith("#")
                for alias in child.names:
                    target = _target(child, alias)
                    if target is not None and not type_checking:
                        out.append((target, line, in_function, commented))
                if in_function and not type_checking:
                    out.append(("<any>", line, True, commented))
            else:
                visit(child, in_function, type_checking)

    visit(tree, False, False)
    return out


GRAPH: dict[str, list[tuple[str, int, bool, bool]]] = {m: _imports(m) for m in MODULES}


def test_every_module_has_a_layer() -> None:
    unplaced = [m for m in MODULES if m != "pegrl" and layer_of(m) is None]
    assert not unplaced, f"modules outside the layer table: {unplaced}"


def test_no_import_climbs_a_layer() -> None:
    bad = []
    for module, imports in GRAPH.items():
        own = layer_of(module)
        if own is None:
            continue
        for target, line, _, _ in imports:
            if target == "<any>":
                continue
            if target == "pegrl":
                bad.append(f"{module}:{line} imports the package root (use the module itself)")
                continue
            other = layer_of(target)
            if other is not None and other > own:
                bad.append(f"{module}:{line} -> {target} (layer {own} -> {other})")
    assert not bad, "\n".join(bad)


def test_no_import_cycle() -> None:
    edges = {
        m: {t for t, _, _, _ in imports if t in MODULES and t != m} for m, imports in GRAPH.items()
    }
    # A package's __init__ and its own submodules form no cycle unless a submodule imports
    # the package back; every edge counts (function-local imports included).
    state: dict[str, int] = {}
    stack: list[str] = []

    def dfs(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges[node]):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt) :] + [nxt]
            if nxt not in state:
                found = dfs(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for module in sorted(edges):
        if module not in state:
            cycle = dfs(module)
            assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_function_local_imports_only_in_commands_or_with_a_reason() -> None:
    bad = []
    for module, imports in GRAPH.items():
        if module == "pegrl" or any(_within(module, p) for p in LAZY_IMPORTS_ALLOWED):
            continue
        for target, line, in_function, commented in imports:
            if target == "<any>" and in_function and not commented:
                bad.append(f"{module}:{line}")
    assert not bad, "function-local imports without a comment saying why:\n" + "\n".join(bad)


@pytest.mark.parametrize(
    ("module", "layer"),
    [("pegrl.sim.tasks", 2), ("pegrl.commands.train", 8), ("pegrl.cli", 9), ("pegrl", None)],
)
def test_layer_table_reads_as_documented(module: str, layer: int | None) -> None:
    assert layer_of(module) == layer


ROOT_MODULES = ("__init__", "__main__", "cli", "errors", "io", "gym")
"""The package root: the entry points (cli, gym) and the two layer-0 basics every module uses."""
MAX_MODULE_LINES = 500
"""The largest a module may grow before it is split by responsibility."""


def test_the_package_root_holds_only_its_entry_points() -> None:
    loose = sorted(p.stem for p in PACKAGE.glob("*.py") if p.stem not in ROOT_MODULES)
    assert not loose, f"modules at the package root that belong in a layer's folder: {loose}"


def test_no_module_is_over_the_size_limit() -> None:
    sizes = {m: len(p.read_text().splitlines()) for m, p in MODULES.items()}
    big = {m: n for m, n in sizes.items() if n > MAX_MODULE_LINES}
    assert not big, f"modules over {MAX_MODULE_LINES} lines: {big}"


def test_one_env_factory_named_make_env() -> None:
    owners = [
        m
        for m, p in MODULES.items()
        for node in ast.parse(p.read_text()).body
        if isinstance(node, ast.FunctionDef) and node.name == "make_env"
    ]
    assert owners == ["pegrl.envs.factory"]


PHASE_OWNERS = ("pegrl.sim.phases", "pegrl.config")
"""Where a phase may be named by its literal: its description and the recipe's sections."""


def test_no_module_outside_the_phase_description_asks_which_phase_it_is_in() -> None:
    asks = re.compile(r"""phase\s*==\s*["'](search|insert)["']""")
    bad = [
        f"{m}:{i}"
        for m, p in MODULES.items()
        if not any(_within(m, o) for o in PHASE_OWNERS)
        for i, line in enumerate(p.read_text().splitlines(), 1)
        if asks.search(line)
    ]
    assert not bad, "phase-specific branches outside pegrl.sim.phases:\n" + "\n".join(bad)
