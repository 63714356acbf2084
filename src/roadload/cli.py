"""The ``report`` (alias ``roadload``) command: a thin layer over the library."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from . import cluster
from . import cycles as cyc
from .batch import BatchOptions, Outcome, run_batch, usable_cores
from .formats import FORMATS
from .version import __version__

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

SCENARIO_SUFFIXES = (".yaml", ".yml", ".xlsx")
"""What a folder given as SCENARIO contributes: its YAML scenarios and roadload workbooks."""


def stderr_is_terminal() -> bool:
    """Progress lines go to a terminal only (not to a pipe, a file or CI's log)."""
    return sys.stderr.isatty()


def expand_paths(paths: tuple[str, ...]) -> list[Path]:
    """Files as given; folders become their *.yaml/*.yml/*.xlsx files, sorted (a workbook
    whose name starts with ``~$`` is Excel's lock file of an open one, not a scenario)."""
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            out.extend(
                sorted(
                    f
                    for f in p.iterdir()
                    if f.suffix.lower() in SCENARIO_SUFFIXES and not f.name.startswith("~$")
                )
            )
        else:
            out.append(p)
    return list(dict.fromkeys(out))


def _new_workbook(ctx: click.Context, _param, value):
    if value is None or ctx.resilient_parsing:
        return
    from .errors import RoadloadError
    from .workbooks.template import write_input_workbook

    try:
        path = write_input_workbook(Path(value))
    except RoadloadError as exc:
        click.echo(f"error: {exc}", err=True)
        ctx.exit(EXIT_FAILED)
    click.echo(
        f"wrote {path}: fill in its Vehicles and Cycles sheets (yellow cells), then run "
        f"'report {path}'",
        err=True,
    )
    ctx.exit(EXIT_OK)


def _to_yaml(files: list[Path], quiet: bool) -> int:
    """``--to-yaml``: each workbook's scenario as YAML beside it; the exit status."""
    from .errors import RoadloadError
    from .workbooks import is_workbook_path
    from .workbooks.to_yaml import write_yaml

    failed = 0
    for path in files:
        if not is_workbook_path(path):
            click.echo(f"error: {path}: --to-yaml reads workbooks (.xlsx), not YAML", err=True)
            failed += 1
            continue
        try:
            written = write_yaml(path)
        except RoadloadError as exc:
            click.echo(f"error: {exc}", err=True)
            failed += 1
            continue
        if not quiet:
            extra = f" and {len(written.cycles)} cycle file(s)" if written.cycles else ""
            click.echo(f"{path} -> {written.yaml}{extra}", err=True)
    if failed:
        click.echo(f"{failed} of {len(files)} workbook(s) not converted", err=True)
    return EXIT_FAILED if failed else EXIT_OK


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
        "  report edited.xlsx                 the reports of a workbook report wrote, as edited\n"
        "  report --new-workbook cars.xlsx    an input workbook to describe vehicles in Excel\n"
        "  report --to-yaml edited.xlsx       the workbook's scenario as edited.yaml, for review\n"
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
    "-j",
    "--jobs",
    type=click.IntRange(min=1),
    default=None,
    help="Worker processes: each scenario's run and each of its formats is a task, so even "
    f"one scenario's workbook and PDF are built at once. Default: the usable cores "
    f"({usable_cores()} here); 1 does everything in this process, one scenario after "
    "another.",
)
@click.option(
    "--scheduler",
    metavar="ADDRESS",
    default=None,
    help="Run the batch on the Dask cluster whose scheduler is at ADDRESS "
    "(tcp://host:8786): its workers run the scenarios and build the files, this process "
    "writes the folders. The inputs must be on a file system the workers share, at the "
    f"same paths. Needs: {cluster.INSTALL_HINT}",
)
@click.option(
    "--check",
    is_flag=True,
    help="Validate every scenario and print its cycles' facts and warnings; write nothing.",
)
@click.option(
    "--strict", is_flag=True, help="Treat warnings as errors: a scenario with one is not written."
)
@click.option(
    "-q",
    "--quiet",
    is_flag=True,
    help="No progress bar and no line per written scenario (errors and warnings are still "
    "printed).",
)
@click.option(
    "--to-yaml",
    is_flag=True,
    help="Write the scenario each SCENARIO workbook describes as YAML beside it "
    "(edited.xlsx -> edited.yaml, user cycles as edited.cycles/<cycle>.csv), validated; "
    "no reports. An existing YAML file is replaced only if roadload wrote it.",
)
@click.option(
    "--new-workbook",
    metavar="FILE.xlsx",
    expose_value=False,
    is_eager=True,
    callback=_new_workbook,
    help="Write an empty input workbook (Vehicles, Cycles, Constants, References and Studies "
    "sheets with dropdowns and the schema's ranges), then exit; fill it in and run "
    "'report FILE.xlsx'. An existing file is never replaced.",
)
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
    jobs: int | None,
    scheduler: str | None,
    check: bool,
    strict: bool,
    to_yaml: bool,
    quiet: bool,
    debug: bool,
) -> None:
    """Write fuel-consumption reports for SCENARIO files, or for every scenario in a folder.

    A SCENARIO is a YAML file, a workbook that report wrote (edited in Excel or
    LibreOffice: its input cells are read back, validated as YAML is), or an input
    workbook from --new-workbook.

    The method is the backward-facing analysis of Sustainability 2023, 15(6), 5344:
    road loads and wheel force per interval of a drive cycle, fuel from the work,
    and the saving of a mild hybrid that recovers braking work.
    """
    files = expand_paths(scenarios)
    if not files:
        raise click.UsageError("no scenario files found in " + ", ".join(scenarios))
    if to_yaml:
        sys.exit(_to_yaml(files, quiet))
    if scheduler is not None and jobs is not None:
        raise click.UsageError(
            "-j/--jobs and --scheduler exclude each other: the cluster's workers run the scenarios"
        )
    options = BatchOptions(out, formats or FORMATS, check, strict, debug)
    progress = _Progress(len(files), bar=not quiet and stderr_is_terminal(), lines=not quiet)
    tally = {"failed": 0, "studies": 0, "done": 0}
    on_stage = progress.stage if progress.bar else None
    try:
        if scheduler is None:
            jobs = jobs or usable_cores()
            outcomes = run_batch(files, options, jobs, on_stage, progress.finished, settle=True)
        else:
            outcomes = cluster.run_on_cluster(
                scheduler, files, options, on_stage, progress.finished
            )
        for outcome in outcomes:
            progress.show(outcome)
            tally["done"] += 1
            tally["failed"] += not outcome.ok
            tally["studies"] += outcome.ok and outcome.failed_studies > 0
    except KeyboardInterrupt:
        progress.close()
        click.echo(
            f"interrupted: {tally['done']} of {len(files)} scenario(s) done; "
            "no partial file was left",
            err=True,
        )
        sys.exit(EXIT_INTERRUPTED)
    except cluster.ClusterError as exc:  # the cluster cannot be used at all
        progress.close()
        click.echo(f"error: {exc}", err=True)
        sys.exit(EXIT_USAGE if isinstance(exc, cluster.ClusterUnavailable) else EXIT_FAILED)
    progress.close()
    sys.exit(_finish(tally, len(files), check))


