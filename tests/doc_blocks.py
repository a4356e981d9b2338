"""The documentation's pages and the code blocks tests run as written, wherever a page holds them.

A block is marked by an HTML comment on the line before its fence, ``<!-- marker -->``; a marker
names one block in all of README.md and docs/*.md, so a block can move between pages without
its tests changing.
"""

import re
from pathlib import Path

REPO = Path(__file__).parent.parent
PAGES = (REPO / "README.md", *sorted((REPO / "docs").glob("*.md")))


def marked_block(marker: str) -> str:
    """The text of the fenced code block that follows ``<!-- marker -->`` on one of the pages."""
    pattern = re.compile(rf"<!-- {re.escape(marker)} -->\s*```[\w-]*\n(.*?)```", re.S)
    found = [(page, match.group(1)) for page in PAGES for match in pattern.finditer(page.read_text(encoding="utf-8"))]
    places = ", ".join(str(page.relative_to(REPO)) for page, _ in found)
    assert len(found) == 1, f"<!-- {marker} --> marks {len(found)} code blocks ({places or 'none'}); one expected"
    return found[0][1]
