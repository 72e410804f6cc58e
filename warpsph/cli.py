"""Command line: ``warpsph run|info|render|plot`` (``python -m warpsph``).

Exit status: 0 success, 2 bad input or usage, 3 the simulation failed (for a sweep: a point failed), 130 interrupted.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import logging.handlers
import os
import sys
from pathlib import Path

import numpy as np
import pyamg
import warp as wp

from .case.load import load_case
from .errors import CaseError, OutputError, PlotError, RenderError, SimulationError, SweepError
from .output.folder import RunWriter
from .output.progress import Progress
from .post.plot import plot_compare, plot_run
from .post.render import render_run
from .build import build_kernels
from .simulation import Simulation, resolve_device
from .sweep import EXIT_WITH_PARENT, sweep
from .version import __version__

EXIT_OK, EXIT_USAGE, EXIT_FAILED = 0, 2, 3
log = logging.getLogger("warpsph")
MANY_OUTPUTS = 10_000  # outputs (t_end / output.every) above which a run warns as it starts


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, no traceback
        self.exit(EXIT_USAGE, f"warpsph: error: {message} (see --help)\n")


def _positive_float(text: str) -> float:
    try:
        if "/" in text:
            a, b = text.split("/", 1)
            v = float(a) / float(b)
        else:
            v = float(text)
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not v > 0 or v != v or v == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return v


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="warpsph", description="2D incompressible multiphase SPH (projection method) on CPU and CUDA.",
                epilog="Exit status: 0 success, 2 bad input or usage, 3 the simulation failed, 130 interrupted.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    r = sub.add_parser("run", help="run a case to t_end", description="Run a case file to its t_end, writing a run folder.",
                       epilog="Exit status: 0 success, 2 bad input or usage, 3 the simulation failed, 130 interrupted.")
    r.add_argument("case", help="case file (TOML), e.g. cases/couette.toml")
    r.add_argument("--out", help="run folder (default out/<case name>)")
    r.add_argument("--dx", type=_positive_float, help="particle spacing [m] (a number or a fraction like 1/80)")
    r.add_argument("--t-end", type=_positive_float, help="end time [s]")
    r.add_argument("--output-every", type=_positive_float, help="output interval [s]")
    r.add_argument("--device", default="cpu", help="cpu, cuda or cuda:N (default cpu)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a case key, e.g. solver.ppe_tol=1e-8 (repeatable)")
    again = r.add_mutually_exclusive_group()
    again.add_argument("--resume", action="store_true", help="continue from the newest checkpoint in --out")
    again.add_argument("--overwrite", action="store_true", help="replace the contents of a non-empty --out")
    r.add_argument("--no-vtk", action="store_true", help="do not write VTK frames")
    r.add_argument("--png", action="store_true", help="render PNG images of the frames at the end (pyvista, off-screen)")
    r.add_argument("--png-every", type=int, default=1, help="with --png: every K-th frame (and the last)")
    r.add_argument("--quiet", action="store_true", help="print nothing but errors (run.log still gets everything)")
    inf = sub.add_parser("info", help="versions and the devices Warp sees", description="Print versions and devices.")
    inf.add_argument("--build", action="store_true", help="compile every kernel for the devices (into Warp's kernel cache), "
                                                          "so that the first run starts at once")
    inf.add_argument("--device", action="append", default=None, help="with --build: cpu, cuda or cuda:N (repeatable; "
                                                                     "default: every device Warp sees)")
    rd = sub.add_parser("render", help="pictures and a movie of a run folder",
                        description="Render PNG pictures of a run's VTK frames (off-screen), and an animated GIF and an MP4 of them.")
    rd.add_argument("run_dir")
    rd.add_argument("--field", default=None, help="phase, or a field shown as an image: v, vx, vy, p, rho, vorticity "
                                                  "(default: phase, or v for one phase)")
    rd.add_argument("--frames", default="all", help="'all', 'last' or a comma list of frame numbers")
    rd.add_argument("--every", type=int, default=1, help="with --frames all: render every K-th frame (and the last)")
    sw = sub.add_parser("sweep", help="run the Cartesian product of case-key values on Dask",
                        description="Run a parameter sweep / convergence study; one run folder per point, sweep.csv, resumable.")
    sw.add_argument("case")
    sw.add_argument("--out", required=True, help="sweep folder")
    sw.add_argument("--grid", action="append", required=True, metavar="KEY=V1,V2,...", help="values of one case key (repeatable)")
    sw.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a case key for every point (repeatable): a grid key of one value, so it names the point folders")
    sw.add_argument("--device", default="cpu")
    sw.add_argument("--scheduler", default=None, help="address of a Dask scheduler to run the points on (default: here)")
    sw.add_argument("--workers", type=int, default=None, help="points at once here (default: one per core; on CUDA as many per GPU as are small enough to share it)")
    pl = sub.add_parser("plot", help="metric curves against reference data",
                        description="Plot a run's metrics against the case's reference data; a sweep folder gets the "
                                    "speed-accuracy and convergence chart; several run folders are overlaid in one plot.")
    pl.add_argument("run_dir", nargs="+", help="a run folder, a sweep folder, or several run folders to overlay")
    pl.add_argument("--out", default=None, help="where a sweep's chart or an overlay's PNGs go (default: the sweep folder, "
                                                "or the first folder's plots/)")
    return p


def _setup_logging(quiet: bool) -> None:
    logger = logging.getLogger("warpsph")
    logger.setLevel(logging.DEBUG)
    if not any(getattr(h, "_warpsph_console", False) for h in logger.handlers):
        h = logging.StreamHandler(sys.stderr)
        h._warpsph_console = True
        h.setFormatter(logging.Formatter("%(message)s"))
        h.setLevel(logging.ERROR if quiet else logging.INFO)
        logger.addHandler(h)
    logger.propagate = False


def _exit_with_parent() -> None:
    """A point of `warpsph sweep` (the environment variable EXIT_WITH_PARENT is "1") stops as Ctrl-C stops a run (its
    checkpoints stay, exit 130) once the process that started it is gone: a sweep killed with its workers leaves no run
    behind computing for nobody. Polls the parent's pid once a second."""
    import _thread
    import signal
    import threading
    import time

    parent = os.getppid()
    signal.signal(signal.SIGINT, signal.default_int_handler)  # a worker may start its children with SIGINT ignored

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        log.warning("the process that started this run (pid %d) is gone: stopping", parent)
        _thread.interrupt_main()

    threading.Thread(target=watch, name="warpsph-exit-with-parent", daemon=True).start()


