"""Every document the package cites (docstrings, dataset attributes, error messages) is a
file of the repository, and every cited section is a heading of it."""

import re

import pytest

from helpers import ROOT

SOURCES = sorted((ROOT / "src" / "fricjam").rglob("*.py"))
CITATION = re.compile(r"\b((?:docs|workflow|config|benchmarks)/[\w./-]+\.md|[A-Z][A-Z_]*\.md|"
                      r"README\.md)(#[\w-]+)?")


def anchors(path):
    """GitHub-style slugs of the Markdown headings of a file."""
    out = set()
    for line in path.read_text().splitlines():
        if line.startswith("#"):
            title = line.lstrip("#").strip().lower()
            out.add(re.sub(r"[^\w\- ]", "", title).replace(" ", "-"))
    return out


def citations():
    found = []
    for source in SOURCES:
        for match in CITATION.finditer(source.read_text()):
            found.append((source.relative_to(ROOT).as_posix(), match.group(1),
                          match.group(2)))
    return found


def resolve(name):
    """A cited file: a path from the repository root, or a bare name such as
    INTERFACES.md at the place the project keeps it."""
    for candidate in (ROOT / name, ROOT / "workflow" / name, ROOT / "docs" / name):
        if candidate.is_file():
            return candidate
    return None


@pytest.mark.parametrize("source, name, anchor", citations())
def test_cited_documents_exist(source, name, anchor):
    path = resolve(name)
    assert path is not None, f"{source} cites {name}, which the repository does not hold"
    if anchor:
        assert anchor[1:] in anchors(path), f"{source} cites {name}{anchor}: no such heading"


def test_the_checker_finds_citations():
    names = {name for _, name, _ in citations()}
    assert "docs/model.md" in names
