"""Reports: one self-contained HTML page of figures, tables and the parameters of every run.

:class:`Report` collects sections (text, matplotlib figures, tables) and writes them as a
single HTML file with the figures embedded as PNG (no network, no other file), rendered with
Jinja2. :func:`gearvib.report.demo.run_demo` builds the demonstration report of
``gearvib demo``.
"""

from __future__ import annotations

import base64
import html
import io
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["Report", "Section", "figure_png", "TEMPLATE"]

#: The page: a title, a table of contents, the sections, and the parameters of every run.
TEMPLATE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{{ title }}</title>
<style>
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0;
       color: #1d2330; background: #f6f7f9; line-height: 1.45; }
header { background: #1f3a5f; color: #fff; padding: 1.4rem 2rem; }
header h1 { margin: 0 0 .3rem 0; font-size: 1.6rem; }
header p { margin: 0; opacity: .85; }
nav { padding: .6rem 2rem; background: #e8ecf2; font-size: .9rem; }
nav a { margin-right: 1.1rem; color: #1f3a5f; text-decoration: none; }
main { max-width: 1100px; margin: 0 auto; padding: 1rem 2rem 3rem; }
section { background: #fff; border-radius: 8px; padding: 1rem 1.4rem; margin: 1.2rem 0;
          box-shadow: 0 1px 3px rgba(0,0,0,.08); }
h2 { color: #1f3a5f; margin-top: .2rem; }
figure { margin: 1rem 0; text-align: center; }
figure img { max-width: 100%; height: auto; }
figcaption { font-size: .9rem; color: #4a5363; margin-top: .3rem; }
table { border-collapse: collapse; margin: .8rem 0; font-size: .9rem; }
th, td { padding: .25rem .7rem; border-bottom: 1px solid #dde2ea; text-align: right; }
th { background: #eef1f6; }
td:first-child, th:first-child { text-align: left; }
pre { background: #f1f3f7; padding: .7rem; overflow-x: auto; font-size: .8rem; }
.note { color: #4a5363; font-size: .92rem; }
</style></head>
<body>
<header><h1>{{ title }}</h1><p>{{ subtitle }}</p></header>
<nav>{% for s in sections %}<a href="#s{{ loop.index }}">{{ s.title }}</a>{% endfor %}
<a href="#parameters">Parameters</a></nav>
<main>
{% for s in sections %}
<section id="s{{ loop.index }}">
<h2>{{ s.title }}</h2>
{% for p in s.text %}<p>{{ p }}</p>{% endfor %}
{% for f in s.figures %}
<figure><img alt="{{ f.caption }}" src="data:image/png;base64,{{ f.png }}">
<figcaption>{{ f.caption }}</figcaption></figure>
{% endfor %}
{% for t in s.tables %}{{ t | safe }}{% endfor %}
{% for n in s.notes %}<p class="note">{{ n }}</p>{% endfor %}
</section>
{% endfor %}
<section id="parameters"><h2>Parameters</h2>
<p class="note">Everything that produced the results above, to reproduce them.</p>
<pre>{{ parameters }}</pre></section>
</main></body></html>
"""


def figure_png(fig: Any, dpi: int = 110) -> str:
    """A matplotlib figure as base64 PNG text (the figure is closed).

    Parameters
    ----------
    fig : matplotlib Figure
        The figure.
    dpi : int
        Resolution.

    Returns
    -------
    str
        The PNG, base64-encoded.
    """
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, facecolor="white")
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _table_html(rows: list[dict], caption: str = "", digits: int = 4) -> str:
    if not rows:
        return ""
    cols = list(rows[0])

    def cell(v):
        if isinstance(v, float):
            return "-" if v != v else f"{v:.{digits}g}"
        return html.escape(str(v))

    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in cols)
    body = "".join("<tr>" + "".join(f"<td>{cell(r.get(c))}</td>" for c in cols) + "</tr>"
                   for r in rows)  # fmt: skip
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


@dataclass
class Section:
    """One section of a report.

    Attributes
    ----------
    title : str
        Its heading.
    text : list of str
        Paragraphs.
    figures : list of dict
        ``{"png": base64 text, "caption": str}``.
    tables : list of str
        HTML tables.
    notes : list of str
        Small print.
    """

    title: str
    text: list[str] = field(default_factory=list)
    figures: list[dict] = field(default_factory=list)
    tables: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def figure(self, fig: Any, caption: str) -> None:
        """Add a matplotlib figure (embedded as PNG; the figure is closed).

        Parameters
        ----------
        fig : matplotlib Figure
            The figure.
        caption : str
            What it shows.
        """
        self.figures.append({"png": figure_png(fig), "caption": caption})

    def table(self, rows: list[dict], caption: str = "") -> None:
        """Add a table of rows (dicts with the same keys, in column order).

        Parameters
        ----------
        rows : list of dict
            The rows.
        caption : str
            Its caption.
        """
        self.tables.append(_table_html(rows, caption))


@dataclass
class Report:
    """A report being built: sections, then :meth:`write`.

    Attributes
    ----------
    title : str
        The page's title.
    subtitle : str
        A line under it.
    sections : list of Section
        The sections, in order.
    parameters : dict
        Everything that produced the results (shown as JSON at the end).
    """

    title: str
    subtitle: str = ""
    sections: list[Section] = field(default_factory=list)
    parameters: dict = field(default_factory=dict)

    def section(self, title: str) -> Section:
        """Start a section.

        Parameters
        ----------
        title : str
            Its heading.

        Returns
        -------
        Section
        """
        s = Section(title)
        self.sections.append(s)
        return s

    def html(self) -> str:
        """The page as HTML text."""
        import jinja2

        env = jinja2.Environment(autoescape=True)
        return env.from_string(TEMPLATE).render(
            title=self.title,
            subtitle=self.subtitle,
            sections=self.sections,
            parameters=json.dumps(self.parameters, indent=1, default=str),
        )

    def write(self, path: str | Path) -> Path:
        """Write the page (atomically: a temporary name, then renamed).

        Parameters
        ----------
        path : path
            The HTML file.

        Returns
        -------
        Path
        """
        import os
        import uuid

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.part")
        try:
            tmp.write_text(self.html(), encoding="utf-8")
            os.replace(tmp, path)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        return path
