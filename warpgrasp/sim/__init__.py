"""Grasp validation in GPU physics (Newton): lift, hold, and survive re-directed gravity, many grasps as parallel
worlds of one model.

    from warpgrasp.sim import Validator, ValidationConfig, validate
    checked = validate(grasps, hand, obj, ValidationConfig(device="cuda"))   # adds sim_success columns

Modules: ``config`` (protocols, backends, durations), ``scene`` (the one-world template: hand, object,
collision meshes), ``worlds`` (stepping a batch of worlds), ``surroundings`` (validation in a scene: the table
and the neighbours as static shapes, hand-obstacle contacts), ``validator`` (the public driver), ``cli``
(``warpgrasp validate``).
"""

from .config import Backend, Protocol, ValidationConfig
from .surroundings import ValidationScene
from .validator import (
    ValidationResult,
    Validator,
    add_sim_columns,
    serial_closing_joints,
    sim_success_fraction,
    validate,
)

__all__ = ["Backend", "Protocol", "ValidationConfig", "ValidationResult", "ValidationScene", "Validator",
           "add_sim_columns", "serial_closing_joints", "sim_success_fraction", "validate"]
