"""The package's shape: imports run one way, and no module or function grows past a page or two.

The layers below are the README's layout table, from the bottom up: a module
may import modules of lower layers (and of its own package) only. The test
reads the source with :mod:`ast`; nothing is imported.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent.parent / "src" / "roadload"

LAYERS: tuple[tuple[str, ...], ...] = (
    # foundations: no roadload imports but each other
    ("version", "units", "errors", "equations", "problems", "naming", "limits"),
    ("inputs", "output", "resources", "fuels", "heap"),
    ("yamlio",),
    # the registries
    ("models",),
    ("columns", "resolved", "method"),
    # inputs read and checked
    ("cycles",),
    ("plausibility",),
    ("schema",),
    ("scenario",),
    # the method
    ("parameters",),
    ("summary", "comparison", "combined"),
    ("engine",),
    ("study_results",),
    ("studies",),
    ("run",),
    # writing
    ("exporters",),
    ("workbooks",),
    ("reportdir", "formats"),
    ("report",),
    ("batchplan",),
    ("flights",),
    ("batch",),
    ("cluster",),
    ("cli",),
    ("__main__", "__init__"),
)
RANK = {name: i for i, layer in enumerate(LAYERS) for name in layer}

EXPORTERS_MAY_NOT_READ = ("scenario", "schema", "parameters", "engine")
"""An exporter writes what the run's result holds; it never goes back to the inputs."""

MAX_MODULE_LINES = 700
MAX_FUNCTION_LINES = 80


def modules() -> list[Path]:
    return sorted(SRC.rglob("*.py"))


def dotted(path: Path) -> list[str]:
    return list(path.relative_to(SRC).with_suffix("").parts)


def top(parts: list[str]) -> str:
    """The layer name of a module: its first component below roadload."""
    return parts[0] if parts else "__init__"


def imports_of(path: Path) -> list[tuple[int, list[str]]]:
    """(line, module path below roadload) of every relative import in ``path``."""
    here = dotted(path)
    package = here[:-1] if here[-1] != "__init__" else here[:-1]
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package[: len(package) - (node.level - 1)]
            if node.module:
                out.append((node.lineno, [*base, *node.module.split(".")]))
            else:
                out.extend((node.lineno, [*base, a.name]) for a in node.names)
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("roadload"):
            out.append((node.lineno, node.module.split(".")[1:]))
        elif isinstance(node, ast.Import):
            out.extend(
                (node.lineno, a.name.split(".")[1:])
                for a in node.names
                if a.name.split(".")[0] == "roadload"
            )
    return out


def test_every_module_has_a_layer():
    missing = {top(dotted(p)) for p in modules()} - set(RANK)
    assert not missing, f"add {sorted(missing)} to LAYERS (and to the README's layout)"


def test_imports_run_from_higher_layers_to_lower_ones():
    wrong = []
    for path in modules():
        me = dotted(path)
        for line, target in imports_of(path):
            if not target or top(target) == top(me):
                continue  # a module of its own package
            if RANK[top(target)] >= RANK[top(me)]:
                wrong.append(f"{path.relative_to(SRC)}:{line} imports {'.'.join(target)}")
    assert not wrong, "\n".join(wrong)


def test_no_exporter_reads_the_scenario_schema_parameters_or_engine():
    wrong = []
    for path in (SRC / "exporters").rglob("*.py"):
        for line, target in imports_of(path):
            if target and top(target) in EXPORTERS_MAY_NOT_READ:
                wrong.append(f"{path.relative_to(SRC)}:{line} imports {'.'.join(target)}")
    assert not wrong, "\n".join(wrong)


def test_no_private_name_is_imported_from_another_module():
    wrong = []
    for path in modules():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (
                node.level or "roadload" in (node.module or "")
            ):
                wrong += [
                    f"{path.relative_to(SRC)}:{node.lineno} imports {a.name}"
                    for a in node.names
                    if a.name.startswith("_") and not a.name.startswith("__")
                ]
    assert not wrong, "\n".join(wrong)


@pytest.mark.parametrize("path", modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_modules_and_functions_stay_short(path):
    text = path.read_text(encoding="utf-8")
    lines = len(text.splitlines())
    assert lines <= MAX_MODULE_LINES, f"{lines} lines; split the module"
    long = [
        f"{node.name} ({node.end_lineno - node.lineno + 1} lines, line {node.lineno})"
        for node in ast.walk(ast.parse(text))
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
        and node.end_lineno - node.lineno + 1 > MAX_FUNCTION_LINES
    ]
    assert not long, ", ".join(long)
