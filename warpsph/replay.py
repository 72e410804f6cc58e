"""A sequence of kernel launches run eagerly, or on CUDA captured once into a graph and replayed (one launch instead of
many, with no Python between the kernels).

A graph bakes in every launch's arguments: the arrays' addresses and the scalars' values. So what changes from step to
step is passed in device arrays (the step size, the projection's keep share, the shift's scale), and the graph is
recaptured when an array it uses has been reallocated (the caller's ``key``: the addresses that may change).
"""

from __future__ import annotations

import gc
import logging

import warp as wp

log = logging.getLogger("warpsph")


def capture(fn, device):
    """fn's launches captured into a CUDA graph (returned). No array may be freed while a graph with conditional nodes is
    being captured (warp issues 1641, 1714): the garbage collector is paused around it."""
    gc.collect()
    gc.disable()
    try:
        with wp.ScopedCapture(device=device) as cap:
            fn()
        return cap.graph
    finally:
        gc.enable()


class Replay:
    """``fn`` (launches only: no host reads, no allocations) run by ``run(key)``: eagerly where graphs are off (the CPU,
    or profiling, which times each stage), else from its graph, captured again when key changes. A failed capture or
    launch runs fn eagerly from then on, with one warning."""

    def __init__(self, fn, device: str, name: str, enabled: bool):
        self.fn, self.device, self.name = fn, device, name
        self.enabled = enabled and wp.get_device(device).is_cuda
        self.graph = None
        self.key = None

    def run(self, key=()) -> None:
        if not self.enabled:
            self.fn()
            return
        try:
            if self.graph is None or key != self.key:
                self.graph, self.key = None, None
                self.graph, self.key = capture(self.fn, self.device), key
            wp.capture_launch(self.graph)
        except Exception as err:  # a driver without graphs, say: the same launches, eagerly
            log.warning("%s: CUDA graph failed (%s); launching its kernels one by one from now on", self.name, err)
            self.enabled, self.graph = False, None
            self.fn()
