"""The two renderers of the report's sections (``report.content``): a
self-contained HTML page, every text escaped, and Markdown."""

from __future__ import annotations

from collections.abc import Sequence
from html import escape

from granshock_cli.report.document import (
    HTML,
    MD,
    Block,
    Bullets,
    Code,
    Em,
    Image,
    Inline,
    Note,
    Para,
    Pre,
    Section,
    Table,
    Video,
    shown,
)

CSS = """
body{font-family:system-ui,Helvetica,Arial,sans-serif;max-width:1200px;margin:2em auto;
padding:0 1em;color:#222;line-height:1.4}
h1{font-size:1.6em} h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;
margin-top:1.8em} figure{margin:1.2em 0} figure img,figure video{max-width:100%;height:auto;
border:1px solid #eee} figcaption{font-size:.9em;color:#444} table{border-collapse:collapse;
font-size:.82em;margin:.6em 0} td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}
th{background:#f3f3f3} table.text td{text-align:left;vertical-align:top}
.warn{color:#8a4b00} .skip{color:#777;font-style:italic}
pre{background:#f7f7f7;padding:.6em;overflow-x:auto;font-size:.8em}
"""


# ---- HTML ----

def html_inline(text: Sequence[Inline]) -> str:
    out = []
    for piece in text:
        if isinstance(piece, Code):
            out.append(f"<code>{escape(piece.text)}</code>")
        elif isinstance(piece, Em):
            out.append(f"<i>{escape(piece.text)}</i>")
        else:
            out.append(escape(piece))
    return "".join(out)


def html_table(head: Sequence[str], rows: Sequence[Sequence[str]], kind: str = "") -> str:
    h = "".join(f"<th>{escape(c)}</th>" for c in head)
    body = "".join("<tr>" + "".join(f"<td>{escape(c)}</td>" for c in row) + "</tr>"
                   for row in rows)
    cls = f" class=\"{escape(kind)}\"" if kind else ""
    return f"<table{cls}><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>"


def html_block(b: Block) -> str:
    match b:
        case Para():
            return f"<p>{html_inline(b.text)}</p>"
        case Note():
            return f"<p class=\"skip\">{escape(b.text)}</p>"
        case Bullets():
            cls = f" class=\"{escape(b.kind)}\"" if b.kind else ""
            items = "".join(f"\n<li{cls}>{html_inline(i)}</li>" for i in b.items)
            return f"<ul>{items}\n</ul>"
        case Table():
            return html_table(b.head, b.rows, b.kind)
        case Pre():
            return f"<pre>{escape(b.text)}</pre>"
        case Image():
            return (f"<figure id=\"{escape(b.name)}\"><img src=\"{escape(b.png)}\" "
                    f"alt=\"{escape(b.title)}\"><figcaption><b>{escape(b.title)}.</b> "
                    f"{escape(b.caption)} (<a href=\"{escape(b.pdf)}\">PDF</a>)</figcaption>"
                    "</figure>")
        case Video():
            media = (f"<video src=\"{escape(b.file)}\" controls loop muted autoplay playsinline>"
                     f"</video>" if b.kind == "mp4" else
                     f"<img src=\"{escape(b.file)}\" alt=\"{escape(b.title)}\">")
            return (f"<figure id=\"{escape(b.name)}\">{media}<figcaption><b>{escape(b.title)}."
                    f"</b> {escape(b.caption)}</figcaption></figure>")
    raise TypeError(f"no HTML for {type(b).__name__}")


def to_html(sections: Sequence[Section]) -> str:
    """One page; its <title> is the first level-1 section's."""
    title = next((s.title for s in sections if s.level == 1), "")
    parts = [f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
             f"<title>{escape(title)}</title><style>{CSS}</style></head><body>"]
    for s in sections:
        blocks = shown(s, HTML)
        if blocks:
            parts.append(f"<h{s.level}>{escape(s.title)}</h{s.level}>")
            parts += [html_block(b) for b in blocks]
    parts.append("</body></html>\n")
    return "\n".join(parts)


# ---- Markdown ----

def md_inline(text: Sequence[Inline]) -> str:
    out = []
    for piece in text:
        if isinstance(piece, Code):
            out.append(f"`{piece.text}`")
        elif isinstance(piece, Em):
            out.append(f"*{piece.text}*")
        else:
            out.append(piece)
    return "".join(out)


def md_cell(text: str) -> str:
    """A table cell that cannot end its row or split into two cells: "|" escaped
    (Markdown shows it as "|", as in abs(v_S - c0) written |v_S - c0|)."""
    return text.replace("\\", "\\\\").replace("|", "\\|").replace("\n", " ")


def md_table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(md_cell(c) for c in head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(md_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def md_block(b: Block) -> str:
    match b:
        case Para():
            return md_inline(b.text)
        case Note():
            return f"*{b.text}*"
        case Bullets():
            return "\n".join(f"- {md_inline(i)}" for i in b.items)
        case Table():
            return md_table(b.head, b.rows)
        case Pre():
            return "```\n" + b.text.rstrip("\n") + "\n```"
        case Image():
            return f"![{b.title}]({b.png})\n\n**{b.title}.** {b.caption}"
        case Video():
            return f"[{b.title} ({b.kind.upper()})]({b.file})\n\n**{b.title}.** {b.caption}"
    raise TypeError(f"no Markdown for {type(b).__name__}")


def to_markdown(sections: Sequence[Section]) -> str:
    """Headings and blocks, each followed by an empty line."""
    lines = []
    for s in sections:
        blocks = shown(s, MD)
        if blocks:
            lines += ["#" * s.level + " " + s.title, ""]
            for b in blocks:
                lines += [md_block(b), ""]
    return "\n".join(lines)
