"""Warp kernels of warpgrasp (``@wp.func`` / ``@wp.kernel`` code only; host code lives in ``warpgrasp``)."""
