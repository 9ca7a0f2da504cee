"""The planning pipeline: the state that flows through it and one class per stage.

=========================== ==============================================================================
module                      what it holds
=========================== ==============================================================================
``state``                   ``PlanState`` (per-hypothesis pose, joints, energies, step counter, flags) and
                            ``HandArrays`` (the hand's read-only device structs and joint limits)
``objects``                 ``ObjectData``: an object cloud, its hash grids and voxel seeds on a device
``measure``                 ``Measure``: forward kinematics, nearest-neighbour matches, link gaps, patches
``energy``                  ``Energy``: E* of the current matches (differentiable on a ``wp.Tape``)
``sampling``                ``Sampling``: start points, start poses (rolls), collision push-back
``descent``                 ``Descent``: gradient steps of E* in re-matched windows (Algorithm 1)
``approach``                ``Approach``: the wrist moves along its approach axis until the hand touches
``closing``                 ``Closing``: every closing joint advances until its links touch (auto-grasp)
``check``                   ``Check``: collisions, contacts, force closure, the final energy; validity
``hold``                    ``HoldStage``: squeeze forces, wrench resistance, pregrasp
``pipeline``                ``Stages``: one of each for B hypotheses on one device
=========================== ==============================================================================

Each stage takes its settings as a small frozen dataclass (``XSettings.from_config(PlannerConfig)``) or a
``@wp.struct``, allocates only its own buffers, launches the kernels of its own ``kernels/`` module and returns
host results whose field names are the :class:`warpgrasp.grasps.GraspSet` columns.
"""

from .approach import Approach, ApproachSettings
from .check import Check, CheckResult, CheckSettings, Collisions
from .closing import Closing, ClosingSettings, coupled_fingers
from .descent import Descent, DescentSettings
from .energy import Energy, energy_of, energy_params, grasp_energies
from .hold import HOLD_COLUMNS, HoldResult, HoldSettings, HoldStage, finger_groups
from .measure import Measure, MeasureSettings
from .objects import ObjectData
from .pipeline import Stages, settled
from .sampling import Sampling, SamplingSettings, Starts, farthest_point_sample_device
from .state import HandArrays, PlanState

__all__ = [
    "Approach", "ApproachSettings", "Check", "CheckResult", "CheckSettings", "Closing", "ClosingSettings",
    "Collisions", "Descent", "DescentSettings", "Energy", "energy_of", "grasp_energies", "HOLD_COLUMNS", "HandArrays",
    "HoldResult", "HoldSettings", "HoldStage", "Measure", "MeasureSettings", "ObjectData", "PlanState", "Sampling",
    "SamplingSettings", "Stages", "Starts", "coupled_fingers", "energy_params", "farthest_point_sample_device",
    "finger_groups", "settled",
]
