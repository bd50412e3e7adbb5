"""The validation report: reports/<scene>/index.html, self-contained (PNGs embedded)."""