class _Progress:
    """The terminal's view of a batch: a live bar on a terminal, else a line per scenario."""

    def __init__(self, total: int, bar: bool, lines: bool):
        self.lines = lines
        self.bar = None
        self.names: dict[int, str] = {}
        if bar:
            from tqdm import tqdm  # only on a terminal

            self.bar = tqdm(total=total, unit="scenario", file=sys.stderr, dynamic_ncols=True)

    def echo(self, text: str, err: bool) -> None:
        if self.bar is not None:
            self.bar.write(text, file=sys.stderr if err else sys.stdout)
        else:
            click.echo(text, err=err)

    def stage(self, index: int, stage: str) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(f"#{index + 1}: {stage}")

    def finished(self, outcome: Outcome) -> None:
        if self.bar is not None:
            self.bar.update(1)

    def show(self, outcome: Outcome) -> None:
        for stream, text in outcome.lines:
            self.echo(text, err=stream == "err")
        if outcome.done and self.lines:
            self.echo(f"{outcome.done} ({outcome.files} files, {outcome.seconds:.1f} s)", err=True)
            for line in outcome.facts:  # what was read: a unit slip shows as a 3 km WLTC
                self.echo(line, err=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _finish(tally: dict, total: int, check: bool) -> int:
    """Print the tally; the exit status."""
    if tally["failed"]:
        what = "invalid" if check else "failed"
        click.echo(f"{tally['failed']} of {total} scenario(s) {what}", err=True)
        return EXIT_FAILED
    if tally["studies"]:
        click.echo(
            f"{tally['studies']} of {total} scenario(s) "
            f"{'have invalid' if check else 'written with failed'} studies",
            err=True,
        )
        return EXIT_STUDY_FAILED
    return EXIT_OK
