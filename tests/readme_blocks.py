"""The README's shell blocks, in order (issue 29 item 1), for .ci/run and tests/test_readme.py.

A block is a fenced ```bash block; one preceded by ``<!-- needs: cluster -->`` or
``<!-- needs: container -->`` (alone on the line before it) needs what it names and is
left out of the run.  Run as a script, it writes the blocks to run into one file, in
order, each with a line saying which it is::

    python3 tests/readme_blocks.py README.md OUT.sh

so that .ci/run runs them all in one shell in a fresh clone, as a reader following the
README would; ``--after-quick-start`` leaves out the Quick start's two blocks (.ci/run
runs those itself, literally, first).  No import of the package: .ci/run calls it
before anything is installed.
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass

#: what a block may need, and so be left out of the run
NEEDS = ("cluster", "container")
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)
MARK = re.compile(r"<!-- needs: (\w+) -->\s*$")


@dataclass(frozen=True)
class Block:
    """One fenced bash block: its text, its line in the README, what it needs (or None)."""

    text: str
    line: int
    needs: str | None


def blocks(readme: str) -> list[Block]:
    """Every ```bash block of ``readme``, in order."""
    out = []
    for m in FENCE.finditer(readme):
        if m.group(1) != "bash":
            continue
        before = readme[:m.start()].rstrip("\n").rsplit("\n", 1)[-1]
        mark = MARK.search(before)
        if mark and mark.group(1) not in NEEDS:
            raise ValueError(f"README line {readme.count(chr(10), 0, m.start()) + 1}: unknown need {mark.group(1)!r}")
        out.append(Block(m.group(2), readme.count("\n", 0, m.start()) + 1, mark.group(1) if mark else None))
    return out


def quick_start(readme: str) -> list[Block]:
    """The first two bash blocks under "## Quick start" (what .ci/run runs first)."""
    section = re.search(r"^## Quick start\n(.*?)(?=^## |\Z)", readme, re.S | re.M)
    start = readme.count("\n", 0, section.start()) if section else -1
    end = start + section.group(0).count("\n") if section else -1
    return [b for b in blocks(readme) if start < b.line <= end][:2]


def to_run(readme: str, after_quick_start: bool = False) -> list[Block]:
    """The blocks that need nothing, in order (without the Quick start's two, if asked)."""
    skip = {b.line for b in quick_start(readme)} if after_quick_start else set()
    return [b for b in blocks(readme) if b.needs is None and b.line not in skip]


def script(readme: str, after_quick_start: bool = False) -> str:
    """The blocks to run, in order, as one bash script."""
    parts = ["set -eo pipefail"]
    for b in to_run(readme, after_quick_start):
        if b.needs is None:
            parts.append(f"echo 'readme: the block at line {b.line}' >&2")
            parts.append(b.text.rstrip("\n"))
    return "\n".join(parts) + "\n"


if __name__ == "__main__":
    text = open(sys.argv[1], encoding="utf-8").read()
    after = "--after-quick-start" in sys.argv[3:]
    with open(sys.argv[2], "w", encoding="utf-8") as f:
        f.write(script(text, after))
    run = to_run(text, after)
    left = [b for b in blocks(text) if b.needs is not None]
    print(f"{len(run)} blocks to run, {len(left)} left out (they need a cluster or a container)")
