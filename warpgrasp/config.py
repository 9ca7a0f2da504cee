"""Planner configuration: every weight, step size and tolerance, with its unit and default.

The descent's defaults follow the DiPGrasp reference implementation (10 inner plain gradient steps per
match, decay 0.99, steps t 0.2 / R 0.1 / q 10 (Barrett) or 20 (SVH), weights E_p 2.0, E_n 1e-3, barrier 1e-2
(Barrett) or 2e-2 (SVH) with d_hat 0.1 m, joint barrier 2.0 over the outer 15 % of each range), with 8 instead of
20 outer matches. After the descent come the stages that make grasps hold: several roll hypotheses per start,
the approach until the hand touches, the closing of every finger onto the object, and the force-closure test
(measured in ``bench/NOTES.md``). Fields left ``None`` take the hand's preset from :data:`HAND_PRESETS`
(Barrett values for hands without a preset).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from enum import Enum

__all__ = ["EDGE_SPREAD", "LATERAL_SPACINGS", "Optimizer", "PlannerConfig", "HAND_PRESETS"]


EDGE_SPREAD = 30.0
"""A contact is at an edge when an object normal within ``PlannerConfig.edge_normal_radius`` of it lies more than
this many degrees from its own [deg]."""

LATERAL_SPACINGS = 1.5
"""A hand sample's distance to a cloud is trusted while it lies within this many point spacings along the surface
from its nearest point, below the surface (inside) twice as far (the device's gaps, ``kernels.contact``, and the
host metric's cloud distance, ``warpgrasp.metrics.ObjectSurface``): a sample beside a rim or an edge lies below
the nearest point's tangent plane without being inside."""


class Optimizer(str, Enum):
    """Update rule of the inner gradient steps."""

    SGD = "sgd"
    """Plain gradient descent, as in the paper and its reference code."""
    MOMENTUM = "momentum"
    """Heavy-ball momentum with coefficient ``beta1``."""
    ADAM = "adam"
    """Adam with ``beta1``, ``beta2``; the step sizes become per-parameter trust radii."""


HAND_PRESETS = {
    "barrett": {"lr_q": 10.0, "w_barrier": 1e-2},
    "schunk_svh": {"lr_q": 20.0, "w_barrier": 2e-2},
}
"""Per-hand defaults of the reference implementation, keyed by ``Hand.name``."""

W_OBSTACLE = 1e3  # default weight of the obstacle barrier (measured in bench/NOTES.md, issue 21 item 2)
GRIPPER_TORSION = 0.02  # soft-finger torsional friction of two-fingertip hands [m]: the simulator's dexgraspbench value
# (condim 4, torsional 0.02 on every shape); 0.005 / 0.01 / 0.02 gave 0.19 / 0.22 / 0.25 of the parallel jaw's starts
# valid, hard contacts 0.14 (bench/NOTES.md, session 16)


@dataclass(frozen=True, kw_only=True)
class PlannerConfig:
    """Everything that shapes a planning call (see the module docstring for where defaults come from)."""

    device: str | None = None
    """Warp device ("cpu", "cuda", "cuda:0"); None = Warp's default device."""
    outer_iterations: int = 8
    """Nearest-neighbour re-matches (N1 of Algorithm 1; the paper's 20 measured no better once the approach
    and closing stages follow the descent, see ``bench/NOTES.md``)."""
    inner_iterations: int = 10
    """Gradient steps per match (N2 of Algorithm 1)."""
    lr_t: float = 0.2
    """Translation step size [m per unit gradient]."""
    lr_r: float = 0.1
    """Rotation step size [rad per unit gradient]."""
    lr_q: float | None = None
    """Joint step size [rad per unit gradient]; None = hand preset (Barrett 10, SVH 20)."""
    decay: float = 0.99
    """Step sizes shrink by this factor every step."""
    optimizer: Optimizer | str = Optimizer.SGD
    """Update rule: "sgd", "momentum" or "adam"."""
    beta1: float = 0.9
    """Momentum / Adam first-moment coefficient."""
    beta2: float = 0.999
    """Adam second-moment coefficient."""
    max_step_t: float = 0.02
    """Largest wrist translation of one step [m] (a safety bound; the default steps stay well inside it)."""
    max_step_r: float = 0.2
    """Largest wrist rotation of one step [rad]."""
    max_step_q: float = 0.3
    """Largest joint change of one step [rad or m]."""
    w_point: float = 2.0
    """Weight of the point-to-plane error E_p [1/m^2]."""
    w_normal: float = 1e-3
    """Weight of the normal alignment error E_n."""
    w_force: float = 1e-4
    """Weight of the force-closure residual ||Gc||."""
    force_closure_squared: bool = True
    """Residual form: squared |f|^2 + |t|^2 (torque in metres), or the paper's unsquared |f| + |t| / r with
    the torque over the object's radius r, each norm smoothed by ``force_closure_smooth``."""
    force_closure_smooth: float = 0.05
    """Smoothing d of the unsquared norms, sqrt(|v|^2 + d^2) - d (unit normals: d is a fraction of one)."""
    w_barrier: float | None = None
    """Weight of the IPC surface barrier E_b; None = hand preset (Barrett 1e-2, SVH 2e-2)."""
    w_joint: float = 2.0
    """Weight of the joint-limit barrier E_b,q."""
    d_hat: float = 0.1
    """Barrier activation distance on the signed hand-object distance [m]."""
    barrier_floor: float = 1e-3
    """Fraction of d_hat (and of ``obstacle_d_hat``) below which the surface barrier (the obstacle barrier)
    continues as a quadratic (finite, C2, stiff)."""
    w_obstacle: float = W_OBSTACLE
    """Weight of the obstacle barrier E_obs in E*: E_b's barrier between every hand sample and its nearest
    point of ``plan(..., obstacles=)`` (the rest of a scene, a table), summed over the samples and divided by
    their number. Only with obstacles; 0 = the descent ignores them (as before the term existed)."""
    obstacle_d_hat: float = 0.01
    """Activation distance of the obstacle barrier on the signed sample-obstacle distance [m]; also the clearance
    the approach's reopened fingers (``reopen``) and the pregrasp's opened ones keep from the obstacles."""
    obstacle_clearance: float = 0.002
    """Among obstacles a valid grasp keeps every link at least this far from them [m], at the grasp and at the
    squeeze (where a finger that touches nothing closes to): the simulator's shapes stand a millimetre or two
    from the planner's, and a link resting on the table or a neighbour pushes on it with the squeeze's torque
    (``bench/NOTES.md``, session 14); 0 = only no penetration (column ``obstacle_collision``)."""
    joint_band: float = 0.15
    """Joint barrier width as a fraction of each joint's range."""
    contact_fraction: float = 0.2
    """Share of palmar points nearest the object among which the 4 force-closure contacts are chosen."""
    eps0: float = 3e-6
    """Convergence threshold on |E* - E*_prev| between two steps."""
    min_steps: int = 30
    """Steps before the convergence test applies."""
    d_gripper: float | None = None
    """Start standoff of the palm centre from the surface [m]; None = the hand's (derived from its size)."""
    nn_max_radius: float = 0.2
    """Farthest nearest-neighbour match [m]; hand points beyond it are unmatched."""
    nn_exact_radius: float = 0.01
    """Hand points within this of the object get their exact nearest neighbour; farther ones the voxel seed
    (off by at most a voxel diagonal), which keeps the hash-grid queries small on dense clouds [m]."""
    box_tolerance: float = 0.0015
    """Link shapes (URDF boxes, cylinders, spheres; convex hulls of mesh elements) are shrunk by this before
    counting object points inside them [m]."""
    self_collision_tolerance: float = 0.004
    """Link boxes are shrunk by this before the self-collision overlap test [m]."""
    penetration_tolerance: float = 0.001
    """Hand points deeper than this below the object surface make a grasp collide [m]."""
    contact_tolerance: float = 0.001
    """A link whose surface comes this close to the object touches it [m]: the approach and the closing stop
    within this of the surface (3 mm before the hold stage; with 1 mm the simulated fingers touch where the
    planned ones do, see ``bench/NOTES.md``)."""
    stage_overlap: float = 0.0
    """The approach and closing stages treat a link deeper in the object than this as an overshoot and back off,
    so they end with every touching link within [-stage_overlap, contact_tolerance] of the surface [m]
    (``penetration_tolerance`` before the hold stage: a grasp that starts a simulation 1 mm deep is pushed
    apart before the squeeze)."""
    min_contact_links: int = 2
    """A valid grasp touches the object with at least this many links."""
    rolls: int = 4
    """Hypotheses per start: the start pose at this many rolls about the approach axis, evenly spaced (those
    the open hand cannot close across turned beside those it can, ``roll_refill``); all are optimised and the
    best is returned (valid first, then the highest epsilon, then the lowest E*)."""
    obstacle_rolls: int | None = 8
    """Hypotheses per start among obstacles (``Planner.plan(..., obstacles=)``); None = ``rolls``. Obstacles
    block or drop many hypotheses, and more rolls find free ones: on the Barrett in table scenes 8 rolls made
    31 % of starts valid against 19 % with 4, at 1.6x the planning time (``bench/NOTES.md``, session 12)."""
    aligned_rolls: bool = True
    """The first roll hypothesis of each start closes the hand's fingertips across the object's thinnest
    direction around the start point (``Planner.start_poses``); False: a uniform random first roll."""
    roll_refill: float = 20.0
    """Each start's roll hypotheses across which the open hand cannot close (``Sampling.fits``, per roll) are
    turned to this angle beside its rolls that can, alternately each way (``Sampling.refill_rolls``) [deg]; 0
    keeps the evenly spaced rolls, and so does a hand whose fingertips converge about equally from every side
    (a three-finger claw: ``stages.sampling.ISOTROPIC_OPPOSITION``)."""
    approach_iterations: int = 10
    """Steps of the approach stage after the descent: the wrist moves along its approach axis until the hand
    touches the object (bracketing search); 0 skips it."""
    approach_step: float = 0.02
    """First step of the approach stage [m]."""
    reopen: bool = True
    """Open the closing joints to the open hand before the approach stage; among obstacles each only as far as
    every link it moves keeps ``obstacle_d_hat`` from them (or the descent's gap, if smaller), tested in 8
    shares of the way, so the closing never sweeps a finger through the table."""
    reopen_full: bool = True
    """The approach reopens the closing joints, and the pregrasp opens them towards, the hand's own open pose
    (``Hand.open_q``, at its joint limits), not the starts' open hand inside the descent's joint barrier
    (``joint_band`` of each range): the approach, closing and pregrasp are geometric stages, and the band took
    15 % of every closing range from them (12 mm of a parallel jaw's 80 mm stroke, too little for a 75 mm apple;
    ``bench/NOTES.md``, session 19). False: the starts' joints, as before session 19."""
    closing_iterations: int = 14
    """Steps of the closing stage after the descent (auto-grasp: every closing joint advances until a link
    it moves touches the object, backing off and halving its step when one overshoots); 0 skips it."""
    closing_step: float = 0.125
    """First step of each closing joint, as a fraction of its range."""
    fc_contact_tolerance: float = 0.002
    """A link is a contact of the force-closure test (and of the squeeze and the resistance test) when one of
    its samples lies this close to the object [m] (5 mm before the hold stage, which counted links that a
    simulation never sees touch)."""
    mu: float = 0.5
    """Friction coefficient of the force-closure test (and of the epsilon saved with every grasp)."""
    cone_edges: int = 8
    """Friction-cone edges per contact of the force-closure test."""
    require_force_closure: bool = True
    """A valid grasp must be in force closure: its epsilon (device estimate) exceeds ``min_epsilon``."""
    min_epsilon: float = 0.02
    """Smallest epsilon that counts as force closure (the device estimate is never below the exact value;
    this margin drops near-degenerate grasps)."""
    patch_points: int = 3
    """Contact points per touching link (its samples within ``fc_contact_tolerance``, spread over the contact
    area), for force closure, the squeeze and the resistance test; 1 = the single nearest point per link."""
    patch_separation: float = 0.004
    """Least distance between two contact points of one link [m]."""
    edge_normal_radius: float = 0.0
    """Contacts at an object edge or corner (the object's normals within this radius [m] spread by more than
    ``EDGE_SPREAD``) take the touching link's own surface normal where it lies inside that spread (a link face
    pressed on an edge), else the neighbour's normal that opposes the link best, in the force-closure test and
    the hold stage (``kernels.contact.contact_normal_kernel``; ``warpgrasp.metrics`` with the same radius). 0 =
    every contact has its object point's normal. Off by default until its effect on holding is measured
    (``bench/NOTES.md``, session 21)."""
    torsional_friction: float | None = None
    """Soft-finger torsional friction of the force-closure test [m]: each contact also resists a torque about
    its normal of up to this times its normal force; 0 = hard point contacts (GraspIt!'s convention). None =
    by the hand's fingertips (:meth:`for_fingertips`): ``GRIPPER_TORSION`` on a hand with at most two (a
    parallel or two-finger gripper, whose two pads can only be in force closure on a curved object by their
    torsional friction), hard contacts on hands with more (their soft-contact grasps held less,
    ``bench/NOTES.md`` session 10)."""
    hold: bool = True
    """Run the hold stage on the valid grasps: squeeze torques from balanced contact forces, the resistance
    test and the pregrasp (columns ``pregrasp_joints``, ``squeeze_joints``, ``squeeze_torque``,
    ``resist_margin``, ``squeeze_imbalance``, ``opposed``; ``warpgrasp.stages.hold``)."""
    joint_effort: float = 1.0
    """Torque limit of every finger drive in the squeeze and the resistance test [N m] (the validator's
    ``joint_effort`` default); a prismatic joint's is this over its ``Hand.drive_arm`` [N]."""
    squeeze_effort: float = 1.0
    """Share of ``joint_effort`` the most loaded joint gets in the squeeze."""
    squeeze_friction_weight: float = 10.0
    """Weight of the tangential (friction) forces in the squeeze's force problem, against the net-wrench weight
    ``force_residual_weight``: the squeeze balances by opposing normals first, friction where it must."""
    squeeze_press_weight: float = 1.0
    """Weight of the squeeze's wish that every touching finger link press with at least 1 N, against the
    net-wrench weight ``force_residual_weight``: the squeeze balances first and lets a link that cannot be
    balanced press less. An unbalanced squeeze is a standing push on the object: in ``dexgraspbench`` grasps
    fail by creeping past 15 deg, and with 100 (the weight of the wrench) instead of 1 the Shadow hand and the SVH
    held fewer grasps and shoved more (``bench/NOTES.md``, session 13)."""
    squeeze_stiffness: float = 5.0
    """Drive stiffness the ``squeeze_joints`` column assumes [N m/rad or N/m]: squeeze = grasp + torque /
    stiffness, clipped to the limits (5: DexGraspBench's Allegro; a prismatic joint's is this over the square
    of its ``Hand.drive_arm`` [N/m]). The validator drives the fingers to ``squeeze_joints``: as stiff drives
    as this exert the planned torques; stiffer ones (the paper protocol's 50 N m/rad with a 1 N m limit) press
    every loaded joint at their limit (see ``Validator.planned_targets``)."""
    object_mass: float = 0.1
    """Object mass of the resistance test [kg] (DexGraspBench's 0.1 kg)."""
    disturbance_per_mass: float = 10.0
    """Disturbance force of the resistance test per unit object mass [N/kg] (DexGraspBench's 10)."""
    disturbance_arm: float = 0.01
    """The resistance test's torque disturbances are its force times this [m]; 0 = forces only."""
    force_residual_weight: float = 100.0
    """Weight of the net-wrench residual against the joint-torque cost in the contact-force problems."""
    force_iterations: int = 150
    """Accelerated projected-gradient iterations per contact-force problem."""
    opposition_angle: float = 60.0
    """Two contacts oppose when their normals are within this of antiparallel [deg] (column ``opposed``: a
    finger contact opposes another contact)."""
    require_opposition: bool = False
    """A valid grasp has opposed contacts (``opposed``)."""
    min_resist_margin: float = 0.0
    """A valid grasp's resistance margin is at least this (1: the drives resist every disturbance); 0 = not
    required."""
    pregrasp_gap: float = 0.01
    """Clearance of every finger link from the object at the pregrasp [m]."""
    pregrasp_backoff: float = 0.01
    """How far the pregrasp's wrist stands back from the grasp's along the approach axis [m], so the palm
    does not touch the object before the fingers close."""
    start_pushback: float = 0.02
    """Starts in collision are moved back along the surface normal by this, repeatedly [m]."""
    free_approach: bool = True
    """Among obstacles (``plan(..., obstacles=)``), start points are sampled from those whose approach corridor
    is free (``warpgrasp.freespace``: no obstacle point within ``free_approach_radius`` of the line from just off
    the surface to ``d_gripper + free_approach_beyond`` out along the normal), blocked ones only when too few
    are free; and start hypotheses whose open hand already hits an obstacle are dropped, so no start is spent
    on a hand aimed through the table or a neighbour (column ``start_free``)."""
    free_approach_candidates: int = 4
    """Among obstacles with ``free_approach``: farthest-point candidate points placed per start, of which the
    first whose open hand clears the obstacles at some roll are planned (1: no such test, only the corridor)."""
    fit_candidates: int = 4
    """Farthest-point candidate points placed per start, of which the first that the open hand can close across
    (``Sampling.fits``: the object no wider there than the fingertips' aperture, at some roll) are planned, in
    sampling order, then the others if too few fit; 1: no such test. A farthest-point prefix: when the first
    ones fit, the starts are those of a plain sample."""
    free_approach_radius: float = 0.015
    """Radius of the free-approach corridor [m] (the wrist and the palm's middle; the open hand's own
    collisions with obstacles are tested at the start pose)."""
    free_approach_beyond: float = 0.05
    """How far the corridor reaches behind the open hand's palm [m] (the wrist)."""
    start_pushback_tries: int = 5
    """How often a colliding start is pushed back before it is dropped."""
    cuda_graph: bool = True
    """On CUDA, capture one outer iteration (re-match + inner steps) as a CUDA graph and replay it."""
    taped_descent: bool = False
    """Take the descent's gradient steps from ``wp.Tape`` instead of the analytic gradient of
    ``kernels.descent`` (same steps to float rounding, several times slower; kept as the reference)."""
    check_every: int = 2
    """Outer iterations between host checks of whether every start has converged (each is a sync)."""
    max_batch: int | None = None
    """Most starts optimised at once; None = as many as fit the device's free memory."""

    def __post_init__(self):
        positive = ["outer_iterations", "inner_iterations", "lr_t", "lr_r", "d_hat", "obstacle_d_hat", "nn_max_radius",
                    "max_step_t", "max_step_r", "max_step_q", "free_approach_radius"]
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"PlannerConfig.{name} must be positive, got {getattr(self, name)!r}")
        for name in ["w_point", "w_normal", "w_force", "w_joint", "w_obstacle", "eps0", "box_tolerance",
                     "self_collision_tolerance", "penetration_tolerance", "contact_tolerance", "start_pushback",
                     "stage_overlap", "free_approach_beyond"]:
            if not getattr(self, name) >= 0:
                raise ValueError(f"PlannerConfig.{name} must be >= 0, got {getattr(self, name)!r}")
        if not 0 < self.decay <= 1:
            raise ValueError(f"PlannerConfig.decay must be in (0, 1], got {self.decay}")
        if not 0 < self.contact_fraction <= 1:
            raise ValueError(f"PlannerConfig.contact_fraction must be in (0, 1], got {self.contact_fraction}")
        if not 0 <= self.joint_band < 0.5:
            raise ValueError(f"PlannerConfig.joint_band must be in [0, 0.5), got {self.joint_band}")
        if self.rolls < 1:
            raise ValueError(f"PlannerConfig.rolls must be >= 1, got {self.rolls}")
        if self.obstacle_rolls is not None and self.obstacle_rolls < 1:
            raise ValueError(f"PlannerConfig.obstacle_rolls must be None or >= 1, got {self.obstacle_rolls}")
        if self.free_approach_candidates < 1:
            raise ValueError(f"PlannerConfig.free_approach_candidates must be >= 1, got "
                             f"{self.free_approach_candidates}")
        if self.closing_iterations < 0:
            raise ValueError(f"PlannerConfig.closing_iterations must be >= 0, got {self.closing_iterations}")
        if not 0 < self.closing_step <= 1:
            raise ValueError(f"PlannerConfig.closing_step must be in (0, 1], got {self.closing_step}")
        if not (self.mu >= 0 and self.cone_edges >= 3 and self.min_epsilon >= 0):
            raise ValueError(f"PlannerConfig needs mu >= 0, cone_edges >= 3, min_epsilon >= 0; got {self.mu}, "
                             f"{self.cone_edges}, {self.min_epsilon}")
        optional = () if self.torsional_friction is None else ("torsional_friction",)  # None: by the fingertips
        for name in ("patch_separation", "edge_normal_radius", *optional, "squeeze_friction_weight", "disturbance_arm",
                     "min_resist_margin", "pregrasp_backoff", "force_residual_weight", "obstacle_clearance"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"PlannerConfig.{name} must be >= 0, got {getattr(self, name)!r}")
        for name in ("joint_effort", "squeeze_stiffness", "object_mass", "disturbance_per_mass", "pregrasp_gap",
                     "squeeze_press_weight"):  # without the press term the squeeze's forces would be zero
            if not getattr(self, name) > 0:
                raise ValueError(f"PlannerConfig.{name} must be positive, got {getattr(self, name)!r}")
        if isinstance(self.fit_candidates, bool) or not isinstance(self.fit_candidates, int) or self.fit_candidates < 1:
            raise ValueError(f"PlannerConfig.fit_candidates must be an integer >= 1, got {self.fit_candidates!r}")
        if not (self.patch_points >= 1 and self.force_iterations >= 1):
            raise ValueError(f"PlannerConfig needs patch_points >= 1 and force_iterations >= 1, got "
                             f"{self.patch_points}, {self.force_iterations}")
        if not (0 < self.squeeze_effort <= 1 and 0 < self.opposition_angle < 90):
            raise ValueError(f"PlannerConfig needs squeeze_effort in (0, 1] and opposition_angle in (0, 90) deg, "
                             f"got {self.squeeze_effort}, {self.opposition_angle}")
        if not 0 <= self.roll_refill < 180:
            raise ValueError(f"PlannerConfig.roll_refill must be in [0, 180) deg, got {self.roll_refill!r}")
        if self.check_every < 1:
            raise ValueError(f"PlannerConfig.check_every must be >= 1, got {self.check_every}")
        if self.max_batch is not None and self.max_batch < 1:
            raise ValueError(f"PlannerConfig.max_batch must be >= 1, got {self.max_batch}")
        try:
            object.__setattr__(self, "optimizer", Optimizer(self.optimizer))
        except ValueError:
            raise ValueError(f"PlannerConfig.optimizer must be one of {[o.value for o in Optimizer]}, "
                             f"got {self.optimizer!r}") from None

    def for_fingertips(self, fingertips: int) -> PlannerConfig:
        """This config with ``torsional_friction`` filled for a hand of ``fingertips`` fingertip bodies when it
        is None: ``GRIPPER_TORSION`` for at most two, 0 otherwise."""
        if self.torsional_friction is not None:
            return self
        return replace(self, torsional_friction=GRIPPER_TORSION if fingertips <= 2 else 0.0)

    def for_hand(self, hand_name: str) -> PlannerConfig:
        """This config with the ``None`` fields filled from the hand's preset (Barrett's when it has none)."""
        preset = HAND_PRESETS.get(hand_name, HAND_PRESETS["barrett"])
        return replace(self, **{k: v for k, v in preset.items() if getattr(self, k) is None})

    def to_dict(self) -> dict:
        """JSON-ready dict of every field."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["optimizer"] = Optimizer(out["optimizer"]).value
        return out
