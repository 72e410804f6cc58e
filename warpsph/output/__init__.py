"""The run folder: resolved.toml, metrics.csv, frames, checkpoints, final.npz, run.log (folder.py), written atomically
(files.py), VTK frames (vtk.py), the progress line (progress.py), and reading a folder back (read.py)."""
