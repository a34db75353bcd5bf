"""The report's HTML pieces: numbers as text (never "-0.00"), tables, matrices, the page and its
style. Private to :mod:`clavel.report`."""

from __future__ import annotations

import datetime as _dt
import html
import re
from typing import Callable, Iterable, Sequence

import numpy as np

from ..view.style import fixed, sig as num

MM = 1e3
__all__ = ["esc", "num", "fixed", "vec", "table", "matrix", "slug", "page", "maths", "STYLE", "MM"]


def esc(x: object) -> str:
    """HTML-escaped text."""
    return html.escape(str(x))


def vec(v: Iterable[float], decimals: int | None = None, scale: float = 1.0) -> str:
    """A vector as "(a, b, c)": 6 significant digits, or ``decimals`` decimals; times ``scale``."""
    vals = [float(x) * scale for x in v]
    if decimals is None:
        return "(" + ", ".join(num(x, 6) for x in vals) + ")"
    return "(" + ", ".join(fixed(x, decimals) for x in vals) + ")"


def table(header: Sequence[str], rows: Sequence[Sequence[str]], cls: str = "") -> str:
    """An HTML table; header cells are escaped, body cells are HTML already."""
    head = "".join(f"<th>{esc(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f'<table class="{cls}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def matrix(m: np.ndarray, decimals: int = 5, name: str = "") -> str:
    """A matrix between brackets, signed fixed-point entries (never "-0.00000"), after
    ``name =`` (HTML) when given."""
    rows = "".join("<tr>" + "".join(f"<td>{fixed(v, decimals, sign=True)}</td>" for v in row) + "</tr>"
                   for row in np.asarray(m))
    label = f'<span class="matrix-name">{name} =</span>' if name else ""
    return f'<div class="matrix-eq">{label}<span class="matrix"><table class="matrix">{rows}</table></span></div>'


def _sup(m: re.Match[str]) -> str:
    return f"<sup>{'−' if m.group(1) else ''}{m.group(2)}</sup>"


#: The plain notation of the analyses' texts and its HTML, applied in this order to the text
#: between the tags of escaped HTML: subscripts, Greek letters, superscripts, relations.
_MATHS: tuple[tuple[str, str | Callable[[re.Match[str]], str]], ...] = (
    (r"\btheta(\d)_dot\b", r"θ̇<sub>\1</sub>"),
    (r"\bJ_theta_ii\b", "J<sub>θ,ii</sub>"),
    (r"\bJ_theta\b", "J<sub>θ</sub>"),
    (r"\bJ_p\b", "J<sub>p</sub>"),
    (r"\bJ\^p\b", "J<sup>p</sup>"),
    (r"\bsigma_min\b", "σ<sub>min</sub>"),
    (r"\btheta(\d)\b", r"θ<sub>\1</sub>"),
    (r"\bphi(\d)\b", r"φ<sub>\1</sub>"),
    (r"\bphi_i\b", "φ<sub>i</sub>"),
    (r"\btheta\b", "θ"),
    (r"\btau\b", "τ"),
    (r"\b([A-Za-z])_(i|ii|z|\d)\b", r"\1<sub>\2</sub>"),
    (r"\^(-?)([0-9A-Za-z])\b", _sup),
    (r" \+- ", " ± "),
    (r"&lt;=", "≤"),
    (r"&gt;=", "≥"),
)


def maths(html_text: str) -> str:
    """``html_text`` (HTML) with the plain notation of its text (``J_theta^-1 J_p``,
    ``theta1_dot``, ``m^3``, ``+-``, ``<=``...) written in HTML (subscripts, superscripts, Greek
    letters): one notation in the whole report. Tags and their attributes (the figures, the 3D
    figure's page) are left as they are."""
    def text(segment: str) -> str:
        for pattern, repl in _MATHS:
            segment = re.sub(pattern, repl, segment)
        return segment

    return "".join(p if p.startswith("<") else text(p) for p in re.split(r"(<[^>]*>)", html_text))


def slug(title: str) -> str:
    """The anchor of a section title."""
    return re.sub(r"[^a-z0-9]+", "-", title.lower()).strip("-")


STYLE = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; max-width: 1100px;
       margin: 2em auto; padding: 0 1em; color: #222; line-height: 1.45; }
h1 { font-size: 1.7em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: .8em 0; } td, th { border: 1px solid #ccc; padding: .25em .6em;
  vertical-align: top; }
th { background: #f3f3f3; text-align: left; }
div.matrix-eq { display: flex; align-items: center; gap: .6em; margin: .8em 0; }
span.matrix { display: inline-block; position: relative; border-left: 2px solid #222; border-right: 2px solid #222;
  padding: 0 .2em; } span.matrix::before, span.matrix::after { content: ""; position: absolute; top: 0; bottom: 0;
  width: .45em; border-top: 2px solid #222; border-bottom: 2px solid #222; }
span.matrix::before { left: 0; } span.matrix::after { right: 0; }
table.matrix { margin: 0; } table.matrix td { font-family: monospace; border: none; text-align: right; padding: .1em .6em; }
.summary { border: 1px solid #bbb; background: #f8f9fb; border-radius: 4px; padding: .4em 1em; margin: 1em 0; }
.summary h2 { margin-top: .3em; font-size: 1.2em; border: none; }
.summary table { margin: .3em 0; width: 100%; } .summary td:first-child { width: 42%; }
.neutral { color: #555; font-weight: bold; } td.verdict-bad { background: #fdecee; }
figure { margin: 1.2em 0; display: block; } figcaption { font-size: .92em; color: #444; margin-top: .3em; }
figure img { width: 100%; height: auto; display: block; }
.yes { color: #0a7a0a; font-weight: bold; } .no { color: #b00020; font-weight: bold; }
.note { color: #555; font-size: .92em; } dl.glossary dt { font-weight: 600; margin-top: .4em; }
dl.glossary dd { margin-left: 1.2em; } .legend span.sw { display: inline-block; width: .9em; height: .9em;
  border-radius: 2px; vertical-align: middle; margin: 0 .3em 0 .9em; }
iframe.scene3d { width: 100%; height: 560px; border: 1px solid #ccc; display: block; }
"""


def page(title: str, sections: Sequence[tuple[str, str]], preamble: str, stamp_note: str) -> str:
    """The whole page: title, a note, the preamble, the table of contents, the sections (title,
    body); the text of the note, the preamble and the bodies in one notation (:func:`maths`)."""
    toc = "".join(f'<li><a href="#{slug(t)}">{esc(t)}</a></li>' for t, _ in sections)
    parts = "".join(f'<section id="{slug(t)}"><h2>{esc(t)}</h2>{maths(body)}</section>' for t, body in sections)
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>{esc(title)}</title>'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<style>{STYLE}</style></head><body><h1>{esc(title)}</h1>"
            f'<p class="note">{maths(esc(stamp_note))}, {stamp}.</p>{maths(preamble)}<ol>{toc}</ol>{parts}</body></html>')
