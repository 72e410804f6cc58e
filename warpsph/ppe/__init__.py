"""The pressure Poisson equation: the system (system.py), its assembly on the device (assemble.py), and its solvers
on the host (host.py: pyamg) and where the particles are (device.py: AMG-PCG)."""
