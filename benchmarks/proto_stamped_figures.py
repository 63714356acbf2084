"""Prototype measurement, not the report's code: plots painted outside WeasyPrint.

    pip install pikepdf
    SOURCE_DATE_EPOCH=1700000000 python benchmarks/proto_stamped_figures.py [SCENARIO ...]

What #13's "PDF CPU halved" would take. WeasyPrint paints SVG node by node
and lays out every character of an SVG ``<text>`` by itself (its
``svg/text.py``): painting the plots is about 40 % of WeasyPrint's time. Here matplotlib writes
each plot as a one-page PDF (Type 3 fonts: glyph procedures with a ToUnicode
map, so the text stays searchable; Type 42 subsets every figure with fontTools
and is 3x slower). The report's HTML gets an empty SVG of the same size in
the plot's place, so WeasyPrint lays out the same pages without painting the
plot. pikepdf (qpdf) then overlays each plot's page as a Form XObject at its
placeholder's position, found from the placeholder's id in WeasyPrint's page
anchors (pypdf's merge_transformed_page took 7.3 CPU s for the five reports,
pikepdf 0.3 s).

It monkeypatches :func:`roadload.exporters.figures.to_svg` and
``pdf.html_to_pdf`` and writes ``/tmp/stamped_<scenario>.pdf``; equations stay
SVG. Not checked here: PDF/A-3b validity after the overlay, alt text, the
attachments' /AF. Prints the CPU seconds of the figures (matplotlib), of
WeasyPrint and of the overlay, cumulated over the scenarios as
``bench_pdf.py`` runs them (one process, the figures' cache kept).
"""

from __future__ import annotations

import io
import re
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    try:
        import pikepdf
    except ImportError:
        sys.exit("this prototype needs pikepdf: pip install pikepdf")
    import matplotlib
    import weasyprint
    from matplotlib.backends.backend_svg import FigureCanvasSVG

    import roadload
    from roadload import resources
    from roadload.exporters import figures, pdf
    from roadload.exporters.pdf import render
    from roadload.report import report_context

    plots: list[bytes] = []

    def to_pdf(fig) -> str:
        """The figure laid out as to_svg does, written as PDF; its placeholder SVG."""
        fig.patch.set_visible(False)
        for ax in fig.axes:
            ax.patch.set_visible(False)
        engine = fig.get_layout_engine()
        if engine is not None:
            FigureCanvasSVG(fig)
            engine.execute(fig)
            fig.set_layout_engine(None)
        buf = io.BytesIO()
        with matplotlib.rc_context({"pdf.fonttype": 3}):
            fig.savefig(buf, format="pdf", metadata={"CreationDate": None})
        plots.append(buf.getvalue())
        w, h = fig.get_size_inches() * 72
        return (
            f"<svg xmlns='http://www.w3.org/2000/svg' width='{w}pt' height='{h}pt' "
            f"viewBox='0 0 {w} {h}'><desc>plot{len(plots) - 1}</desc></svg>"
        )

    def placeholder_id(m: re.Match) -> str:
        svg = captured["figures"][m.group(1)].decode()
        k = re.search(r"<desc>plot(\d+)</desc>", svg)
        return f'id="plot{k.group(1)}" src="{m.group(1)}"' if k else m.group(0)

    def capture(html, _embedded, _built, _where, figures_by_uri):
        captured.update(html=html, figures=figures_by_uri)
        return b""

    captured: dict = {}
    figures.to_svg = to_pdf
    pdf.html_to_pdf = capture
    base_url = str(resources.data_dir("templates"))
    cpu = {"figures": 0.0, "weasyprint": 0.0, "overlay": 0.0}
    paths = sys.argv[1:] or sorted(str(p) for p in (ROOT / "scenarios").glob("*.yaml"))
    for path in paths:
        captured.clear()
        result = roadload.run_scenario(roadload.load_scenario(path))
        t = time.process_time()
        pdf.build_pdf(result, report_context(result), workers=1)
        cpu["figures"] += time.process_time() - t
        uri = re.escape(render.FIGURE_SCHEME) + r'[^"]*'
        html = re.sub(f'src="({uri})"', placeholder_id, captured["html"])
        fetcher = render._fetcher_class()(captured["figures"])
        t = time.process_time()
        doc = weasyprint.HTML(string=html, base_url=base_url, url_fetcher=fetcher).render()
        data = doc.write_pdf(pdf_variant=pdf.PDF_VARIANT)
        cpu["weasyprint"] += time.process_time() - t
        t = time.process_time()
        target = pikepdf.open(io.BytesIO(data))
        for i, page in enumerate(doc.pages):
            height = float(target.pages[i].mediabox[3])
            for anchor, position in page.anchors.items():
                if not re.fullmatch(r"plot[0-9]+", anchor):
                    continue
                x, y = position[0] * 0.75, height - position[1] * 0.75  # CSS px -> pt, from below
                source = pikepdf.open(io.BytesIO(plots[int(anchor[4:])]))  # alive while copied
                plot = source.pages[0]
                w, h = float(plot.mediabox[2]), float(plot.mediabox[3])
                rect = pikepdf.Rectangle(x, y - h, x + w, y)
                pikepdf.Page(target.pages[i]).add_overlay(plot, rect)
        out = io.BytesIO()
        target.save(out, deterministic_id=True)
        cpu["overlay"] += time.process_time() - t
        name = Path(path).stem
        Path(f"/tmp/stamped_{name}.pdf").write_bytes(out.getvalue())
        shown = {k: round(v, 2) for k, v in cpu.items()}
        print(f"{name}: cumulated CPU s {shown}, {len(out.getvalue()) // 1000} kB", flush=True)
    print(f"total {sum(cpu.values()):.2f} CPU s")


if __name__ == "__main__":
    main()
