"""The report's document model: sections of blocks (paragraphs, bullets, tables,
figures), plain data that ``report.render`` draws as HTML and as Markdown."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

HTML, MD = "html", "md"  # values of a block's ``only``


@dataclass(frozen=True)
class Code:
    """Inline literal text (a path, a version)."""

    text: str


@dataclass(frozen=True)
class Em:
    """Inline emphasis (a title of a paper)."""

    text: str


Inline = str | Code | Em


@dataclass(frozen=True)
class Para:
    text: Sequence[Inline]
    only: str = ""  # HTML or MD: the block is left out of the other rendering


@dataclass(frozen=True)
class Bullets:
    items: Sequence[Sequence[Inline]]
    kind: str = ""  # "warn" for warnings
    only: str = ""


@dataclass(frozen=True)
class Table:
    head: Sequence[str]
    rows: Sequence[Sequence[str]]
    only: str = ""
    kind: str = ""  # "text": cells of words, set flush left on the page (numbers: right)


@dataclass(frozen=True)
class Pre:
    """Preformatted text, kept as it is (a config file)."""

    text: str
    only: str = ""


@dataclass(frozen=True)
class Note:
    """A remark set apart from the text (a figure that was skipped)."""

    text: str
    only: str = ""


@dataclass(frozen=True)
class Image:
    """A figure: its PNG shown, its PDF linked, file names relative to the report."""

    name: str
    title: str
    caption: str
    png: str
    pdf: str
    only: str = ""


@dataclass(frozen=True)
class Video:
    """An animation, file name relative to the report: on the page a GIF is shown as
    an image and an MP4 as a video; the Markdown links to it."""

    name: str
    title: str
    caption: str
    file: str
    kind: str  # "gif" or "mp4"
    only: str = ""


Block = Para | Bullets | Table | Pre | Note | Image | Video


@dataclass(frozen=True)
class Section:
    title: str
    blocks: Sequence[Block]
    level: int = 2  # 1 for the document's title


def shown(section: Section, fmt: str) -> list[Block]:
    """The blocks of a section that appear in format ``fmt`` (HTML or MD)."""
    return [b for b in section.blocks if b.only in ("", fmt)]
