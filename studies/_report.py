"""Writing a study's markdown page and figures (atomically)."""

from __future__ import annotations

from pathlib import Path

from rths_design.io import atomic_write
from rths_design.plotting import save_figure as _save_figure


def save_figure(fig, path: Path) -> str:
    """Save a matplotlib figure as PNG through a temporary file; returns the file name."""
    _save_figure(fig, path)
    return path.name


def write_page(path: Path, title: str, command: str, rows, figures, notes=()) -> None:
    """A report page: the command that made it, a 'quantity | seed | ours | note' table, figures."""
    lines = [f"# {title}", "", f"Regenerate: `{command}`", "",
             "| quantity | seed | ours | note |", "|---|---|---|---|"]
    cell = lambda x: str(x).replace("|", "\\|")  # noqa: E731 - a '|' in a cell would split it
    lines += [f"| {cell(q)} | {cell(s)} | {cell(o)} | {cell(n)} |" for q, s, o, n in rows]
    lines.append("")
    lines += [f"- {n}" for n in notes]
    if notes:
        lines.append("")
    lines += [f"![{name}]({name})" for name in figures]
    atomic_write(path, "\n".join(lines) + "\n")
