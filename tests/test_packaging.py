"""The wheel carries the built-in cycles and templates (no checkout needed), the equations
drawn and py.typed."""

from __future__ import annotations

import subprocess
import sys
import zipfile

from conftest import ROOT


def test_wheel_ships_cycles_and_templates_and_finds_them(tmp_path):
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path),
            str(ROOT),
        ],
        check=True,
        capture_output=True,
    )
    (wheel,) = tmp_path.glob("roadload-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "roadload/py.typed" in names  # PEP 561: type checkers read the inline types
    # without it every process draws the equations again (1 s), and nothing else says so
    assert "roadload/exporters/equation_drawings.json" in names
    for cycle in (ROOT / "cycles").iterdir():
        assert f"roadload/_data/cycles/{cycle.name}" in names
    for template in (ROOT / "templates").rglob("*"):
        if template.is_file():
            rel = template.relative_to(ROOT / "templates").as_posix()
            assert f"roadload/_data/templates/{rel}" in names

    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    code = (
        "import roadload, roadload.resources as r; "
        "print(roadload.__file__); print(r.data_dir('cycles')); "
        "print(roadload.load_builtin('ftp75').duration_s)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tmp_path,
        env={"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split("\n")
    assert out[0].startswith(str(site))  # the unpacked wheel, not the checkout
    assert out[1] == str(site / "roadload" / "_data" / "cycles")
    assert out[2] == "1874.0"


def test_scipy_is_imported_only_by_a_solve_study():
    # scipy costs 0.3 s and 36 MiB at start-up; only solve studies need it
    code = (
        "import sys, roadload, roadload.cli, roadload.batch\n"
        "from roadload.exporters import tables\n"
        "r = roadload.run_scenario(roadload.load_scenario(sys.argv[1]))\n"
        "print('scipy' in sys.modules)\n"
    )
    for name, expected in (("paper_table1.yaml", "False"), ("paper_mass_study.yaml", "True")):
        out = subprocess.run(
            [sys.executable, "-c", code, str(ROOT / "scenarios" / name)],
            capture_output=True,
            text=True,
            check=True,
        )
        assert out.stdout.strip() == expected, name
