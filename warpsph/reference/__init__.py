"""Benchmark data and scores: the tables shipped in data/ (tables.py), exact solutions (analytic.py), which benchmark a
run's scene is (scenes.py) and a run's errors against its reference (scores.py)."""
