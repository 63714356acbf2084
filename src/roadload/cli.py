"""The ``report`` (alias ``roadload``) command: a thin layer over the library."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import click

from . import __version__
from . import cycles as cyc
from .errors import RoadloadError
from .report import FORMATS, write_report
from .run import run_scenario
from .scenario import load_scenario, output_key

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
        "  report --list-cycles               built-in cycle names and aliases\n"
        "\n"
        "Each scenario is written to OUT/<scenario-id>/: summary.csv, summary_phases.csv "
        "and summary.json (per vehicle and cycle, and per phase), <vehicle>/<cycle>.csv "
        "(the per-interval tables), <scenario-id>.xlsx (live formulas) and "
        "<scenario-id>.pdf (PDF/A-3b with the inputs attached). A folder is replaced only "
        "when all its files were written. A scenario that fails is reported with the file, "
        "field and value at fault, and the others still run; the exit status is 1 if any "
        "failed. SOURCE_DATE_EPOCH, when set, fixes the build date for reproducible files."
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
@click.option("-q", "--quiet", is_flag=True, help="No progress lines (errors are still printed).")
@click.option(
    "--list-cycles",
    is_flag=True,
    expose_value=False,
    is_eager=True,
    callback=_list_cycles,
    help="List the built-in cycles and their aliases, then exit.",
)
@click.version_option(__version__, "-V", "--version", prog_name="roadload")
def main(scenarios: tuple[str, ...], out: Path, formats: tuple[str, ...], quiet: bool) -> None:
    """Write fuel-consumption reports for SCENARIO files (YAML), or every .yaml in a folder.

    The method is the backward-facing analysis of Sustainability 2023, 15(6), 5344:
    road loads and wheel force per interval of a drive cycle, fuel from the work,
    and the saving of a mild hybrid that recovers braking work.
    """
    progress = not quiet and stderr_is_terminal()
    files = expand_paths(scenarios)
    if not files:
        raise click.UsageError("no scenario files found in " + ", ".join(scenarios))
    failed = 0
    written: dict[str, Path] = {}  # output folder key -> the scenario file that wrote it
    for path in files:
        start = time.perf_counter()
        try:
            scenario = load_scenario(path)
            key = output_key(scenario.id)
            if key in written:
                failed += 1
                click.echo(
                    f"error: {path}: scenario: id {scenario.id!r} writes the same folder as "
                    f"{written[key]} in this run; not written",
                    err=True,
                )
                continue
            written[key] = path
            result = run_scenario(scenario)
            folder = write_report(result, out, formats or FORMATS)
        except RoadloadError as exc:
            failed += 1
            click.echo(f"error: {exc}", err=True)
            continue
        except Exception as exc:  # a bug: say so, keep going with the others
            failed += 1
            click.echo(f"error: {path}: internal error {type(exc).__name__}: {exc}", err=True)
            continue
        if result.errors:
            failed += 1
            for message in result.errors:
                click.echo(f"error: {message}", err=True)
        if progress:
            n = len(result.tables)
            click.echo(
                f"{scenario.id}: {len(scenario.vehicles)} vehicle(s) x {len(scenario.cycles)} "
                f"cycle(s) = {n} run(s) -> {folder} ({time.perf_counter() - start:.1f} s)",
                err=True,
            )
    if failed:
        click.echo(f"{failed} of {len(files)} scenario(s) failed", err=True)
        sys.exit(1)
