"""Recalculate .xlsx workbooks with LibreOffice headless, every formula forced.

LibreOffice's default for .xlsx is never to recalculate on load (it shows the
cached values). A throw-away user profile whose registrymodifications.xcu sets
``/org.openoffice.Office.Calc/Formula/Load`` ``OOXMLRecalcMode`` = 0 (always)
makes it recompute every formula; converting to .xlsx again stores the
recomputed values as the new cached values, which openpyxl (data_only) reads.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

RECALC_PROFILE = """<?xml version="1.0" encoding="UTF-8"?>
<oor:items xmlns:oor="http://openoffice.org/2001/registry"
 xmlns:xs="http://www.w3.org/2001/XMLSchema"
 xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
<item oor:path="/org.openoffice.Office.Calc/Formula/Load">
 <prop oor:name="OOXMLRecalcMode" oor:op="fuse"><value>0</value></prop></item>
<item oor:path="/org.openoffice.Office.Calc/Formula/Load">
 <prop oor:name="ODFRecalcMode" oor:op="fuse"><value>0</value></prop></item>
</oor:items>
"""
TIMEOUT_S = 600


def soffice() -> str | None:
    """The LibreOffice executable, or None."""
    return shutil.which("soffice") or shutil.which("libreoffice")


def require_soffice() -> str:
    """LibreOffice, or fail (in CI, CI=true) / skip (locally) with the reason."""
    exe = soffice()
    if exe:
        return exe
    reason = (
        "LibreOffice (soffice) is not installed: apt-get install -y --no-install-recommends "
        "libreoffice-calc-nogui"
    )
    if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        pytest.fail(reason + " (required in CI)")
    pytest.skip(reason)


def recalculate(files: list[Path], out_dir: Path) -> dict[Path, Path]:
    """Recalculate ``files`` in one LibreOffice run; returns {input: recalculated copy}.

    The copies land in ``out_dir`` under the inputs' names, so the inputs must
    have distinct names and must not be in ``out_dir``.
    """
    exe = require_soffice()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    names = [Path(f).name for f in files]
    if len(set(names)) != len(names):
        raise ValueError(f"inputs need distinct names: {names}")
    with tempfile.TemporaryDirectory(prefix="lo-profile-") as profile:
        user = Path(profile) / "user"
        user.mkdir()
        (user / "registrymodifications.xcu").write_text(RECALC_PROFILE, encoding="utf-8")
        cmd = [
            exe,
            f"-env:UserInstallation={Path(profile).as_uri()}",
            "--headless",
            "--norestore",
            "--nolockcheck",
            "--convert-to",
            "xlsx:Calc MS Excel 2007 XML",
            "--outdir",
            str(out_dir),
            *(str(f) for f in files),
        ]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S, check=False)
    out = {Path(f): out_dir / Path(f).name for f in files}
    missing = [str(p) for p in out.values() if not p.is_file()]
    if proc.returncode != 0 or missing:
        raise RuntimeError(
            f"LibreOffice failed (exit {proc.returncode}), missing {missing}\n"
            f"stdout: {proc.stdout}\nstderr: {proc.stderr}"
        )
    return out
