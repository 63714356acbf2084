"""The shipped equation drawings: complete, current, and taken only where they were drawn."""

from __future__ import annotations

import json

import pytest

from roadload.exporters import equation_drawings as ed


def _file(path=ed.SHIPPED) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


@pytest.fixture
def fresh(monkeypatch):
    """Both caches emptied, before and after: what the test ships is read again."""
    _forget()
    yield monkeypatch
    monkeypatch.undo()
    _forget()


def _forget() -> None:
    ed._shipped_for.cache_clear()
    ed._equation_svg.cache_clear()


def test_every_equation_a_report_can_print_ships_drawn():
    drawn = {(d["tex"], d["size_pt"]) for d in _file()["drawings"]}
    missing = [t for t in ed.printable() if (t, ed.SIZE_PT) not in drawn]
    assert not missing, "draw them again: python -m roadload.exporters.equation_drawings"
    assert len(ed.printable()) >= 25  # the method's 16 and the models' own


def test_the_shipped_drawings_are_what_this_matplotlib_draws():
    data, here = _file(), ed.environment()
    # roadload's drawing code or settings changed: the file is stale on every machine
    assert here["code"] is not None
    assert data["environment"]["code"] == here["code"], (
        "draw them again: python -m roadload.exporters.equation_drawings"
    )
    if data["environment"] != here:
        # another matplotlib, other fonts or settings: this process draws its equations
        # itself (next test), the file is not used here, so there is nothing to compare
        pytest.skip(f"drawn in {data['environment']}, this is {here}")
    for d in data["drawings"]:
        assert ed.draw_equation(d["tex"], d["size_pt"]) == d["svg"], d["tex"]


def test_a_shipped_drawing_is_taken_only_in_the_environment_it_was_drawn_in(tmp_path, fresh):
    tex = ed.printable()[0]
    path = tmp_path / "drawings.json"
    ed.write_shipped([tex], path)
    data = _file(path)
    assert data["environment"] == ed.environment()
    live = data["drawings"][0]["svg"]
    data["drawings"][0]["svg"] = "<svg>shipped</svg>"  # told apart from a live drawing
    path.write_text(json.dumps(data), encoding="utf-8")
    fresh.setattr(ed, "SHIPPED", path)
    assert ed.equation({"tex": tex}) == "<svg>shipped</svg>"

    others = [
        {"code": "0" * 16},
        {"matplotlib": "3.0.0"},
        {"freetype": "2.0.0"},
        {"fonts": ["rm: system/DejaVuSerif.ttf 1 B"]},
        {"font.family": ["DejaVu Sans"]},
        {"rc": "0" * 16},
    ]
    for other in others:
        assert set(other) <= set(data["environment"])
        path.write_text(json.dumps({**data, "environment": {**data["environment"], **other}}))
        _forget()
        assert ed.equation({"tex": tex}) == live, other


def test_a_setting_of_the_process_that_the_drawing_reads_keeps_the_shipped_ones_out(fresh):
    import matplotlib

    tex = r"R_g = W\,\sin\alpha \approx m\,g\,p"
    assert tex in ed.printable()
    shipped = ed.equation({"tex": tex})
    assert ed.shipped()
    # a matplotlibrc, a style: the letters of math upright instead of italic
    with matplotlib.rc_context({"mathtext.default": "regular"}):
        assert ed.shipped() == {}
        upright = ed.equation({"tex": tex})
        assert upright == ed.draw_equation(tex, ed.SIZE_PT) != shipped
    assert ed.equation({"tex": tex}) == shipped  # the process's own settings again


BAD_FILES = [None, "", "{not json", "[]", '{"environment": 1}', '{"drawings": 3}']


@pytest.mark.parametrize("text", [*BAD_FILES, "in this environment, without drawings"])
def test_without_a_readable_file_every_equation_is_drawn(tmp_path, fresh, text):
    path = tmp_path / "drawings.json"
    if text and text.startswith("in this"):
        text = json.dumps({"environment": ed.environment(), "drawings": [{"svg": "<svg/>"}]})
    if text is not None:
        path.write_text(text, encoding="utf-8")
    fresh.setattr(ed, "SHIPPED", path)
    assert ed.shipped() == {}
    tex = ed.printable()[0]
    assert ed.equation({"tex": tex}) == ed.draw_equation(tex, ed.SIZE_PT)


def test_an_equation_is_drawn_once_per_process(fresh):
    fresh.setattr(ed, "_shipped_for", lambda rc: {})
    tex = ed.printable()[1]
    first = ed.equation({"tex": tex})
    assert ed.equation({"tex": tex}) is first
    assert ed._equation_svg.cache_info().hits == 1
    assert first == ed.draw_equation(tex, ed.SIZE_PT)
