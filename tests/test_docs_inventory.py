"""Every number on an enforced docs page is checked against the code, or says why it need not be.

Issue 21, item 5: a number in ``docs/`` that the code produces comes from a generated table or
is checked by a test against a fresh run. This module makes that a test, page by page. For each
page of :data:`ENFORCED` every number token of the page (prose, tables, inline code, and the
fenced blocks that are *not* executed) must lie inside

(a) a substring **claimed** by a check:

    * a ``Figure`` (``tests/test_docs_numbers.py``) claims its number in braces, where its text
      stands on the page (every occurrence), nothing else of its text;
    * a ``NoStep`` claims its ``s = ...``;
    * a module's ``CLAIMS: list[tuple[str, str]]`` of (page, exact substring) claims the whole
      substring: its module's tests check every number in it against a fresh run (a table, a
      row, a line);

  collected from every module of :data:`CHECK_MODULES` that exists (``importlib``: the modules
  of other branches are optional, so that they merge in any order); or

(b) an entry of the page's **inventory** ``tests/data/docs_inventory/<page, '/' -> '__'>.toml``
    of numbers the code does not produce::

        [[uncomputed]]
        text = "exact substring"          # or: section = "## exact heading line"
        why = "literature"                # | input | timing | history | identifier | illustration
        note = "where it comes from"

    A ``section`` covers its heading's section (up to the next heading of its level or higher).

Substrings are matched on the page as ``test_docs_numbers.page_text`` reads it (``*`` removed,
whitespace collapsed). An inventory entry or a claim that is no longer on the page, or an
inventory entry that covers no number, fails (stale).

What is not scanned:

* fenced code blocks with ``exec="on"``: markdown-exec runs them at every docs build, so their
  output is fresh by construction (their source's literals are the inputs of code that runs);
* mkdocstrings directives (``::: module`` and their indented ``options:``): the API reference is
  generated from the docstrings;
* obvious identifiers (:func:`identifier_spans`, tested below): digits glued after a letter or
  an underscore (``C4``, ``s_c1``, ``DSP_2``; but ``x2.65`` is a number), figure, equation,
  table, appendix, issue and reference numbers (``Fig. 8``, ``Figs. 8-11``, ``Eq. (14)``,
  ``Table 4.1``, ``issues 17 and 18``, ``ref. [1]``), a year after an author's name (``Winter
  2009``, ``Anderson et al. (2007)``), ISO dates and commit hashes.

Fenced blocks that are not executed (``text``, ``bash``, plain ``python``) are scanned like
prose: they hold pasted output (a benchmark's, a CLI's) and commands whose arguments are inputs,
so each of their numbers is claimed or inventoried like any other.

Pages not yet enforced are listed in :data:`NOT_YET`, so that what is missing is visible; a
docs page in neither list fails.

No solve runs here: the module reads the pages and imports the check modules (their module-level
lists). 54 s on this shared 2-core machine at load average 10 (2026-12-24), most of it the
imports.
"""

from __future__ import annotations

import functools
import importlib
import importlib.util
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
import tomllib

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
INVENTORY = ROOT / "tests" / "data" / "docs_inventory"

#: Pages whose every number is claimed or inventoried (paths from the repository root).
ENFORCED = [
    "docs/status.md",
    "docs/dynamic-consistency.md",
    "docs/tutorials/population.md",
    "docs/tutorials/prosthesis.md",
    "docs/reproduction.md",
    "docs/tutorials/which-muscle.md",
    "docs/tutorials/ablation.md",
    "docs/tutorials/own-pattern.md",
    "docs/quickstart.md",
    "docs/replay.md",
    "README.md",
    "docs/cli.md",
    "docs/glossary.md",
    "docs/index.md",
    "docs/architecture.md",
    "docs/benchmarks.md",
    "docs/groups.md",
    "docs/validation.md",
    "docs/theory.md",
    "docs/step-path.md",
    "docs/model-sensitivity.md",
    "docs/grid-convergence.md",
    *[
        f"docs/api/{name}.md"
        for name in (
            "config",
            "constraints",
            "errors",
            "export",
            "index",
            "internals",
            "path",
            "plots",
            "solve",
            "studies",
            "subject",
        )
    ],  # fmt: skip
]

