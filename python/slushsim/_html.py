"""Notebook rendering: ``_repr_html_`` of results, a summary table and the
main figure (the library's PNG, embedded)."""

from __future__ import annotations

import base64
import html
from typing import Iterable, Optional


def _cell(v) -> str:
    if isinstance(v, float):
        return html.escape(f"{v:.6g}")
    return html.escape(str(v))


def page(
    title: str,
    rows: Iterable[tuple],
    figure: Optional[bytes] = None,
    caption: str = "",
    warnings: Iterable = (),
) -> str:
    """A title, a two-column table of (label, value), the warnings, a PNG."""
    parts = [f"<div class='slushsim'><strong>{html.escape(title)}</strong>"]
    parts.append("<table>")
    for k, v in rows:
        parts.append(f"<tr><th style='text-align:left'>{html.escape(str(k))}</th><td>{_cell(v)}</td></tr>")
    parts.append("</table>")
    ws = [str(w) for w in warnings]
    if ws:
        parts.append("<p><strong>Warnings</strong> (do not trust the numbers above as they are):</p><ul>")
        parts.extend(f"<li>{html.escape(w)}</li>" for w in ws)
        parts.append("</ul>")
    if figure:
        b64 = base64.b64encode(figure).decode("ascii")
        parts.append(
            f"<figure><img src='data:image/png;base64,{b64}' style='max-width:100%'/>"
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )
    parts.append("</div>")
    return "".join(parts)
