"""Drive cycles: the built-in library, user cycle files and modal cycles.

A :class:`Cycle` is a speed trace (time [s], speed [km/h], grade [-]) with its
phases and metadata. Built-in cycles live in the top-level ``cycles/`` folder
as a CSV trace (or breakpoints, or a composition of other cycles) plus a YAML
sidecar of metadata; user cycles are CSV files or .xlsx sheets whose speed
column names its unit (``speed_kmh``, ``speed_m_s``, ``speed_mph``).

This package's modules, each importing only those before it:

- :mod:`.trace`: :class:`Cycle`, :class:`Phase`, :class:`CycleFacts`, the limits
  of a trace and :func:`make_cycle` / :func:`cycle_from_breakpoints`;
- :mod:`.header`: the columns a cycle file may have, and the check of its header;
- :mod:`.tables`: the rows of a CSV file or an .xlsx sheet, as float columns;
- :mod:`.files`: :func:`read_cycle_file` (type and size limits, grade, the cache);
- :mod:`.library`: the built-in cycles and their names.

The names below are the package's interface; each is defined, and read, in its
module (a test that patches a limit patches it there).
"""

from __future__ import annotations

from .files import (
    CACHE_FILE_BYTES,
    CACHE_SAMPLES,
    CSV_BYTES_PER_SAMPLE,
    ELEVATION_STANDSTILL_TOLERANCE_M,
    MIN_FILE_LIMIT_BYTES,
    XLSX_BYTES_PER_SAMPLE,
    clear_cycle_cache,
    cycle_from_frame,
    grade_from_elevation,
    max_file_bytes,
    read_cycle_file,
)
from .header import (
    ELEVATION_COLUMN,
    GRADE_COLUMNS,
    GRADE_SOURCES,
    KNOWN_COLUMNS,
    SHOWN_COLUMNS,
    SPEED_COLUMNS,
    TIME_COLUMN,
)
from .library import aliases, builtin_names, canonical_name, cycles_dir, load_builtin
from .tables import (
    FAST_CSV_MAX_CELLS,
    MAX_HEADER_CHARS,
    MAX_XLSX_PART_BYTES,
    parse_number,
    read_csv_rows,
)
from .trace import (
    DEFAULT_MAX_SAMPLES,
    MAX_GRADE,
    MAX_SAMPLES_CEILING,
    MAX_SPEED_KMH,
    MAX_TIME_S,
    MIN_STEP_S,
    Cycle,
    CycleFacts,
    Phase,
    check_phases,
    cycle_facts,
    cycle_from_breakpoints,
    make_cycle,
)

__all__ = [
    "cycle_from_frame",
    "CACHE_FILE_BYTES",
    "CACHE_SAMPLES",
    "CSV_BYTES_PER_SAMPLE",
    "DEFAULT_MAX_SAMPLES",
    "ELEVATION_COLUMN",
    "ELEVATION_STANDSTILL_TOLERANCE_M",
    "FAST_CSV_MAX_CELLS",
    "GRADE_COLUMNS",
    "GRADE_SOURCES",
    "KNOWN_COLUMNS",
    "MAX_GRADE",
    "MAX_HEADER_CHARS",
    "MAX_SAMPLES_CEILING",
    "MAX_SPEED_KMH",
    "MAX_TIME_S",
    "MAX_XLSX_PART_BYTES",
    "MIN_FILE_LIMIT_BYTES",
    "MIN_STEP_S",
    "SHOWN_COLUMNS",
    "SPEED_COLUMNS",
    "TIME_COLUMN",
    "XLSX_BYTES_PER_SAMPLE",
    "Cycle",
    "CycleFacts",
    "Phase",
    "aliases",
    "builtin_names",
    "canonical_name",
    "check_phases",
    "clear_cycle_cache",
    "cycle_facts",
    "cycle_from_breakpoints",
    "cycles_dir",
    "grade_from_elevation",
    "load_builtin",
    "make_cycle",
    "max_file_bytes",
    "parse_number",
    "read_csv_rows",
    "read_cycle_file",
]
