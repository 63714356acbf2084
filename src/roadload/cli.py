"""The ``report`` (alias ``roadload``) command: a thin layer over the library."""

from __future__ import annotations

import sys
import time
import traceback
from pathlib import Path

import click

from . import __version__
from . import cycles as cyc
from .errors import RoadloadError
from .plausibility import scenario_warnings
from .report import FORMATS, preflight, write_report
from .run import run_scenario
from .scenario import load_scenario, output_key

EXIT_OK = 0
"""Every scenario written (or, with --check, valid)."""
EXIT_FAILED = 1
"""Some scenario not written (bad input, a refused folder, an internal error)."""
EXIT_USAGE = 2
"""The command line itself is wrong (click's usage errors)."""
EXIT_STUDY_FAILED = 3
"""Every scenario written, but some study could not run."""
EXIT_INTERRUPTED = 130
"""Stopped by Ctrl-C (128 + SIGINT); nothing partial is left."""

SCENARIO_SUFFIXES = (".yaml", ".yml")


def stderr_is_terminal() -> bool:
    """Progress lines go to a terminal only (not to a pipe, a file or CI's log)."""
    return sys.stderr.isatty()


def expand_paths(paths: tuple[str, ...]) -> list[Path]:
    """Files as given; folders become their *.yaml/*.yml files, sorted."""
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            out.extend(sorted(f for f in p.iterdir() if f.suffix.lower() in SCENARIO_SUFFIXES))
        else:
            out.append(p)
    return list(dict.fromkeys(out))


def _list_cycles(ctx: click.Context, _param, value):
    if not value or ctx.resilient_parsing:
        return
    aliases: dict[str, list[str]] = {}
    for alias, name in cyc.aliases().items():
        aliases.setdefault(name, []).append(alias)
    for name in cyc.builtin_names():
        c = cyc.load_builtin(name)
        also = f"  (also: {', '.join(sorted(aliases[name]))})" if name in aliases else ""
        click.echo(
            f"{name:22s} {c.duration_s:6.0f} s {c.speed_kmh.max():6.1f} km/h max  "
            f"{len(c.phases)} phase(s)  {c.title}{also}"
        )
    ctx.exit(0)


@click.command(
    context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100},
    epilog=(
        "\b\n"
        "Examples:\n"
        "  report scenarios/*.yaml            every shipped scenario into reports/\n"
        "  report my.yaml -o out -f csv       only the CSV/JSON tables, under out/\n"
        "  report --check my.yaml             validate, show the cycles' facts, write nothing\n"
        "  report --list-cycles               built-in cycle names and aliases\n"
        "\n"
        "Each scenario is written to OUT/<scenario-id>/: summary.csv, summary_phases.csv "
        "and summary.json (per vehicle and cycle, and per phase), <vehicle>/<cycle>.csv "
        "(the per-interval tables), <scenario-id>.xlsx (live formulas) and "
        "<scenario-id>.pdf (PDF/A-3b with the inputs attached), and roadload-manifest.json, "
        "which lists the files roadload wrote there. roadload replaces only files it wrote: "
        "a folder it did not write is refused, so are a folder holding an input and a folder "
        "that another run is writing; the formats not asked for keep their files. A "
        "scenario's files are moved into place only when all of them were written. A "
        "scenario that fails is reported with the file, field and value at fault, and the "
        "others still run. Warnings (implausible but valid inputs) are printed and kept in "
        "the reports.\n"
        "\n"
        "\b\n"
        "Exit status:\n"
        "  0    every scenario written (with --check: every scenario valid)\n"
        "  1    some scenario not written\n"
        "  2    usage error\n"
        "  3    every scenario written, but some study could not run\n"
        "  130  interrupted (Ctrl-C); nothing partial is left\n"
        "\n"
        "SOURCE_DATE_EPOCH, when set, fixes the build date for reproducible files."
    ),
)
@click.argument("scenarios", nargs=-1, required=True, metavar="SCENARIO...")
@click.option(
    "-o",
    "--out",
    "out",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("reports"),
    show_default=True,
    help="Root folder of the reports.",
)
@click.option(
    "-f",
    "--format",
    "formats",
    type=click.Choice(FORMATS),
    multiple=True,
    help="Write only this format (repeat for several). Default: all of " + ", ".join(FORMATS) + ".",
)
@click.option(
    "--check",
    is_flag=True,
    help="Validate every scenario and print its cycles' facts and warnings; write nothing.",
)
@click.option(
    "--strict", is_flag=True, help="Treat warnings as errors: a scenario with one is not written."
)
@click.option("-q", "--quiet", is_flag=True, help="No progress lines (errors are still printed).")
@click.option("--debug", is_flag=True, help="Print the traceback of an internal error.")
@click.option(
    "--list-cycles",
    is_flag=True,
    expose_value=False,
    is_eager=True,
    callback=_list_cycles,
    help="List the built-in cycles and their aliases, then exit.",
)
@click.version_option(__version__, "-V", "--version", prog_name="roadload")
def main(
    scenarios: tuple[str, ...],
    out: Path,
    formats: tuple[str, ...],
    check: bool,
    strict: bool,
    quiet: bool,
    debug: bool,
) -> None:
    """Write fuel-consumption reports for SCENARIO files (YAML), or every .yaml in a folder.

    The method is the backward-facing analysis of Sustainability 2023, 15(6), 5344:
    road loads and wheel force per interval of a drive cycle, fuel from the work,
    and the saving of a mild hybrid that recovers braking work.
    """
    files = expand_paths(scenarios)
    if not files:
        raise click.UsageError("no scenario files found in " + ", ".join(scenarios))
    batch = _Batch(
        out, formats or FORMATS, check, strict, not quiet and stderr_is_terminal(), debug
    )
    try:
        for path in files:
            batch.scenario(path)
    except KeyboardInterrupt:
        click.echo(
            f"interrupted: {batch.done} of {len(files)} scenario(s) done; no partial file was left",
            err=True,
        )
        sys.exit(EXIT_INTERRUPTED)
    sys.exit(batch.finish(len(files)))


