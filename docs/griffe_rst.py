"""Griffe extension for the docs build: the reStructuredText bits of the docstrings as Markdown.

The package's numpydoc docstrings use a little reStructuredText, which mkdocstrings (Markdown)
would show literally. This extension (``extensions:`` in mkdocs.yml) rewrites, in the docs
build only:

* Sphinx cross-reference roles (``:class:`Strength```, ``:func:`~topp_human.solve```) into
  *optional* autorefs links: the name is resolved in the scope of the documented object (as
  Sphinx does) and linked if that object is rendered somewhere on the site; otherwise it stays
  plain code, without a build warning. A leading ``~`` shows only the last component;
* simple tables (``=====  =====`` borders) into fenced text blocks, so that their columns stay
  aligned;
* a paragraph's closing ``::`` (which introduces a literal block) into ``:``.
"""

from __future__ import annotations

import html
import re

import griffe

BORDER = re.compile(r"^\s*=+(?:[ \t]+=+)+\s*$")
INLINE_LITERAL = re.compile(r"``([^`]+)``")
LITERAL_INTRO = re.compile(r"(\S)::[ \t]*$", re.M)
ROLE = re.compile(r":(?:py:)?(?:class|func|meth|mod|data|attr|exc|obj|const):`(~?)([\w.]+)(\(\))?`")


def _resolve(obj, target: str) -> str:
    """Full path of ``target`` seen from ``obj`` (dotted, relative or absolute), or ``target``."""
    if target.startswith("topp_human"):
        return target
    head, _, rest = target.partition(".")
    try:
        path = obj.resolve(head)  # the object's members, then its parents' scopes
    except griffe.NameResolutionError:
        return target
    return f"{path}.{rest}" if rest else path


def _canonical(pkg, path: str) -> str:
    try:
        found = pkg.modules_collection[path]
        return found.canonical_path
    except (KeyError, griffe.AliasResolutionError, griffe.CyclicAliasError):
        return path


def _rewrite(pkg, obj) -> None:
    docstring = obj.docstring
    if docstring is None:
        return

    def link(match: re.Match) -> str:
        short, target, call = match.group(1), match.group(2), match.group(3) or ""
        title = target.rsplit(".", 1)[-1] if short else target
        identifier = _canonical(pkg, _resolve(obj, target))
        return (
            f'<autoref identifier="{html.escape(identifier)}" optional>'
            f"<code>{html.escape(title + call)}</code></autoref>"
        )

    text = ROLE.sub(link, docstring.value) if ":" in docstring.value else docstring.value
    docstring.value = LITERAL_INTRO.sub(r"\1:", _fence_tables(text))


def _fence_tables(text: str) -> str:
    """Wrap each simple table (top border, header border, bottom border) in a text fence."""
    lines = text.splitlines()
    out, i = [], 0
    while i < len(lines):
        if BORDER.match(lines[i]):
            borders = [j for j in range(i, len(lines)) if BORDER.match(lines[j])]
            if len(borders) >= 3:
                end = borders[2]
                indent = lines[i][: len(lines[i]) - len(lines[i].lstrip())]
                # ``literal`` -> literal plus 4 spaces: the columns stay aligned
                table = [INLINE_LITERAL.sub(r"\1    ", line) for line in lines[i : end + 1]]
                out += [f"{indent}```text", *table, f"{indent}```"]
                i = end + 1
                continue
        out.append(lines[i])
        i += 1
    return "\n".join(out)


def _walk(pkg, obj, seen: set[int]) -> None:
    if obj.is_alias or id(obj) in seen:
        return
    seen.add(id(obj))
    _rewrite(pkg, obj)
    for member in obj.members.values():
        _walk(pkg, member, seen)


class RestructuredText(griffe.Extension):
    """Rewrite the reStructuredText bits of every docstring of the loaded package."""

    def on_package(self, *, pkg: griffe.Module, **kwargs) -> None:  # noqa: D102
        _walk(pkg, pkg, set())
