"""The documentation's pages and the code blocks tests run as written, wherever a page holds them.

A block is marked by an HTML comment on the line before its fence, ``<!-- marker -->``. A marker
names one block in all of README.md and docs/*.md, so a block can move between pages without its
tests changing; a page that repeats a block (the README showing what a docs page explains) marks
its copy with the same marker, and the copies must be identical.
"""

import re
from pathlib import Path

REPO = Path(__file__).parent.parent
PAGES = (REPO / "README.md", *sorted((REPO / "docs").glob("*.md")))


def marked_block(marker: str) -> str:
    """The text of the fenced code block that follows ``<!-- marker -->`` on the pages (one, or identical copies)."""
    pattern = re.compile(rf"<!-- {re.escape(marker)} -->\s*```[\w-]*\n(.*?)```", re.S)
    found = [(page, match.group(1)) for page in PAGES for match in pattern.finditer(page.read_text(encoding="utf-8"))]
    places = ", ".join(str(page.relative_to(REPO)) for page, _ in found)
    assert found, f"no page has a code block marked <!-- {marker} -->"
    assert len({text for _, text in found}) == 1, f"the blocks marked <!-- {marker} --> differ ({places})"
    return found[0][1]
