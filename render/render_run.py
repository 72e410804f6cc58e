"""Render a run folder's VTK frames to PNG off-screen (same as `warpsph render RUN`).

Usage: python render/render_run.py RUN_DIR [--field phase|v|p|rho|color] [--frames all|last|0,5,10] [--every K]
"""

import sys

from warpsph.cli import main

if __name__ == "__main__":
    sys.exit(main(["render", *sys.argv[1:]]))