#: Pages not yet enforced (each needs its inventory and its claims before it moves to ENFORCED);
#: empty since every page of docs/ and the README is enforced.
NOT_YET: list[str] = []

#: The modules whose checks claim numbers; those that do not exist (yet) are skipped.
CHECK_MODULES = [
    "test_docs_numbers",
    "test_docs_reproduction",
    "test_validation_page",
    "test_docs_pages_a",
    "test_docs_pages_b",
    "test_docs_pages_c",
    "test_warm_check",
]

WHY = frozenset({"literature", "input", "timing", "history", "identifier", "illustration"})

#: A number token: digits, an optional decimal part and exponent, superscript digits.
NUMBER = re.compile(r"(?<![\d.])\d+(?:\.\d+)?(?:e[-+−]?\d+)?[⁰¹²³⁴⁵⁶⁷⁸⁹⁻]*")

FENCE = re.compile(
    r"^(?P<indent>[ \t>]*)(?P<fence>`{3,}|~{3,})[ \t]*(?P<info>[^\n`]*)\n"
    r"(?P<body>.*?)^(?P=indent)(?P=fence)[ \t]*$",
    re.M | re.S,
)
DIRECTIVE = re.compile(r"^:::[^\n]*\n(?:[ \t]+[^\n]*\n|[ \t]*\n)*", re.M)
HEADING = re.compile(r"^(#{1,6}) [^\n]*$", re.M)

# ------------------------------------------------------------------------------------------------
# identifiers

_SINGULAR = r"(?:Fig\.|Figure|Eq\.|Equation|Table|Section|Appendix|issue|Issue|ref\.|commit)"
_PLURAL = r"(?:Figs\.|Figures|Eqs\.|Equations|Tables|Sections|issues|Issues|refs\.)"
_REF = r"[(\[]?\d+(?:\.\d+)?[a-z]?[)\]]?"
_IDENTIFIER_PATTERNS = [
    # digits glued after a letter or an underscore (C4, s_c1, DSP_2, py310), but not a
    # multiplier "x2.65" (an x alone before the number)
    re.compile(r"(?:(?<=[A-Za-z_])(?<!\bx)(?<!\b×))\d+(?:\.\d+)?"),
    re.compile(rf"\b{_SINGULAR}\s*{_REF}"),
    re.compile(rf"\b{_PLURAL}\s*{_REF}(?:\s*(?:[–-]|and|to)\s*{_REF})*"),
    # a year after an author's name: "Winter 2009", "Anderson et al. (2007)", "Winter's (1991)"
    re.compile(r"\b[A-Z][a-z]{2,}(?: et al\.)?(?:'s|’s)?,? \(?(?:19|20)\d\d[a-z]?\b\)?"),
    re.compile(r"\b(?:19|20)\d\d-\d\d-\d\d\b"),  # ISO dates
    # Anderson's age groups by name: 18-25, 55-65, >65 ("over 65")
    # (not followed by a unit: "55-65 %" is a range of numbers)
    re.compile(
        r"(?:(?<![\d.-])(?:18-25|55-65)(?![\d.-])|>\s?65\b|\bover 65\b)"
        r"(?!\s*(?:%|°|km|kg|cm|mm|deg|rad|m\b|s\b|N\b|W\b))"
    ),
    # commit hashes: 7-40 hex digits with a digit and a letter
    re.compile(r"\b(?=[0-9a-f]*\d)(?=[0-9a-f]*[a-f])[0-9a-f]{7,40}\b"),
]


def identifier_spans(text: str) -> list[tuple[int, int]]:
    """The spans of ``text`` that are identifiers, not quantities (see the module's docstring)."""
    return [m.span() for p in _IDENTIFIER_PATTERNS for m in p.finditer(text)]


def _inside(span, spans) -> bool:
    a, b = span
    return any(x <= a and b <= y for x, y in spans)


def number_tokens(text: str) -> list[tuple[int, int]]:
    """The spans of the number tokens of ``text`` that are not identifiers."""
    ids = identifier_spans(text)
    return [m.span() for m in NUMBER.finditer(text) if not _inside(m.span(), ids)]


def tokens_of(text: str) -> list[str]:
    return [text[a:b] for a, b in number_tokens(text)]


