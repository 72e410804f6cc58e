"""The SPH operators as Warp kernels (the same code on cpu and cuda): one physical term per kernel, pair terms as
wp.func. Kernels never allocate, never read a case and never call the host; scheme.py launches them."""
