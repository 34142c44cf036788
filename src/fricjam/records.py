"""Blocks of the documents copied from the recorded runs of ``benchmarks/results``.

A block between ``<!-- record FILE KEY:begin -->`` and ``<!-- record FILE KEY:end -->`` in a
Markdown file holds one section of the record ``benchmarks/results/FILE``: the one whose
``## `` heading (machine, date and commit, as ``benchmarks/_common.record`` writes it) or
the line under it (where a record states its date there, as the peers' do) contains
``KEY``, or the last one for the key ``latest``, under a line naming the file and that
heading. ``fill`` writes every such block of a document from the records;
``tests/test_records.py`` checks that the documents hold what it writes, so a number in
a block is the record's. After recording a run, or to add a block:

    python -m fricjam.records README.md config/README.md docs/performance.md docs/cluster.md

A ``<!-- cluster-cost CONFIG:begin -->`` block holds the size of the study CONFIG and the
CPU-hours its packings cost by the cluster's bound (``fricjam.cluster.cost_text``), then,
where ``benchmarks/grid_cost.py`` has measured every point of CONFIG, the CPU-hours of
its latest such run (``measured_cost``).
"""

import re
import sys
from pathlib import Path

#: Folder of the records, from the repository's root.
RECORDS = Path("benchmarks") / "results"
#: A block's begin marker: the record's file name and the key of its section.
MARKER = re.compile(r"<!-- record (\S+) (.+?):begin -->")
#: A study-cost block's begin marker: the config file, from the repository's root.
COST_MARKER = re.compile(r"<!-- cluster-cost (\S+):begin -->")


def sections(text: str) -> list[tuple[str, str]]:
    """``(heading, body)`` of every ``## `` section of a record, in order; the heading
    without its ``## ``, the body stripped."""
    parts = re.split(r"^## (.*)$", text, flags=re.MULTILINE)
    return [(heading.strip(), body.strip()) for heading, body in zip(parts[1::2], parts[2::2])]


def section(text: str, key: str) -> tuple[str, str]:
    """The section of a record whose heading or first line contains ``key`` (exactly one),
    or the last one for ``latest``; ``ValueError`` otherwise."""
    found = sections(text)
    if key != "latest":
        found = [s for s in found if key in s[0] or key in s[1].split("\n", 1)[0]]
    if not found or (key != "latest" and len(found) > 1):
        raise ValueError(f"{len(found)} sections with {key!r} in their heading, not one")
    return found[-1]


def block_text(root, record: str, key: str) -> str:
    """What the block ``record key`` holds: the naming line and the section's body."""
    path = RECORDS / record
    heading, body = section((Path(root) / path).read_text(), key)
    return f"From `{path.as_posix()}`, {heading}:\n\n{body}"


#: The record of ``benchmarks/grid_cost.py``, and its line of a grid's CPU-hours.
GRID_COST = "grid_cost.md"
GRID_COST_LINE = "CPU-hours of the grid's quenches: "


def measured_cost(config: str, root=".") -> str:
    """A sentence on the CPU-hours of the study ``config`` as ``benchmarks/grid_cost.py``
    measured them at every point of it in its latest such run (a section whose first line
    names ``config`` alone, not some of its sizes), or "" when no run did."""
    path = Path(root) / RECORDS / GRID_COST
    if not path.is_file():
        return ""
    whole = [(heading, body) for heading, body in sections(path.read_text())
             if body.startswith(f"`{config}`:")]
    if not whole:
        return ""
    heading, body = whole[-1]
    line = next(line for line in body.splitlines() if line.startswith(GRID_COST_LINE))
    # "H +- E measured (MODEL H, ...), P packings; by the cluster's bound B."
    hours, shares = line[len(GRID_COST_LINE):].split(" measured (", 1)
    date, commit = heading.split(",", 1)[0], re.search(r"commit (\w+)", heading).group(1)
    return (f" Measured at every point: {hours} CPU-hours ({shares.split(')', 1)[0]}; "
            f"`{(RECORDS / GRID_COST).as_posix()}`, {date}, commit {commit}).")


def fill(path, root=".") -> None:
    """Write every record block of the Markdown file ``path`` (``io.replace_block``), and
    every ``cluster-cost CONFIG`` block with the size and cost of that study
    (``cluster.cost_text``, ``measured_cost``)."""
    from .cluster import cost_text
    from .io import replace_block

    text = Path(path).read_text()
    for record, key in MARKER.findall(text):
        replace_block(path, f"record {record} {key}", block_text(root, record, key))
    for config in COST_MARKER.findall(text):
        replace_block(path, f"cluster-cost {config}",
                      cost_text(config, root) + measured_cost(config, root))


def main(argv=None) -> int:
    for path in (argv if argv is not None else sys.argv[1:]):
        fill(path)
        print(f"filled the record blocks of {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
