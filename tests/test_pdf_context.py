"""The contract between the PDF's template and its typed context (exporters/pdf/context.py).

The templates are parsed with jinja2 and every attribute they read is resolved
against the context's dataclasses, following loops, ``set`` and the macros'
arguments. The test fails when the template reads a field the context does not
document, when the context documents a field the template never reads, or when
the template reads a field meant for the Python side only (``template=False``).
The numbering test renders a report and checks that what the reader meets is
numbered 1, 2, 3, ... in reading order.
"""

from __future__ import annotations

import re
import types
import typing
from dataclasses import fields, is_dataclass
from pathlib import Path

import pytest
from jinja2 import meta, nodes

import roadload
from roadload.exporters import pdf
from roadload.exporters.pdf import context as ctx
from roadload.report import report_context

PAPER = Path(__file__).resolve().parents[1] / "scenarios" / "paper_table1.yaml"
MACROS = "m"


def _hints(cls) -> dict:
    return typing.get_type_hints(cls, vars(ctx))


def _element(t):
    """The element type of ``tuple[X, ...]``."""
    if typing.get_origin(t) is tuple:
        args = [a for a in typing.get_args(t) if a is not Ellipsis]
        return args[0] if len(set(args)) == 1 else None
    return None


class Reader:
    """Walks a template's AST, resolving what it reads against the context's types."""

    def __init__(self):
        self.used: set[tuple[type, str]] = set()
        self.errors: list[str] = []
        self.macro_args: dict[str, set] = {}

    def type_of(self, node, scope):
        if isinstance(node, nodes.Name):
            return scope.get(node.name)
        if isinstance(node, nodes.Getattr):
            base = self.type_of(node.node, scope)
            if isinstance(node.node, nodes.Name) and node.node.name == "loop":
                return None
            if not (isinstance(base, type) and is_dataclass(base)):
                self.errors.append(f"reads .{node.attr} of {base!r} (line {node.lineno})")
                return None
            self.used.add((base, node.attr))
            hints = _hints(base)
            if node.attr not in hints:
                self.errors.append(
                    f"reads {base.__name__}.{node.attr}, which the context does not document "
                    f"(line {node.lineno})"
                )
                return None
            return hints[node.attr]
        if isinstance(node, nodes.Getitem):
            self.visit(node.arg, scope)
            return _element(self.type_of(node.node, scope))
        self.visit(node, scope)
        return None

    def visit(self, node, scope):
        if isinstance(node, nodes.For):
            inner = dict(scope)
            element = _element(self.type_of(node.iter, scope))
            if element is None:
                self.errors.append(f"loops over something untyped (line {node.lineno})")
            targets = [node.target, *node.target.find_all(nodes.Name)]
            for name in targets:
                if isinstance(name, nodes.Name):
                    inner[name.name] = element
            for child in node.body:
                self.visit(child, inner)
            for child in node.else_:
                self.visit(child, scope)
            return
        if isinstance(node, nodes.Assign):
            scope[node.target.name] = self.type_of(node.node, scope)
            return
        if isinstance(node, nodes.Macro):
            return  # walked with its arguments' types, see macros()
        if (
            isinstance(node, nodes.Call)
            and isinstance(node.node, nodes.Getattr)
            and isinstance(node.node.node, nodes.Name)
            and node.node.node.name == MACROS
        ):
            for arg in node.args:
                self.macro_args.setdefault(node.node.attr, set()).add(self.type_of(arg, scope))
            return
        if isinstance(node, nodes.Getattr | nodes.Getitem | nodes.Name):
            self.type_of(node, scope)
            return
        for child in node.iter_child_nodes():
            self.visit(child, scope)

    def macros(self, template: nodes.Template):
        for macro in template.find_all(nodes.Macro):
            for t in self.macro_args.get(macro.name, set()):
                scope = {macro.args[0].name: t}
                for child in macro.body:
                    self.visit(child, scope)


@pytest.fixture(scope="module")
def reading():
    env = pdf.environment()
    parse = {name: env.parse(env.loader.get_source(env, name)[0]) for name in env.list_templates()}
    report, macros = parse["report.html"], parse["_macros.html"]
    reader = Reader()
    top = _hints(ctx.Report)
    scope = dict(top)
    for child in report.body:
        reader.visit(child, scope)
    reader.macros(macros)
    return {"reader": reader, "names": meta.find_undeclared_variables(report), "macros": macros}


def _documented() -> set[tuple[type, str]]:
    return {
        (cls, f.name)
        for cls in ctx.CONTEXT_TYPES
        for f in fields(cls)
        if f.metadata["template"] and cls is not ctx.Report
    }


def test_every_field_of_the_context_has_a_help_text():
    for cls in ctx.CONTEXT_TYPES:
        for f in fields(cls):
            assert f.metadata.get("help", "").strip(), f"{cls.__name__}.{f.name}"


def test_the_template_reads_only_documented_fields(reading):
    assert reading["reader"].errors == []
    assert reading["names"] <= {f.name for f in fields(ctx.Report)}
    assert meta.find_undeclared_variables(reading["macros"]) == set()


def test_the_template_reads_every_documented_field(reading):
    assert reading["names"] == {f.name for f in fields(ctx.Report)}
    unused = _documented() - reading["reader"].used
    assert not unused, sorted(f"{c.__name__}.{n}" for c, n in unused)


def test_the_template_reads_no_field_meant_for_python_only(reading):
    internal = {
        (cls, f.name)
        for cls in ctx.CONTEXT_TYPES
        for f in fields(cls)
        if not f.metadata["template"]
    }
    assert internal, "Figure.job, EquationImage.job and Heading.level are internal"
    assert not internal & reading["reader"].used


def test_the_contract_test_sees_an_undocumented_field():
    env = pdf.environment()
    reader = Reader()
    reader.visit(env.parse("{{ summary.table.colour }}"), dict(_hints(ctx.Report)))
    assert reader.errors and "Table.colour" in reader.errors[0]


def test_the_context_classes_are_frozen():
    for cls in ctx.CONTEXT_TYPES:
        assert cls.__dataclass_params__.frozen, cls.__name__
    assert isinstance(ctx.CONTEXT_TYPES, tuple) and ctx.Report in ctx.CONTEXT_TYPES
    assert not any(isinstance(cls, types.ModuleType) for cls in ctx.CONTEXT_TYPES)


def test_numbers_and_anchors_follow_reading_order():
    result = roadload.run_scenario(roadload.load_scenario(PAPER))
    report, refs = pdf.document(result, report_context(result))
    html = pdf.render_html(report)
    for kind in ("fig", "tab"):
        seen = [int(n) for n in re.findall(rf'id="{kind}-(\d+)"', html)]
        assert seen == list(range(1, len(seen) + 1)), kind
    heads = re.findall(r'<h[23] id="(sec-[\d-]+)"[^>]*><span class="num">([\d.]+)</span>', html)
    assert heads[0] == ("sec-1", "1")
    numbers = [tuple(int(x) for x in n.split(".")) for _, n in heads]
    assert numbers == sorted(numbers) and len(set(numbers)) == len(numbers)
    assert all(a == "sec-" + n.replace(".", "-") for a, n in heads)
    toc = re.findall(r'<li class="lvl[12]"><a href="#(sec-[\d-]+)">', html)
    assert toc == [a for a, _ in heads]  # the contents list every heading, in order
    assert {id(r) for r in refs} == {id(r) for r in refs if r.job}  # each drawable has a job
