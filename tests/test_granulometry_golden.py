"""The granulometry statistics of one small reference run against the stored values."""
import pytest

from comparison import engines
from comparison.granulometry import golden


@pytest.mark.skipif(engines.get("reference").unavailable() is not None,
                    reason="dem2d not built")
def test_statistics_match_the_stored_case(tmp_path):
    assert golden.FILE.is_file(), "missing: python3 -m comparison granulometry regold"
    old = golden.stored()
    new = golden.values(golden.run_case(tmp_path / "run"))
    diff = golden.differences(new, old)
    assert not diff, "differs (quantity, stored, new): " + "; ".join(
        f"{k}: {b!r} -> {a!r}" for k, b, a in diff[:5])
    assert old["pooled_contacts_n"] > 100
