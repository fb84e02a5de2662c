"""mkdocs hook: every equation or section number of the hopping-robot source document
("eq. (56)", "eqs. (7)-(8)", "sec. 7") links to its entry on the references page.

The numbers in these docs (and in the docstrings the API reference renders) are those of
the hopping-robot development document; the HZD document's sections are named in words.
The link is added to the rendered page (text outside code, links and headings), so the
dated reports keep their words exactly as they were written.
"""

from __future__ import annotations

import posixpath
import re

#: "eq. (56)", "eqs. (7)", "eq. 75", "sec. 7", "secs. 10-11", "sec. 8-9"
NUMBER = re.compile(r"\b(?:eqs?\.\s*\(\d+\)|eqs?\.\s*\d+|secs?\.\s*\d+)")
#: where the references page keeps the hopping-robot document
TARGET = "references/#hopping-document"
#: inside these elements nothing is linked (code, existing links, headings, the TOC)
SKIP = {"code", "pre", "a", "h1", "h2", "h3", "h4", "h5", "h6", "script", "style"}
_TAG = re.compile(r"<(/?)([a-zA-Z0-9]+)[^>]*?(/?)>")


def link_numbers(html: str, href: str) -> str:
    """``html`` with every equation or section number outside ``SKIP`` elements wrapped in
    a link to ``href``."""
    out, depth, pos = [], 0, 0
    for match in _TAG.finditer(html):
        text = html[pos:match.start()]
        out.append(text if depth else NUMBER.sub(
            lambda m: f'<a class="ref-eq" href="{href}">{m.group(0)}</a>', text))
        out.append(match.group(0))
        closing, name, selfclosing = match.group(1), match.group(2).lower(), match.group(3)
        if name in SKIP and not selfclosing:
            depth += -1 if closing else 1
            depth = max(depth, 0)
        pos = match.end()
    tail = html[pos:]
    out.append(tail if depth else NUMBER.sub(
        lambda m: f'<a class="ref-eq" href="{href}">{m.group(0)}</a>', tail))
    return "".join(out)


def on_page_content(html, page, config, files):  # noqa: ARG001 (mkdocs hook signature)
    if page.file.src_uri == "references.md":
        return html
    # directory URLs: a page at "guides/baselines/" is a folder two levels down
    folder = page.url.rstrip("/") if page.url.endswith("/") else posixpath.dirname(page.url)
    page_dir, anchor = TARGET.split("#")
    href = posixpath.relpath(page_dir.rstrip("/"), folder or ".")
    return link_numbers(html, f"{href}/#{anchor}")
