"""The documentation site's sources, checked without building it (the build runs in CI).

* Every page under docs/ is in mkdocs.yml's nav, and every nav entry exists: a page missing from
  the nav is unreachable, and `mkdocs build --strict` only reports it as a warning late.
* Every fenced Python block of the pages compiles. Blocks marked ``exec="on"`` are also run by
  the docs build (markdown-exec); the others (snippets that need a file, a terminal, or too much
  time) are checked here only, so that they do not rot unnoticed.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
MKDOCS_YML = ROOT / "mkdocs.yml"

#: Pages deliberately left out of the nav (paths relative to docs/).
NOT_IN_NAV: frozenset[str] = frozenset()

FENCE = re.compile(
    r"^(?P<indent>[ \t]*)(?P<fence>`{3,}|~{3,})[ \t]*(?P<info>[^\n`]*)\n"
    r"(?P<body>.*?)^(?P=indent)(?P=fence)[ \t]*$",
    re.M | re.S,
)


def _pages() -> list[str]:
    return sorted(p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md"))


def _nav_entries() -> list[str]:
    """The .md files named in mkdocs.yml's nav (its lines up to the next top-level key)."""
    lines = MKDOCS_YML.read_text(encoding="utf-8").splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("nav:"))
    entries = []
    for line in lines[start + 1 :]:
        if line and not line[0].isspace() and not line.startswith("#"):
            break
        match = re.search(r"(?:^\s*-\s*|:\s*)([\w./-]+\.md)\s*$", line)
        if match:
            entries.append(match.group(1))
    return entries


def _python_blocks() -> list:
    blocks = []
    for page in _pages():
        text = (DOCS / page).read_text(encoding="utf-8")
        for match in FENCE.finditer(text):
            info = match.group("info").strip()
            language = info.split()[0].lstrip("{.").lower() if info else ""
            if language in ("python", "py", "pycon"):
                line = text.count("\n", 0, match.start()) + 2
                body = re.sub(rf"^{match.group('indent')}", "", match.group("body"), flags=re.M)
                blocks.append(pytest.param(page, line, info, body, id=f"{page}:{line}"))
    return blocks


def test_nav_is_parsed():
    entries = _nav_entries()
    assert "index.md" in entries
    assert "quickstart.md" in entries
    assert len(entries) == len(set(entries)), "a page appears twice in the nav"


def test_every_page_is_in_the_nav():
    missing = sorted(set(_pages()) - set(_nav_entries()) - NOT_IN_NAV)
    assert not missing, f"pages not in mkdocs.yml's nav (add them, or to NOT_IN_NAV): {missing}"


def test_every_nav_entry_exists():
    absent = sorted(set(_nav_entries()) - set(_pages()))
    assert not absent, f"mkdocs.yml's nav names pages that do not exist: {absent}"


def test_python_blocks_are_found():
    blocks = _python_blocks()
    assert len(blocks) >= 5
    assert any('exec="on"' in b.values[2] for b in blocks)


@pytest.mark.parametrize(("page", "line", "info", "body"), _python_blocks())
def test_python_block_compiles(page, line, info, body):
    if info.split()[0] == "pycon":
        body = "\n".join(ln[4:] for ln in body.splitlines() if ln.startswith((">>> ", "... ")))
    compile(body, f"docs/{page}, block at line {line}", "exec")
