"""The docs as a reader meets them: pages of a readable length, and every section the code
cites (`docs/<page>.md, "Title"` or `docs/journal/, "Title"`) is a heading that exists."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
MAX_PAGE_LINES = 600
REFERENCE_PAGES = ("method.md",)
"""The method reference, the one page allowed to be longer."""
MAX_README_ROW = 200

CITATION = re.compile(r'(docs/(?:[\w/.-]+\.md|journal/))[,;]?(?:\s|#)+"([^"]+)"')


def _headings(page: Path) -> list[str]:
    return [
        re.sub(r"[`*]", "", h).strip() for h in re.findall(r"^#+ (.*)$", page.read_text(), re.M)
    ]


def _citations() -> list[tuple[str, str, str]]:
    """(citing file, cited page or docs/journal/, title) of every section citation."""
    sources = [*(REPO / "pegrl").rglob("*.py"), *(REPO / "tests").glob("*.py"),
               *(REPO / "recipes").rglob("*.yaml")]  # fmt: skip
    out = []
    for path in sources:
        for page, title in CITATION.findall(path.read_text()):
            title = re.sub(r"\s*\n\s*#?\s*", " ", title)
            out.append((str(path.relative_to(REPO)), page, title))
    return out


def test_the_code_cites_sections_that_exist() -> None:
    journal = [h for page in (DOCS / "journal").glob("*.md") for h in _headings(page)]
    cited = _citations()
    assert len(cited) > 20  # the pattern still finds the citations
    missing = []
    for source, page, title in cited:
        if source == "tests/test_docs.py":
            continue
        headings = journal if page == "docs/journal/" else _headings(REPO / page)
        if not any(title in h for h in headings):
            missing.append(f"{source}: {page}, {title!r}")
    assert not missing, "citations of sections that do not exist:\n" + "\n".join(missing)


def test_pages_describe_rather_than_narrate() -> None:
    pages = [*DOCS.glob("*.md"), *(DOCS / "journal").glob("*.md"), REPO / "README.md"]
    long = {
        str(p.relative_to(REPO)): n
        for p in pages
        if p.name not in REFERENCE_PAGES and (n := len(p.read_text().splitlines())) > MAX_PAGE_LINES
    }
    assert not long, f"pages over {MAX_PAGE_LINES} lines: {long}"


def test_readme_table_rows_are_one_line_each() -> None:
    rows = [line for line in (REPO / "README.md").read_text().splitlines() if line.startswith("|")]
    assert rows
    wide = [row[:60] for row in rows if len(row) > MAX_README_ROW]
    assert not wide, f"README rows over {MAX_README_ROW} characters: {wide}"
