"""Writing a study's markdown page and figures (atomically)."""

from __future__ import annotations

import io
from pathlib import Path

from rths_design.io._files import atomic_write


def save_figure(fig, path: Path) -> str:
    """Save a matplotlib figure as PNG through a temporary file; returns the file name."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    atomic_write(path, buf.getvalue())
    return path.name


def write_page(path: Path, title: str, command: str, rows, figures, notes=()) -> None:
    """A report page: the command that made it, a 'quantity | seed | ours | note' table, figures."""
    lines = [f"# {title}", "", f"Regenerate: `{command}`", "",
             "| quantity | seed | ours | note |", "|---|---|---|---|"]
    lines += [f"| {q} | {s} | {o} | {n} |" for q, s, o, n in rows]
    lines.append("")
    lines += [f"- {n}" for n in notes]
    if notes:
        lines.append("")
    lines += [f"![{name}]({name})" for name in figures]
    atomic_write(path, "\n".join(lines) + "\n")
