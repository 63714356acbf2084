"""The report template's context: every value ``report.html`` reads, typed and documented.

Each field carries its help text (``field(metadata={"help": ...})``, read by
:func:`help_text`), in the manner of datasette's documented template context.
The template receives the fields of :class:`Report` as its variables and
nothing else; ``tests/test_pdf_context.py`` fails when the template reads a
field that is not documented here, or when a field here is never read. A
field marked ``template=False`` is for the Python side only (the job that
draws a figure) and must not be read by the template.

Builders (:mod:`.sections`, :mod:`.studies`) make these objects without
numbers; :mod:`.numbering` then numbers the sections, tables and figures in
reading order, and :func:`.render.build_pdf` fills in the drawn figures.
Text is escaped by the template (autoescape); a value that is ``Markup`` is
HTML made here from escaped parts.
"""

from __future__ import annotations

from dataclasses import MISSING, dataclass, field, fields, is_dataclass
from typing import Any

from markupsafe import Markup

from .format import DIMENSIONLESS, symbol_html, unit_html


def doc(help: str, default: Any = MISSING, template: bool = True):
    """A documented field (``template=False``: the template must not read it)."""
    meta = {"help": help, "template": template}
    if default is MISSING:
        return field(metadata=meta)
    return field(default=default, metadata=meta)


def help_text(cls: type) -> dict[str, str]:
    """Field name -> help text of a context class."""
    return {f.name: f.metadata["help"] for f in fields(cls)}


# -- building blocks ----------------------------------------------------------------


@dataclass(frozen=True)
class Heading:
    """A numbered heading; its number and anchor come from :mod:`.numbering`."""

    title: str = doc("the heading's text, as in the table of contents")
    level: int = doc("1 for a section, 2 for a subsection", template=False)
    number: str = doc('its number, "3" or "3.2"', default="")
    anchor: str = doc('the id of the heading element, "sec-3-2"', default="")


@dataclass(frozen=True)
class TocEntry:
    """An entry of the table of contents."""

    number: str = doc("the section's number")
    anchor: str = doc("the anchor of its heading")
    title: str = doc("its title")
    children: tuple[TocEntry, ...] = doc("its subsections, in reading order")


@dataclass(frozen=True)
class Column:
    """A table column: header label, symbol (registry notation) and unit."""

    label: str = doc("the header's text")
    unit: str = doc('the unit as the registry writes it ("m/s2"), "" for none')
    symbol: str = doc('the symbol as the registry writes it ("F_W,X"), "" for none')
    numeric: bool = doc("right-aligned numbers (True) or left-aligned text")
    symbol_html: Markup = doc("the symbol as HTML (subscripts, Greek letters)")
    unit_html: str = doc('the unit for print ("m/s²")')


def column(label: str, unit: str = "", symbol: str = "", numeric: bool = True) -> Column:
    """A column, with its symbol and unit typeset (no unit for a dimensionless one)."""
    unit = "" if unit in DIMENSIONLESS else unit
    return Column(
        label, unit, symbol, numeric, symbol_html(symbol) if symbol else Markup(""), unit_html(unit)
    )


@dataclass(frozen=True)
class Row:
    """A table row."""

    cells: tuple[str | Markup, ...] = doc("one text (or Markup) per column")
    strong: bool = doc("printed bold (a whole cycle, a solution)")


@dataclass(frozen=True)
class Table:
    """A numbered table."""

    caption: str = doc("the caption, after 'Table n.'")
    columns: tuple[Column, ...] = doc("the columns")
    rows: tuple[Row, ...] = doc("the rows")
    note: str = doc("a note printed below the table, '' for none")
    size: str = doc('CSS classes: "small" (font size), "keep" (not split across pages)')
    number: int = doc("its number, in reading order (from :mod:`.numbering`)", default=0)
    anchor: str = doc('the id of the table element, "tab-3"', default="")
    lead: str = doc(
        "what the table gives, the sentence before it after 'Table n' ('' where the "
        "template words it)",
        default="",
    )


