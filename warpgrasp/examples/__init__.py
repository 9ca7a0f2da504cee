"""Runnable examples: ``python -m warpgrasp.examples.<name>`` (each headless, each covered by a test).

* ``object_pose``: E* as one term of a differentiable Newton program; gradient descent on a free body's
  pose moves an object back into the hand that holds it.
"""