def _echo_error(message: str) -> None:
    click.echo(f"error: {message}", err=True)


def format_facts(name: str, facts) -> str:
    """One line of a cycle's facts, as ``--check`` prints them."""
    return (
        f"  {name:22s} {facts.samples:8d} samples {facts.duration_s:8.0f} s "
        f"{facts.distance_km:9.3f} km  top {facts.top_speed_kmh:6.1f} km/h  "
        f"accel +{facts.max_accel_m_s2:.2f}/-{facts.max_decel_m_s2:.2f} m/s2  "
        f"grade {facts.grade_min * 100:.1f} to {facts.grade_max * 100:.1f} %"
    )


class _Batch:
    """One ``report`` invocation: the scenarios in turn, and the tally for the exit status."""

    def __init__(self, out: Path, formats, check: bool, strict: bool, progress: bool, debug: bool):
        self.out, self.formats = out, formats
        self.check, self.strict, self.progress, self.debug = check, strict, progress, debug
        self.failed = 0
        self.with_failed_studies = 0
        self.done = 0
        self.written: dict[str, Path] = {}  # output folder key -> the scenario file that wrote it

    def scenario(self, path: Path) -> None:
        start = time.perf_counter()
        try:
            ok = self._scenario(path, start)
        except RoadloadError as exc:
            _echo_error(str(exc))
            ok = False
        except Exception as exc:  # a bug: say so, keep going with the others
            _echo_error(
                f"{path}: internal error {type(exc).__name__}: {exc} (a bug in roadload: please "
                "report it with the scenario"
                + ("" if self.debug else "; --debug prints the traceback")
                + ")"
            )
            if self.debug:
                click.echo(traceback.format_exc().rstrip(), err=True)
            ok = False
        self.done += 1
        if not ok:
            self.failed += 1

    def _scenario(self, path: Path, start: float) -> bool:
        scenario = load_scenario(path)
        key = output_key(scenario.id)
        if key in self.written:
            _echo_error(
                f"{path}: scenario: id {scenario.id!r} writes the same folder as "
                f"{self.written[key]} in this run; not written"
            )
            return False
        self.written[key] = path
        facts = {c.name: c.facts() for c in scenario.cycles}
        warnings = scenario_warnings(scenario, facts)
        for w in warnings:
            click.echo(f"{'error' if self.strict else 'warning'}: {w}", err=True)
        if self.strict and warnings:
            _echo_error(f"{path}: {len(warnings)} warning(s) and --strict; not written")
            return False
        failures = list(scenario.study_errors)
        if self.check:
            preflight(scenario, self.out, self.formats)
            click.echo(
                f"{scenario.id} ({path}): {len(scenario.vehicles)} vehicle(s) x "
                f"{len(scenario.cycles)} cycle(s), {len(scenario.studies)} valid "
                f"stud{'y' if len(scenario.studies) == 1 else 'ies'}, "
                f"{len(warnings)} warning(s)"
            )
            for name, f in facts.items():
                click.echo(format_facts(name, f))
        else:
            preflight(scenario, self.out, self.formats)
            result = run_scenario(scenario)
            folder = write_report(result, self.out, self.formats)
            failures = result.failed_studies
            if self.progress:
                click.echo(
                    f"{scenario.id}: {len(scenario.vehicles)} vehicle(s) x "
                    f"{len(scenario.cycles)} cycle(s) = {len(result.tables)} run(s) -> {folder} "
                    f"({time.perf_counter() - start:.1f} s)",
                    err=True,
                )
        for failure in failures:
            _echo_error(str(failure))
        if failures:
            self.with_failed_studies += 1
        return True

    def finish(self, total: int) -> int:
        """Print the tally; the exit status."""
        if self.failed:
            what = "invalid" if self.check else "failed"
            click.echo(f"{self.failed} of {total} scenario(s) {what}", err=True)
            return EXIT_FAILED
        if self.with_failed_studies:
            click.echo(
                f"{self.with_failed_studies} of {total} scenario(s) "
                f"{'have invalid' if self.check else 'written with failed'} studies",
                err=True,
            )
            return EXIT_STUDY_FAILED
        return EXIT_OK
