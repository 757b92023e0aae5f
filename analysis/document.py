"""The report's document: small blocks (text, table, image, code, details, section) and their two
renderings, a self-contained HTML page and its Markdown twin.

Both renderers read the same list of blocks, so the twins cannot drift apart. The HTML inlines
figures as base64 PNG (nothing external); the Markdown links the PNG files beside it.
"""

from __future__ import annotations

import base64
import html
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from analysis.formatting import MISSING, is_missing

# --- the blocks --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Text:
    text: str


@dataclass(frozen=True)
class Note:
    """What the reader must know before any number (an unfinished campaign): set apart."""

    text: str


@dataclass(frozen=True)
class Table:
    frame: pd.DataFrame


@dataclass(frozen=True)
class Image:
    path: Path  # a PNG inside the output directory
    caption: str


@dataclass(frozen=True)
class Code:
    text: str


@dataclass(frozen=True)
class Details:
    """Collapsed by default (and so left out of a printout): long provenance."""

    summary: str
    blocks: list[Any] = field(default_factory=list)


@dataclass(frozen=True)
class Section:
    title: str
    blocks: list[Any] = field(default_factory=list)
    level: int = 2


Block = Text | Note | Table | Image | Code | Details | Section

# --- HTML --------------------------------------------------------------------------------------

_CSS = """
body { font-family: system-ui, sans-serif; max-width: 1150px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.45; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.9em; }
th, td { border-bottom: 1px solid #ddd; padding: 0.3em 0.7em; text-align: left;
         vertical-align: top; }
th { background: #f4f4f4; }
figure { margin: 1em 0; } figure img { max-width: 100%; }
figcaption { color: #555; font-size: 0.9em; }
pre { background: #f6f6f6; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }
details { margin: 0.6em 0; } summary { cursor: pointer; color: #345; }
.subtitle { color: #444; margin-top: -0.4em; }
.note { background: #fff4e0; border-left: 4px solid #e0a030; padding: 0.5em 0.8em; }
@media print {
  body { max-width: none; margin: 0; font-size: 9.5pt; }
  figure, table { break-inside: avoid; }
  details:not([open]) { display: none; }
}
"""


def render_html(title: str, blocks: list[Block], subtitle: str = "") -> str:
    """A standalone HTML page: styles and figures inline, no external reference."""
    body = "\n".join(_html(b) for b in blocks)
    sub = f'<p class="subtitle">{html.escape(subtitle)}</p>\n' if subtitle else ""
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{html.escape(title)}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n"
        f"<h1>{html.escape(title)}</h1>\n{sub}{body}\n</body>\n</html>\n"
    )


def _html(block: Block) -> str:
    if isinstance(block, Section):
        inner = "\n".join(_html(b) for b in block.blocks)
        heading = f"<h{block.level}>{html.escape(block.title)}</h{block.level}>"
        return f"<section>\n{heading}\n{inner}\n</section>"
    if isinstance(block, Details):
        inner = "\n".join(_html(b) for b in block.blocks)
        return f"<details>\n<summary>{html.escape(block.summary)}</summary>\n{inner}\n</details>"
    if isinstance(block, Text):
        return f"<p>{html.escape(block.text)}</p>"
    if isinstance(block, Note):
        return f'<p class="note">{html.escape(block.text)}</p>'
    if isinstance(block, Code):
        return f"<pre><code>{html.escape(block.text)}</code></pre>"
    if isinstance(block, Table):
        return block.frame.to_html(index=False, border=0, na_rep=MISSING, escape=True)
    data = base64.b64encode(block.path.read_bytes()).decode("ascii")
    caption = html.escape(block.caption)
    return (
        f'<figure><img src="data:image/png;base64,{data}" alt="{caption}">'
        f"<figcaption>{caption}</figcaption></figure>"
    )


# --- Markdown ----------------------------------------------------------------------------------


def render_markdown(title: str, blocks: list[Block], out_dir: Path, subtitle: str = "") -> str:
    """The Markdown twin; images are links to the PNG files in `out_dir`."""
    head = f"# {title}\n\n" + (f"*{subtitle}*\n\n" if subtitle else "")
    return head + "\n\n".join(_markdown(b, out_dir) for b in blocks) + "\n"


def _markdown(block: Block, out_dir: Path) -> str:
    if isinstance(block, Section):
        inner = "\n\n".join(_markdown(b, out_dir) for b in block.blocks)
        return f"{'#' * block.level} {block.title}\n\n{inner}"
    if isinstance(block, Details):  # GitHub and most viewers fold <details> in Markdown too
        inner = "\n\n".join(_markdown(b, out_dir) for b in block.blocks)
        return (
            f"<details>\n<summary>{html.escape(block.summary)}</summary>\n\n{inner}\n\n</details>"
        )
    if isinstance(block, Text):
        return block.text
    if isinstance(block, Note):
        return f"> **Note:** {block.text}"
    if isinstance(block, Code):
        return f"```\n{block.text}\n```"
    if isinstance(block, Table):
        return markdown_table(block.frame)
    return f"![{block.caption}]({block.path.relative_to(out_dir).as_posix()})\n\n*{block.caption}*"


def markdown_table(frame: pd.DataFrame) -> str:
    """A GitHub-flavoured Markdown table (pandas' to_markdown needs the optional tabulate)."""

    def cell(value: Any) -> str:
        text = MISSING if is_missing(value) else value
        return " ".join(str(text).split()).replace("|", "\\|")

    header = [cell(c) for c in frame.columns]
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in frame.itertuples(False)]
    return "\n".join(lines)
