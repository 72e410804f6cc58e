"""After a run: plots against the reference data (plot.py) and off-screen pictures (render.py)."""
