"""docs/trace-format.md lists exactly the columns the runner records."""

import re
from pathlib import Path

from skillspec.episode.runner import TRACE_COLUMNS

DOC = Path(__file__).resolve().parents[2] / "docs" / "trace-format.md"


def test_documented_columns_match_the_recorder():
    rows = re.findall(r"^\| `(\w+)` \| (\d+) \| (\w+) \| ([^|]+) \|", DOC.read_text(), re.M)
    documented = {name: (int(width), dtype, unit.strip()) for name, width, dtype, unit in rows}
    recorded = {c.name: (c.width, c.dtype, c.unit or "-") for c in TRACE_COLUMNS}
    assert documented == recorded
