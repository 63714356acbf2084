"""Exporters: each writes one kind of file from a :class:`ScenarioResult`.

An exporter is a function ``(result, folder, context) -> list[Path]`` that
writes into ``folder`` (a staging folder: :func:`roadload.report.write_report`
renames it into place only when every exporter has succeeded).
"""