# ------------------------------------------------------------------------------------------------
# pages


def normalize(text: str) -> str:
    """As ``test_docs_numbers.page_text`` reads a page: ``*`` removed, whitespace collapsed."""
    return " ".join(text.replace("*", "").split())


@dataclass(frozen=True)
class Page:
    name: str
    raw: str  # the file, with executed blocks and directives blanked (same length)
    text: str  # raw, normalized
    origin: tuple  # text's index -> raw's index
    full: str  # the whole file, normalized (as test_docs_numbers.page_text)

    def find_all(self, sub: str, where: str = "text") -> list[tuple[int, int]]:
        hay, sub = getattr(self, where), normalize(sub)
        spans, i = [], hay.find(sub)
        while sub and i >= 0:
            spans.append((i, i + len(sub)))
            i = hay.find(sub, i + 1)
        return spans


def _blank(text: str, a: int, b: int) -> str:
    return text[:a] + "".join(c if c == "\n" else " " for c in text[a:b]) + text[b:]


def _fences(text: str) -> list[tuple[int, int, str]]:
    return [(m.start(), m.end(), m.group("info")) for m in FENCE.finditer(text)]


@functools.cache
def page(name: str) -> Page:
    full = (ROOT / name).read_text(encoding="utf-8")
    raw = full
    for a, b, info in _fences(full):
        if re.search(r'\bexec="(?:on|true|1)"', info):
            raw = _blank(raw, a, b)
    fenced = [(a, b) for a, b, _ in _fences(full)]
    for m in DIRECTIVE.finditer(full):
        if not _inside((m.start(), m.start() + 1), fenced):
            raw = _blank(raw, m.start(), m.end())
    chars, origin, space = [], [], False
    for i, c in enumerate(raw):
        if c == "*":
            continue
        if c.isspace():
            space = bool(chars)
            continue
        if space:
            chars.append(" ")
            origin.append(i)
            space = False
        chars.append(c)
        origin.append(i)
    return Page(name, raw, "".join(chars), tuple(origin), normalize(full))


def section_span(p: Page, heading: str) -> tuple[int, int] | None:
    """The raw span of the section under the heading line ``heading`` (fenced lines are not
    headings), or None if the page has no such heading."""
    fenced = [(a, b) for a, b, _ in _fences(p.raw)]
    heads = [m for m in HEADING.finditer(p.raw) if not _inside(m.span(), fenced)]
    for k, m in enumerate(heads):
        if m.group(0).strip() == heading.strip():
            level = len(m.group(1))
            end = next((h.start() for h in heads[k + 1 :] if len(h.group(1)) <= level), len(p.raw))
            return m.start(), end
    return None


# ------------------------------------------------------------------------------------------------
# claims


@dataclass(frozen=True)
class Claim:
    page: str
    text: str  # the substring located on the page
    number: tuple[int, int] | None  # the claimed part of text (None: all of it)
    source: str


def _figure_claim(obj, source: str) -> Claim:
    marked = " ".join(obj.quoted.replace("{", "\x00").replace("}", "\x01").split())
    a = marked.index("\x00")
    b = marked.index("\x01") - 1
    return Claim(obj.page, obj.text, (a, b), source)


def _no_step_claim(obj, source: str) -> Claim:
    m = re.search(r"s = (\d+(?:\.\d+)?)", obj.text) if obj.s is not None else None
    return Claim(obj.page, obj.text, m.span(1) if m else (0, 0), source)


@functools.cache
def check_modules() -> tuple:
    found = []
    for name in CHECK_MODULES:
        if importlib.util.find_spec(name) is not None:
            found.append(importlib.import_module(name))
    return tuple(found)


@functools.cache
def claims() -> tuple[Claim, ...]:
    numbers = importlib.import_module("test_docs_numbers")
    out = []
    for module in check_modules():
        for attr, value in vars(module).items():
            if attr == "CLAIMS":
                out += [Claim(pg, sub, None, f"{module.__name__}.CLAIMS") for pg, sub in value]
            elif isinstance(value, (list, tuple)):
                for obj in value:
                    where = f"{module.__name__}.{attr}"
                    if isinstance(obj, numbers.Figure):
                        out.append(_figure_claim(obj, where))
                    elif isinstance(obj, numbers.NoStep):
                        out.append(_no_step_claim(obj, where))
    return tuple(out)


