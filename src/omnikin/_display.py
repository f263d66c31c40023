"""Rich display for notebooks: a small HTML table of a value's facts (no array dumps)."""

from __future__ import annotations

import html

__all__ = ["facts_table"]


def facts_table(title: str, facts) -> str:
    """``<table>`` of (name, value) text pairs under a caption, every string escaped.

    >>> facts_table("Robot", [("wheels", "4 <mecanum>")])
    "<table><caption style='text-align:left'><b>Robot</b></caption><tr><th style='text-align:left'>wheels</th><td style='text-align:left'>4 &lt;mecanum&gt;</td></tr></table>"
    """
    rows = "".join(
        f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
        f"<td style='text-align:left'>{html.escape(v)}</td></tr>"
        for k, v in facts
    )
    return (
        f"<table><caption style='text-align:left'><b>{html.escape(title)}</b></caption>"
        f"{rows}</table>"
    )
