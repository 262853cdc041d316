"""The little inline markup report text may use: ``**bold**`` and ```code```.

Text comes from experiment code and may hold anything (``<``, ``&``, file paths, error
messages), so HTML output escapes everything first and only then turns the two markers into
tags; code spans are never searched for bold markers.
"""

from __future__ import annotations

import html
import re

_CODE = re.compile(r"`([^`]+)`")
_BOLD = re.compile(r"\*\*(.+?)\*\*")


def inline_html(text: str) -> str:
    """Escape ``text`` for HTML and render ``**bold**`` and ```code``` spans."""
    parts: list[str] = []
    position = 0
    for match in _CODE.finditer(text):
        parts.append(_bold_html(text[position : match.start()]))
        parts.append(f"<code>{html.escape(match.group(1))}</code>")
        position = match.end()
    parts.append(_bold_html(text[position:]))
    return "".join(parts)


def _bold_html(text: str) -> str:
    return _BOLD.sub(r"<strong>\1</strong>", html.escape(text))


def inline_md(text: str) -> str:
    """Escape raw HTML (``<``, ``>``, ``&``) outside code spans, since markdown renderers pass
    it through; code spans are left alone because they show entities literally."""
    parts: list[str] = []
    position = 0
    for match in _CODE.finditer(text):
        parts.append(_md_escape(text[position : match.start()]))
        parts.append(match.group(0))
        position = match.end()
    parts.append(_md_escape(text[position:]))
    return "".join(parts)


def _md_escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def md_cell(text: str) -> str:
    """Make ``text`` safe inside a markdown table cell: one line, HTML and pipes escaped."""
    return md_line(text).replace("|", r"\|")


def one_line(text: str) -> str:
    """Collapse whitespace and newlines to single spaces."""
    return " ".join(text.split())


def md_line(text: str) -> str:
    """Collapse ``text`` to one line (headings, captions) with raw HTML escaped."""
    return inline_md(one_line(text))