def claimed_spans(p: Page) -> list[tuple[int, int]]:
    spans = []
    for c in claims():
        if c.page != p.name:
            continue
        for a, b in p.find_all(c.text):
            spans.append((a, b) if c.number is None else (a + c.number[0], a + c.number[1]))
    return spans


# ------------------------------------------------------------------------------------------------
# inventories


def inventory_path(name: str) -> Path:
    return INVENTORY / (name.replace("/", "__") + ".toml")


@functools.cache
def inventory(name: str) -> tuple[dict, ...]:
    path = inventory_path(name)
    if not path.exists():
        return ()
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    unknown = set(data) - {"uncomputed"}
    assert not unknown, f"{path.name}: unknown tables {sorted(unknown)} (only [[uncomputed]])"
    return tuple(data.get("uncomputed", ()))


def entry_spans(p: Page, entry: dict) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
    """(text spans, raw spans) an inventory entry covers."""
    if "text" in entry:
        return p.find_all(entry["text"]), []
    span = section_span(p, entry["section"])
    return [], [span] if span else []


def uncovered(p: Page) -> list[tuple[int, int]]:
    covered = claimed_spans(p)
    raw_covered = []
    for entry in inventory(p.name):
        text_spans, raw_spans = entry_spans(p, entry)
        covered += text_spans
        raw_covered += raw_spans
    return [s for s in number_tokens(p.text)
            if not _inside(s, covered) and not _inside((p.origin[s[0]], p.origin[s[0]] + 1),
                                                       raw_covered)]  # fmt: skip


def _context(p: Page, span, width=45) -> str:
    a, b = span
    return f"{p.text[max(0, a - width) : a]}[{p.text[a:b]}]{p.text[b : b + width]}"


# ------------------------------------------------------------------------------------------------
# the tests


def _docs_pages() -> list[str]:
    pages = sorted(p.relative_to(ROOT).as_posix() for p in DOCS.rglob("*.md"))
    return [*pages, "README.md"]


def test_every_docs_page_is_enforced_or_listed_as_not_yet():
    listed = ENFORCED + NOT_YET
    assert len(listed) == len(set(listed)), "a page is listed twice"
    missing = sorted(set(_docs_pages()) - set(listed))
    assert not missing, f"docs pages in neither ENFORCED nor NOT_YET: {missing}"
    absent = sorted(set(listed) - set(_docs_pages()))
    assert not absent, f"listed pages that do not exist: {absent}"


@pytest.mark.parametrize("name", ENFORCED)
def test_every_number_is_claimed_or_inventoried(name):
    p = page(name)
    left = uncovered(p)
    assert not left, (
        f"{name}: {len(left)} numbers neither claimed by a check nor in "
        f"{inventory_path(name).relative_to(ROOT)}:\n" + "\n".join(_context(p, s) for s in left)
    )


def _inventoried_pages() -> list[str]:
    names = {
        path.name.removesuffix(".toml").replace("__", "/") for path in INVENTORY.glob("*.toml")
    }
    return sorted(names)


def test_inventories_are_of_listed_pages():
    stray = sorted(set(_inventoried_pages()) - set(ENFORCED + NOT_YET))
    assert not stray, f"inventory files of no listed page: {stray}"


@pytest.mark.parametrize("name", _inventoried_pages())
def test_inventory_entries_are_well_formed_and_current(name):
    p = page(name)
    assert inventory(name), f"{inventory_path(name).name} has no [[uncomputed]] entry"
    for entry in inventory(name):
        where = f"{inventory_path(name).name}: {entry}"
        assert ("text" in entry) != ("section" in entry), f"{where}: give text or section"
        assert set(entry) <= {"text", "section", "why", "note"}, f"{where}: unknown keys"
        assert entry.get("why") in WHY, f"{where}: why must be one of {sorted(WHY)}"
        assert isinstance(entry.get("note"), str) and entry["note"].strip(), f"{where}: no note"
        text_spans, raw_spans = entry_spans(p, entry)
        assert text_spans or raw_spans, f"{where}: no longer on the page (stale)"
        tokens = number_tokens(p.text)
        hits = [s for s in tokens if _inside(s, text_spans)
                or _inside((p.origin[s[0]], p.origin[s[0]] + 1), raw_spans)]  # fmt: skip
        assert hits, f"{where}: covers no number (stale or needless)"


