"""Property test: arbitrary text or bytes never escape as anything but located SpecErrors."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skillspec.compiler import load_skill
from skillspec.io.errors import SpecErrors
from skillspec.io.yaml_reader import parse_yaml

ROOT = Path(__file__).resolve().parents[2]
BT = (ROOT / "skills" / "insertion_bt.yaml").read_text()
YAMLISH = st.text(alphabet=st.sampled_from(list("ab:-[]{}&*!?|>'\"#%@`,\n  \t0.$")), max_size=200)


@settings(max_examples=300, deadline=None)
@given(YAMLISH)
def test_parse_yaml_only_raises_spec_errors(text: str) -> None:
    try:
        data, locs = parse_yaml(text, "f.yaml")
    except SpecErrors as exc:
        assert exc.errors and all(e.file == "f.yaml" and e.line >= 1 for e in exc.errors)
    else:
        assert isinstance(data, dict)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.integers(min_value=0, max_value=len(BT) - 1), st.text(max_size=8))
def test_mutated_skill_files_fail_cleanly(tmp_path: Path, pos: int, junk: str) -> None:
    path = tmp_path / "insertion_bt.yaml"
    path.write_text(BT[:pos] + junk + BT[pos + len(junk):], encoding="utf-8")
    (tmp_path / "insertion_common.yaml").write_text((ROOT / "skills" / "insertion_common.yaml").read_text())
    try:
        load_skill(path)
    except SpecErrors as exc:
        assert all(e.line >= 0 for e in exc.errors)