def table(caption: str, columns, rows, note: str = "", size: str = "", lead: str = "") -> Table:
    """A table; a short one (25 rows or fewer) stays on one page."""
    keep = "keep" if len(rows) <= 25 else ""
    return Table(caption, tuple(columns), tuple(rows), note, f"{size} {keep}".strip(), lead=lead)


@dataclass(frozen=True)
class Figure:
    """A numbered figure, drawn by :mod:`roadload.exporters.figures`."""

    caption: str = doc("the caption, after 'Figure n.'")
    job: tuple[str, dict] = doc("(figure name, data) to draw", template=False)
    number: int = doc("its number, in reading order (from :mod:`.numbering`)", default=0)
    anchor: str = doc('the id of the figure element, "fig-3"', default="")
    uri: str = doc("the drawn SVG's URI (render.FIGURE_SCHEME)", default="")


@dataclass(frozen=True)
class EquationImage:
    """An equation typeset as an image (not numbered as a figure)."""

    job: tuple[str, dict] = doc('("equation", {tex}) to draw', template=False)
    uri: str = doc("the drawn SVG's URI (render.FIGURE_SCHEME)", default="")


@dataclass(frozen=True)
class Fact:
    """One line of a key/value table."""

    name: str = doc("the key")
    value: str | Markup = doc("the value, text or Markup")


@dataclass(frozen=True)
class CycleInfo:
    """A cycle as the report describes it, with the facts of its trace (all text)."""

    name: str = doc("the cycle's name in the scenario")
    title: str = doc("its title (its name when it has none)")
    regulation: str = doc("the regulation defining it, '' for none")
    source: str = doc("where its trace comes from, '' for none")
    duration_s: str = doc("duration in s, formatted")
    samples: int = doc("samples in its trace")
    distance_km: str = doc("the trapezoidal distance in km, formatted")
    published_distance_km: str = doc("the published distance in km, '' for none")
    max_speed: str = doc("top speed with its unit")
    accel: str = doc("largest acceleration with its unit")
    decel: str = doc("largest deceleration with its unit")
    grade: str = doc("the grade range, 'flat (0 %)' for none")
    phases: str = doc("its phases with their times, one text")


# -- sections, in reading order ---------------------------------------------------------


@dataclass(frozen=True)
class ScenarioInfo:
    id: str = doc("the scenario's id")
    title: str = doc("its title")
    description: str = doc("its description, '' for none")


@dataclass(frozen=True)
class Tool:
    name: str = doc('"roadload"')
    version: str = doc("its version")


@dataclass(frozen=True)
class InputFile:
    file: str = doc("the file as shown, relative to the scenario's folder")
    sha256: str = doc("its SHA-256, hex")


@dataclass(frozen=True)
class AttachmentInfo:
    name: str = doc("the attachment's file name")
    role: str = doc('what it is: "scenario file", "user cycle file", "reference series ..."')
    size: int = doc("its size in bytes")
    sha256: str = doc("its SHA-256, hex")


@dataclass(frozen=True)
class InputsSection:
    heading: Heading = doc("Section 1, 'Report and inputs'")
    inputs: tuple[InputFile, ...] = doc("the scenario file and every other file it read")
    attachments: tuple[AttachmentInfo, ...] = doc("the files embedded in the PDF")


@dataclass(frozen=True)
class WarningNote:
    place: str = doc("where the input is: file and field")
    message: str = doc("what looks wrong")


@dataclass(frozen=True)
class Problems:
    warnings: tuple[WarningNote, ...] = doc("warnings on the inputs")
    failed_studies: tuple[str, ...] = doc("one text per study that could not run")
    stale: tuple[str, ...] = doc("one text per stale file beside the report")


@dataclass(frozen=True)
class HybridLimits:
    table: Table = doc(
        "per limited vehicle and cycle: the hybrid's and the charge-sustaining consumption, "
        "the battery's balance and how long each limit was active"
    )
    statements: tuple[str, ...] = doc(
        "one sentence per limited vehicle and cycle: the charge-sustaining figure, the "
        "battery's end-minus-start energy and the fuel balancing it, the limits' durations"
    )


