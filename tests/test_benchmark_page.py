"""``benchmarks/solve.py`` writes docs/benchmarks.md afresh: the records of earlier before/after
runs (its history sections) survive the rewrite, and a BASE that is not a checkout is refused."""

from __future__ import annotations

import importlib.util
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "benchmarks" / "solve.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_solve", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


FRESH = "# Benchmarks\n\nintro\n\nCase: x\n\n## The two velocity fixed points\n\nfp table\n"


def test_a_rewrite_keeps_every_history_section_of_the_page(bench):
    old = (ROOT / "docs" / "benchmarks.md").read_text(encoding="utf-8")
    history = [line for line in old.splitlines() if line.startswith(bench.HISTORY_HEADINGS)]
    assert len(history) >= 5  # the page has its records (the check is not vacuous)
    out = bench._with_history(FRESH, old)
    headings = [line for line in out.splitlines() if line.startswith("## ")]
    # the records in their order, then the fresh sections; nothing of the fresh page lost
    assert headings == [*history, "## The two velocity fixed points"]
    assert out.startswith("# Benchmarks\n\nintro\n\nCase: x\n\n")
    assert out.endswith("## The two velocity fixed points\n\nfp table\n")
    # each record whole: its body too (the text up to the next heading of the old page)
    for block in old.split("\n## ")[1:]:
        if ("## " + block).startswith(bench.HISTORY_HEADINGS):
            assert block.rstrip("\n") in out


def test_every_section_of_the_page_is_a_record_or_one_the_script_writes(bench):
    """A section that is neither a history record nor one of the script's own would be lost by
    the next rewrite (two records of 2026-12-24 were, until their headings were listed)."""
    old = (ROOT / "docs" / "benchmarks.md").read_text(encoding="utf-8")
    script = SCRIPT.read_text(encoding="utf-8").splitlines()
    headings = [line for line in old.splitlines() if line.startswith("## ")]
    lost = [h for h in headings if not h.startswith(bench.HISTORY_HEADINGS) and h not in script]
    assert not lost, f"sections a rewrite by benchmarks/solve.py would drop: {lost}"


def test_a_page_without_history_is_written_as_it_is(bench):
    assert bench._with_history(FRESH, "") == FRESH
    assert bench._with_history(FRESH, "# Benchmarks\n\n## The groups\n\nold\n") == FRESH


@pytest.mark.parametrize("args", [["compare", "main"], ["no-such-folder"]])
def test_a_base_that_is_not_a_checkout_is_refused_with_what_to_pass(args):
    run = subprocess.run(
        [sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=120
    )
    assert run.returncode != 0
    assert "is not a checkout of topp_human" in run.stderr
    assert "git worktree add" in run.stderr
