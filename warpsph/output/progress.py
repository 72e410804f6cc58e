"""Progress of a long run: one updating line on a terminal, periodic log lines otherwise."""

from __future__ import annotations

import logging
import sys
import time

log = logging.getLogger("warpsph")


class Progress:
    def __init__(self, t_end: float, quiet: bool = False, every_s: float = 5.0, stream=None):
        self.t_end = t_end
        self.quiet = quiet
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.every_s = every_s
        self.t0 = time.perf_counter()
        self.last_print = 0.0
        self.last_steps = 0
        self.t_start_sim = None

    def __call__(self, sim, rep) -> None:
        now = time.perf_counter()
        if self.t_start_sim is None:
            self.t_start_sim = sim.t - rep.dt
            self.steps0 = sim.steps - 1
        interval = 0.25 if self.tty else self.every_s
        if now - self.last_print < interval:
            return
        self.last_print = now
        elapsed = now - self.t0
        done = (sim.t - self.t_start_sim) / max(self.t_end - self.t_start_sim, 1e-300)
        sps = (sim.steps - self.steps0) / max(elapsed, 1e-9)
        eta = elapsed * (1 - done) / max(done, 1e-9)
        line = (f"t = {sim.t:.4g} / {self.t_end:.4g} s  step {sim.steps}  {sps:.1f} steps/s  ETA {eta:.0f} s  "
                f"dt = {rep.dt:.3g} ({rep.dt_limit})  PPE {rep.ppe_iterations} it")
        if self.tty and not self.quiet:
            self.stream.write("\r" + line.ljust(110)[:140])
            self.stream.flush()
        else:
            log.log(logging.INFO if not self.quiet else logging.DEBUG, line)

    def close(self) -> None:
        if self.tty and not self.quiet and self.last_print:
            self.stream.write("\n")
            self.stream.flush()