@dataclass(frozen=True)
class SummarySection:
    heading: Heading = doc("the Summary section")
    problems: Problems = doc("the notes shown on the summary page, when there are any")
    table: Table = doc("consumption per vehicle and cycle")
    hybrid: tuple[HybridLimits, ...] = doc(
        "the mild hybrid's limits (none with the paper's unlimited recovery)"
    )
    comparison: tuple[Table, ...] = doc(
        "the source's values beside this tool's and Eq. (18) against the other model "
        "(none without references)"
    )
    peer: tuple[Table, ...] = doc(
        "the figures in the units peers quote (CO2, mpg, kWh/100 km, wheel power, per "
        "tonne-km), and the fuel by its use where a vehicle has idle or auxiliary loads"
    )
    headlines: tuple[str, ...] = doc("the answer of each solve study, one sentence each")
    phase_figure: Figure = doc("consumption per phase, by cycle and vehicle")
    has_references: bool = doc("whether the scenario gives reference values (Eq. (18))")
    n_vehicles: int = doc("vehicles of the scenario")
    n_cycles: int = doc("cycles of the scenario")
    combined: tuple[Table, ...] = doc(
        "the combined figures per vehicle: US city, highway, 55/45 and label values, and "
        "the scenario's combined: weighting (none where the scenario has neither)",
        default=(),
    )


@dataclass(frozen=True)
class VariantsSection:
    heading: Heading = doc("the section comparing the vehicles")
    baseline: str = doc("the baseline's name")
    baseline_id: str = doc("the baseline's id")
    differs: tuple[Fact, ...] = doc("each other vehicle's name and what it changes")
    table: Table = doc("each vehicle's key figures and their difference from the baseline's")
    overlay: Figure = doc("every vehicle's cumulative fuel and wheel force on the main cycle")


@dataclass(frozen=True)
class ModelInfo:
    what: str = doc('the aspect\'s title ("Rolling resistance")')
    model: str = doc('the model\'s name ("speed_linear")')
    description: str = doc("the model's one-line summary (registry)")
    equations: tuple[EquationImage, ...] = doc("the model's equations (registry)")


@dataclass(frozen=True)
class Fuel:
    name: str = doc("the fuel's name")
    source: str = doc("where its density and calorific value come from")
    co2_source: str = doc("where its CO2 factor comes from; empty: it gives none", default="")


@dataclass(frozen=True)
class VehicleSection:
    heading: Heading = doc("the vehicle's subsection")
    id: str = doc("the vehicle's id")
    name: str = doc("its name (its id when it has none)")
    table: Table = doc("its parameters")
    models: tuple[ModelInfo, ...] = doc("its model of each aspect")
    fuel: Fuel = doc("its fuel")


@dataclass(frozen=True)
class ConstantsSection:
    heading: Heading = doc("the Constants subsection")
    table: Table = doc("the scenario's constants")


@dataclass(frozen=True)
class VehiclesSection:
    heading: Heading = doc("the Vehicles section")
    vehicles: tuple[VehicleSection, ...] = doc(
        "one subsection per vehicle, in file order (none when the vehicles are compared)"
    )
    comparison: tuple[Table, ...] = doc(
        "with several vehicles: one table of every vehicle's parameters, the differences marked"
    )
    constants: ConstantsSection = doc("the constants, after the vehicles")


@dataclass(frozen=True)
class EquationEntry:
    number: str = doc('the paper\'s number ("4") or a label ("RL")')
    image: EquationImage = doc("the typeset equation")
    where: str = doc("what it gives and what its symbols are")


@dataclass(frozen=True)
class MethodSection:
    heading: Heading = doc("the Method section")
    equations_heading: Heading = doc("its Equations subsection")
    equations: tuple[EquationEntry, ...] = doc(
        "the method's equations and those of every model a vehicle uses"
    )
    discretisation_heading: Heading = doc("its Discretisation subsection")
    conventions: tuple[str, ...] = doc("the discretisation rules (roadload.method)")


