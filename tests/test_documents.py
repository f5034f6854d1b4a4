"""The documents that quote figures agree with the results they quote (``benchmarks/check_documents.py``:
tables rebuilt from the stored JSON, every script and result named exists, no result file is stale)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_benchmarks_and_experiments_agree_with_their_results() -> None:
    run = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "check_documents.py")],
        capture_output=True, text=True, cwd=ROOT, check=False,
    )  # fmt: skip
    assert run.returncode == 0, run.stdout + run.stderr


def test_the_check_finds_a_row_that_differs(tmp_path: Path) -> None:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import check_documents
    finally:
        sys.path.pop(0)
    text = (ROOT / "BENCHMARKS.md").read_text()
    row = check_documents.planner_horizons(check_documents.read_result("planner"))[0]
    assert check_documents.table_problems(text) == []
    changed = text.replace(row, row.replace("|", "| 9", 1))
    problems = check_documents.table_problems(changed)
    assert len(problems) == 1 and "planner" in problems[0]
