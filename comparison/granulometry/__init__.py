"""The granulometry study (issue 12): families of grain sizes, per-run statistics from run
output v1 (either engine, or any folder in that layout), the (family x seed x engine) sweep
on the Dask runner and reports/granulometry/index.html.

One statistic per module: forces (P(f/<f>) and its fits), networks (strong / weak, fabric),
grading (curves, fractal dimension, Hardin's index), modes (which grains break and how),
vault (floor / piston ratio, K0, Janssen), compaction (solid fraction), contribution
(REV stress per size class and generation). snapshot.py reads a run into what they need.
"""