@dataclass(frozen=True)
class MainVehicle:
    heading: Heading = doc("the vehicle's subsection of the main cycle")
    id: str = doc("the vehicle's id")
    name: str = doc("its name")
    phase_table: Table = doc("consumption per phase")
    work_loads: Figure = doc("work of each road load (Figure 4)")
    work_split: Figure = doc("traction vs recoverable work (Figure 5)")
    work_cumulative: Figure = doc("cumulative work (Figure 6)")
    wheel_force: Figure = doc("longitudinal wheel force (Figure 10)")
    fuel: Figure = doc("cumulative fuel (Figures 11 and 12)")
    battery: tuple[Figure, ...] = doc("the battery's energy vs time (none without a battery)")


@dataclass(frozen=True)
class MainSection:
    heading: Heading = doc("the main cycle's section")
    cycle_heading: Heading = doc("its subsection on the cycle itself")
    cycle: CycleInfo = doc("the main cycle (the scenario's first)")
    speed_accel: Figure = doc("speed and acceleration (Figure 2)")
    speed_distance: Figure = doc("speed and distance (Figure 3)")
    vehicles: tuple[MainVehicle, ...] = doc("one subsection per vehicle")


@dataclass(frozen=True)
class StudySection:
    heading: Heading = doc("the study's subsection")
    id: str = doc("the study's id")
    kind: str = doc("its kind (sweep, solve, models, compare)")
    failed: bool = doc("it could not run")
    internal: bool = doc("it failed because of a bug in roadload")
    reason: str = doc("why it could not run, '' when it ran")
    facts: tuple[Fact, ...] = doc("what it studies, as a key/value table")
    figures: tuple[Figure, ...] = doc("its figures")
    tables: tuple[Table, ...] = doc("its tables")


@dataclass(frozen=True)
class StudiesSection:
    heading: Heading = doc("the Studies section")
    studies: tuple[StudySection, ...] = doc("every study, in the file's order")
    any_failed: bool = doc("some study could not run")


@dataclass(frozen=True)
class AppendixVehicle:
    id: str = doc("the vehicle's id")
    name: str = doc("its name")
    phase_table: Table = doc("consumption per phase")
    fuel: Figure = doc("cumulative fuel (as Figures A1-A4)")
    wheel_force: Figure = doc("longitudinal wheel force")


@dataclass(frozen=True)
class AppendixCycle:
    heading: Heading = doc("the cycle's subsection")
    cycle: CycleInfo = doc("the cycle")
    speed: Figure = doc("its speed and acceleration, and its grade where it has one")
    vehicles: tuple[AppendixVehicle, ...] = doc("each vehicle on it")


@dataclass(frozen=True)
class AppendixSection:
    heading: Heading = doc("the appendix section")
    cycles: tuple[AppendixCycle, ...] = doc("the scenario's other cycles")


@dataclass(frozen=True)
class Report:
    """The template's variables: ``report.html`` reads these, in this order."""

    scenario: ScenarioInfo = doc("the scenario")
    tool: Tool = doc("the tool that built the report")
    built: str = doc('the build date as printed, "YYYY-MM-DD HH:MM:SS UTC"')
    built_iso: str = doc("the same as W3C date-time (PDF metadata)")
    contents: tuple[TocEntry, ...] = doc("the table of contents (from :mod:`.numbering`)")
    inputs: InputsSection = doc("Section 1: the report and its inputs")
    summary: SummarySection = doc("Section 2: summary")
    variants: tuple[VariantsSection, ...] = doc("the vehicles compared (none for one vehicle)")
    vehicles: VehiclesSection = doc("Section 3: vehicles and constants")
    method: MethodSection = doc("Section 4: method")
    main: MainSection = doc("Section 5: the main cycle")
    studies: tuple[StudiesSection, ...] = doc("the studies (none when the scenario has none)")
    appendix: tuple[AppendixSection, ...] = doc("the other cycles (none for a single cycle)")

    def variables(self) -> dict[str, Any]:
        """The template's variables: the fields, by name."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


CONTEXT_TYPES: tuple[type, ...] = tuple(
    v for v in list(globals().values()) if isinstance(v, type) and is_dataclass(v)
)
"""Every class of the context (what the contract test checks)."""