def _claims_param():
    return [pytest.param(c, id=f"{c.source}:{c.page}:{c.text[:40]}") for c in claims()]


@pytest.mark.parametrize("claim", _claims_param())
def test_claim_is_on_its_page(claim):
    """A claimed substring stands on its page (the checks that quote a number assert it too;
    this also covers the CLAIMS of table and row checks)."""
    assert (ROOT / claim.page).exists(), f"{claim.source}: no page {claim.page}"
    p = page(claim.page)
    assert p.find_all(claim.text, "full"), (
        f"{claim.source}: {claim.page} no longer has {claim.text!r} (stale)"
    )
    if claim.number is not None:
        assert NUMBER.fullmatch(claim.text[claim.number[0] : claim.number[1]].lstrip("+-−")) or (
            claim.number == (0, 0)
        ), f"{claim.source}: the claimed part of {claim.text!r} is not a number"


def test_claims_are_collected():
    """The collector finds the Figure lists and the CLAIMS of the check modules."""
    sources = {c.source.rsplit(".", 1)[0] for c in claims()}
    assert {"test_docs_numbers", "test_docs_reproduction"} <= sources
    assert any(c.source.endswith(".CLAIMS") for c in claims())
    fig = next(c for c in claims() if c.source == "test_docs_numbers.FIGURES")
    assert fig.number is not None and NUMBER.fullmatch(fig.text[fig.number[0] : fig.number[1]])


# the rules themselves

IDENTIFIERS = [
    ("Fig. 8 and Figs. 8–11, Figs. 2 and 6", []),
    ("Eq. (14) and Eq. 14, Table 1, Table 4.1, Appendix A", []),
    ("issue 17, issues 17 and 18, issue 20's, ref. [1], refs. [18]", []),
    ("Winter 2009, Anderson et al. (2007), Winter's (1991), de Leva 1996, Kim et al. 2012", []),
    ("Hansen et al.'s (2004) observation", []),
    ("C4, s_c1, DSP_2, f(C5), py310, SSP_FF_2", []),
    ("measured 2026-12-24 against 7f34529 and commit 2692495", []),
    ("male 18-25, female 55-65, women over 65, group >65", []),
]
NUMBERS = [
    ("Fig. 8 shows 6.609 km/h", ["6.609"]),
    ("Fig. 8 and 9 km/h", ["9"]),  # a singular reference takes one number
    ("Table 1, 2.5 km/h", ["2.5"]),
    ("Winter 2009 walks at 1.43 m/s", ["1.43"]),
    ("x2.652 on the plantarflexors, 1.57x faster", ["2.652", "1.57"]),
    ("the DSP 2010 stages", ["2010"]),  # an acronym is not an author
    ("largest relative violation 2e-15, 9.4e-6 apart", ["2e-15", "9.4e-6"]),
    ("k = 10⁵ N·m/rad", ["10⁵"]),
    ("from 18-25.5 km/h, 55-65 % and 55-650", ["18", "25.5", "55", "65", "55", "650"]),
    ("0.3817 s.", ["0.3817"]),
]


@pytest.mark.parametrize(("text", "expected"), IDENTIFIERS + NUMBERS)
def test_identifier_rule(text, expected):
    assert tokens_of(text) == expected


def test_executed_blocks_and_directives_are_not_scanned(tmp_path, monkeypatch):
    doc = tmp_path / "page.md"
    doc.write_text(
        '# A 1.5\n\n```python exec="on" result="text"\nx = 2.5\n```\n\n```text\n3.5\n```\n\n'
        "::: topp_human.solve\n    options:\n      heading_level: 2\n\n## B\n\nwalks at 4.5 km/h\n",
        encoding="utf-8",
    )
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    p = page.__wrapped__("page.md")
    assert tokens_of(p.text) == ["1.5", "3.5", "4.5"]
    span = section_span(p, "## B")
    assert span and "4.5" in p.raw[span[0] : span[1]] and "1.5" not in p.raw[span[0] : span[1]]
    assert section_span(p, "# A 1.5") == (0, len(p.raw))