def cmd_run(args) -> int:
    if os.environ.get(EXIT_WITH_PARENT) == "1":
        _exit_with_parent()

    overrides = list(args.set)
    if args.dx is not None:
        overrides.append(f"dx={args.dx!r}")
    if args.t_end is not None:
        overrides.append(f"t_end={args.t_end!r}")
    if args.output_every is not None:
        overrides.append(f"output.every={args.output_every!r}")
    if args.png:
        overrides.append("output.png=true")
    if args.png_every < 1:
        print(f"warpsph: error: --png-every {args.png_every}: must be >= 1", file=sys.stderr)
        return EXIT_USAGE
    try:
        case = load_case(args.case, overrides)
    except CaseError as e:
        print(f"warpsph: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    if args.png and args.no_vtk:
        print("warpsph: error: --png and --no-vtk: the PNG images are rendered from the VTK frames; drop one of them",
              file=sys.stderr)
        return EXIT_USAGE
    early = logging.handlers.BufferingHandler(10_000)  # what is said before run.log exists goes into it once it does
    logging.getLogger("warpsph").addHandler(early)
    try:
        return _run(args, case, early)
    finally:
        logging.getLogger("warpsph").removeHandler(early)


def _run(args, case, early) -> int:
    if case.output.png and args.no_vtk:  # the case asks for images, this run for no frames (warpsph sweep's points)
        log.warning("output.png: no PNG images with --no-vtk (they are rendered from the VTK frames)")
        case = dataclasses.replace(case, output=dataclasses.replace(case.output, png=False))
    n_out = case.t_end / case.output_every
    if n_out > MANY_OUTPUTS:
        log.warning("output.every = %g s gives %.3g outputs to t_end = %g s (each a metrics row%s)", case.output_every, n_out,
                    case.t_end, " and a VTK frame" if (case.output.vtk and not args.no_vtk) else "")
    out = Path(args.out) if args.out else Path("out") / case.name
    writer = RunWriter(out, case, args.device, resume=args.resume, overwrite=args.overwrite, vtk=False if args.no_vtk else None)
    try:
        writer.check_folder()
        sim = Simulation(case, device=args.device)
    except (OutputError, CaseError, ValueError) as e:
        where = f"{case.source}: " if isinstance(e, CaseError) and case.source and not str(e).startswith(case.source) else ""
        print(f"warpsph: error: {where}{e}", file=sys.stderr)  # a case error found while building names the file too
        return EXIT_USAGE
    except MemoryError:
        print(f"warpsph: error: dx: not enough memory to set up this case at dx = {case.dx:g} m", file=sys.stderr)
        return EXIT_USAGE
    writer.device = sim.device
    try:
        writer.start(sim)
    except OutputError as e:
        writer.close()
        print(f"warpsph: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    writer.replay(early.buffer)
    logging.getLogger("warpsph").removeHandler(early)
    log.info("warpsph run %s: %d fluid + %d wall particles, dx = %g m, h = %g m, device %s, out %s",
             case.name, sim.state.fluid_count, sim.state.wall_count, case.dx, case.h, sim.device, out)
    progress = Progress(case.t_end, quiet=args.quiet, every_s=case.output.progress_every)
    try:
        summary = sim.run(writer=writer, progress=progress)
    except SimulationError as e:
        progress.close()
        log.error("warpsph: simulation failed: %s", e)
        writer.close()
        return EXIT_FAILED
    except MemoryError:
        progress.close()
        log.error("warpsph: simulation failed: out of memory at t = %.6g s (step %d), %d particles", sim.t, sim.steps,
                  sim.state.particle_count)
        writer.close()
        return EXIT_FAILED
    except KeyboardInterrupt:  # recorded in run.log too; the outputs and checkpoints written so far stay
        progress.close()
        ck = writer.latest_checkpoint()
        log.error("interrupted at t = %.6g s (step %d)%s", sim.t, sim.steps,
                  f"; --resume continues from {ck.name}" if ck is not None else "")
        writer.close()
        raise
    progress.close()
    writer.finish(sim)
    if case.output.png:
        try:
            for path in render_run(out, every=args.png_every):
                log.info("wrote %s", path)
        except RenderError as e:
            log.warning("no PNG images: %s", e)
    # a resumed run (--resume always restores a checkpoint) gives its total, which warpsph sweep reads
    before = f" ({summary.wall_total_s:.1f} s with the pieces before the resume)" if args.resume else ""
    log.info("done: %d steps to t = %g s in %.1f s on %s%s; outputs in %s", summary.steps, summary.t, summary.wall_s, summary.device,
             before, out)
    writer.close()
    return EXIT_OK


def cmd_info(args) -> int:
    wp.init()
    print(f"warpsph {__version__}")
    print(f"warp    {wp.__version__}")
    print(f"pyamg   {pyamg.__version__}")
    print(f"numpy   {np.__version__}")
    try:
        import pyvista

        print(f"pyvista {pyvista.__version__}")
    except Exception:
        print("pyvista not available")
    print("devices: " + ", ".join(str(d) for d in wp.get_devices()))
    if args.build:
        try:
            devices = [resolve_device(d) for d in (args.device or [str(d) for d in wp.get_devices()])]
        except ValueError as e:
            print(f"warpsph: error: {e}", file=sys.stderr)
            return EXIT_USAGE
        print(f"kernels compiled for {', '.join(devices)} in {build_kernels(devices):.1f} s (Warp's cache: "
              f"{wp.config.kernel_cache_dir})")
    return EXIT_OK


def cmd_render(args) -> int:
    try:
        if args.every < 1:
            raise RenderError(f"--every {args.every}: must be >= 1")
        paths = render_run(Path(args.run_dir), field=args.field, frames=args.frames, every=args.every)
    except RenderError as e:
        print(f"warpsph: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    for p in paths:
        print(p)
    return EXIT_OK


def cmd_plot(args) -> int:
    try:
        if len(args.run_dir) == 1:
            paths = plot_run(Path(args.run_dir[0]), Path(args.out) if args.out else None)
        else:
            out = Path(args.out) if args.out else Path(args.run_dir[0]) / "plots"
            paths = plot_compare([Path(d) for d in args.run_dir], out)
    except PlotError as e:
        print(f"warpsph: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    for p in paths:
        print(p)
    return EXIT_OK


def cmd_sweep(args) -> int:
    try:
        fixed = [s for s in args.set if "=" in s]
        if len(fixed) < len(args.set):
            raise SweepError(f"--set {next(s for s in args.set if '=' not in s)}: expected KEY=VALUE")
        # each --set is a grid key with one value: it then names the point folders and is a column of sweep.csv, so a
        # finished point of the same folder run without it is not taken for one run with it
        result = sweep(args.case, Path(args.out), args.grid, device=args.device, scheduler=args.scheduler, workers=args.workers,
                       fixed_items=tuple(fixed))
    except SweepError as e:
        print(f"warpsph: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    print(result.csv_path)
    if result.failed:
        print(f"warpsph: {len(result.failed)} sweep point(s) failed: " + "; ".join(result.failed), file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    _setup_logging(getattr(args, "quiet", False))
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    handler = {"run": cmd_run, "info": cmd_info, "render": cmd_render, "plot": cmd_plot, "sweep": cmd_sweep}[args.command]
    try:
        return handler(args)
    except KeyboardInterrupt:
        print("warpsph: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
