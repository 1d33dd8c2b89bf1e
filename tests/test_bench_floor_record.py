"""benchmarks/bench_floor.py's record: the table a ``--json`` record prints (``--from-json``), by hand."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import bench_floor  # noqa: E402


def test_a_record_prints_its_table_ratio_parts_and_provenance():
    settings = {"algo": "IDDQN", "timesteps": 30000, "seed": 11, "commit": "abc", "cpu": "AMD EPYC"}
    settings.update(platform={"simd": "X86_V3"}, load_average_start=0.1, load_average_end=1.04)
    row = {"task": "patrol", "end_to_end": 16.5, "env": 7.0, "gradient": 4.7, "act": 0.2}
    row.update(compiled_speedup={"gradient": 1.111, "act": 0.61}, profile_shares={"raw env": 0.414})
    lines = bench_floor.table({"settings": settings, "rows": [row]}).split("\n")
    assert lines[2] == "| patrol | 16.5 | 11.9 | 7.0 | 4.7 | 0.2 | 1.39 |"  # 16.5 / (7.0 + 4.7 + 0.2)
    assert "patrol, eager / torch.compile CPU time: gradient 1.11x, act 0.61x" in lines
    assert "patrol, shares of a profiled run: raw env 41%" in lines
    assert lines[-1].endswith("AMD EPYC, numpy SIMD X86_V3, load average 0.1 -> 1.0; commit abc.")
