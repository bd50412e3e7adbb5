"""Cross-engine study of granular fragmentation: scenes, run output, engines, diffs, reports."""
