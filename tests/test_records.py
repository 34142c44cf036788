"""fricjam.records: the record blocks of the documents are their records' sections, as
``python -m fricjam.records`` writes them, and a block whose section is not one is
refused."""

import shutil

import pytest

from fricjam import records
from helpers import ROOT

DOCUMENTS = ["README.md", "config/README.md", "docs/performance.md", "docs/cluster.md"]


@pytest.mark.parametrize("document", DOCUMENTS)
def test_the_document_holds_its_records(tmp_path, document):
    copy = tmp_path / "document.md"
    shutil.copy(ROOT / document, copy)
    records.fill(copy, ROOT)
    assert copy.read_text() == (ROOT / document).read_text(), (
        f"{document} is stale: run python -m fricjam.records {document}")


def test_every_document_has_record_blocks():
    for document in DOCUMENTS:
        text = (ROOT / document).read_text()
        assert records.MARKER.search(text) or records.COST_MARKER.search(text), document


RECORD = """# A benchmark

## 2026-12-01T10:00:00, fricjam 0.1.0, commit aaaaaaa, vm

| N | s |
|---|---|
| 48 | 1.0 |

## 2026-12-02T10:00:00, fricjam 0.1.0, commit bbbbbbb, vm

| N | s |
|---|---|
| 48 | 2.0 |
"""


@pytest.fixture
def root(tmp_path):
    (tmp_path / records.RECORDS).mkdir(parents=True)
    (tmp_path / records.RECORDS / "bench.md").write_text(RECORD)
    return tmp_path


def test_a_block_takes_the_section_its_key_names_or_the_last(root):
    document = root / "doc.md"
    document.write_text("Text.\n\n<!-- record bench.md commit aaaaaaa:begin -->\nold\n"
                        "<!-- record bench.md commit aaaaaaa:end -->\n\n"
                        "<!-- record bench.md latest:begin -->\n"
                        "<!-- record bench.md latest:end -->\nMore text.\n")
    records.fill(document, root)
    text = document.read_text()
    assert text.startswith("Text.\n\n<!-- record bench.md commit aaaaaaa:begin -->\n"
                           "From `benchmarks/results/bench.md`, 2026-12-01T10:00:00, fricjam "
                           "0.1.0, commit aaaaaaa, vm:\n\n| N | s |\n|---|---|\n| 48 | 1.0 |\n"
                           "<!-- record bench.md commit aaaaaaa:end -->")
    assert "| 48 | 2.0 |\n<!-- record bench.md latest:end -->\nMore text.\n" in text
    assert "old" not in text


@pytest.mark.parametrize("key, count", [("commit ccccccc", 0), ("fricjam 0.1.0", 2)])
def test_a_key_naming_no_section_or_several_is_refused(root, key, count):
    document = root / "doc.md"
    document.write_text(f"<!-- record bench.md {key}:begin -->\n<!-- record bench.md {key}:end -->\n")
    with pytest.raises(ValueError, match=f"{count} sections with '{key}'"):
        records.fill(document, root)


def test_a_key_may_name_the_line_under_the_heading(root):
    """The peers' records state their date on the line under a shared heading."""
    (root / records.RECORDS / "peers.md").write_text(
        "## Peer run\n\n2026-12-01T10:00:00, commit aaaaaaa\n\n| a |\n\n"
        "## Peer run\n\n2026-12-02T10:00:00, commit bbbbbbb\n\n| b |\n")
    document = root / "doc.md"
    document.write_text("<!-- record peers.md 2026-12-01T10:00:00:begin -->\n"
                        "<!-- record peers.md 2026-12-01T10:00:00:end -->\n")
    records.fill(document, root)
    assert document.read_text() == (
        "<!-- record peers.md 2026-12-01T10:00:00:begin -->\nFrom `benchmarks/results/"
        "peers.md`, Peer run:\n\n2026-12-01T10:00:00, commit aaaaaaa\n\n| a |\n"
        "<!-- record peers.md 2026-12-01T10:00:00:end -->\n")
