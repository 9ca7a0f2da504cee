"""Settings of the physics validation (:class:`ValidationConfig`) and its enums; see
:mod:`warpgrasp.sim` for the protocols they drive. Durations are seconds of simulated time."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from enum import Enum

__all__ = ["Protocol", "Backend", "SqueezeMode", "ValidationConfig", "PRESETS"]


class Protocol(str, Enum):
    """Validation protocol."""

    PAPER = "paper"
    """Close, lift 20 cm, hold 3 s, 1 s of randomly re-directed gravity (DiPGrasp)."""
    SIX_DIRECTION = "six-direction"
    """Close, then an external force along each of +-x, +-y, +-z, gravity off (DexGraspBench's idea, this
    project's settings: 10 x g per unit mass, displacement from the closed grasp)."""
    DEXGRASPBENCH = "dexgraspbench"
    """DexGraspBench's own test: pregrasp -> grasp -> squeeze in interpolated target stairs, then 10 N/kg x mass
    along -x, +x, -y, +y, -z, +z in turn, gravity off, displacement from the object's pose before closing;
    use it with :meth:`ValidationConfig.preset` (``"dexgraspbench"``), which sets that benchmark's physics."""


class Backend(str, Enum):
    """Which MuJoCo implementation steps the worlds."""

    AUTO = "auto"
    """``mujoco-warp`` on CUDA devices, ``mujoco-cpu`` on the CPU."""
    MUJOCO_CPU = "mujoco-cpu"
    """MuJoCo's C library: one world per model, fastest on the CPU."""
    MUJOCO_WARP = "mujoco-warp"
    """MuJoCo Warp: all worlds of a model in one batch, on CUDA or (slowly) on the CPU."""


class SqueezeMode(str, Enum):
    """Where the finger targets of the closing come from."""

    PLANNED = "planned"
    """The grasp's own ``pregrasp_pose``, ``pregrasp_joints`` and ``squeeze_joints`` columns (the planner's,
    from its contacts): pregrasp -> grasp -> squeeze, the squeeze scaled by ``squeeze_gain``; grasps without
    those columns fall back to ``uniform``."""
    UNIFORM = "uniform"
    """Uniform margins: every closing joint opened by ``pregrasp_open`` and driven ``squeeze`` past the plan
    (shared over a finger's serial joints), straight from the pregrasp to the squeeze (this project's
    validator before the planner returned pregrasps and squeezes)."""


@dataclass(frozen=True, kw_only=True)
class ValidationConfig:
    """Settings of the physics validation; durations in seconds of simulated time."""

    protocol: Protocol | str = Protocol.PAPER
    """Protocol to run, ``"paper"`` or ``"six-direction"``. Default ``"paper"``."""
    dt: float = 0.002
    """Simulation time step [s]. Default 0.002."""
    pregrasp_open: float = 0.1
    """How far each closing joint starts opened from its planned value, toward ``hand.open_q``, never past
    it [rad or m]. Default 0.1."""
    squeeze: float = 0.15
    """How far past its planned value each closing joint is driven (squeeze margin), within the joint
    limits [rad or m]. Default 0.15."""
    squeeze_joints: tuple | None = None
    """Names of the joints that get the pre-grasp opening and the squeeze; None: every joint whose planned
    value differs from ``hand.open_q`` except the hand's spread-like joints (``hand.spread_joint``, when the
    hand has it): squeezing the Barrett spread turns fingers 1 and 2 sideways off the object. Default None."""
    close_duration: float = 0.5
    """Time over which the finger targets ramp from the pre-grasp to the squeeze configuration [s]. Default 0.5."""
    settle_duration: float = 0.25
    """Time the closed hand settles before the test forces start [s]. Default 0.25."""
    support_frequency: float = 5.0
    """Natural frequency of a critically damped spring-damper that holds the weightless object at its start
    pose while the fingers close, standing in for the support (a table, the other hand) a real object has
    then; it fades out linearly over ``settle_duration``, before any check, so only the grasp holds the
    object from then on [Hz]. Without it the first finger to touch pushes the free object away before the
    others arrive. 0 turns it off. Default 5."""
    lift_distance: float = 0.2
    """Lift of the hand against gravity, protocol ``paper`` [m]. Default 0.2."""
    lift_duration: float = 1.0
    """Duration of the lift (smooth start and stop) [s]. Default 1.0."""
    hold_duration: float = 3.0
    """Hold after the lift, protocol ``paper`` [s]. Default 3.0."""
    shake_duration: float = 1.0
    """Time with gravity re-directed at random, protocol ``paper`` [s]. Default 1.0."""
    close_max_translation: float = 0.02
    """Largest accepted displacement of the object's centre of mass relative to the hand from its planned
    pose once the hand has closed (both protocols): the simulated grasp must still be the planned one [m].
    Default 0.02."""
    close_max_rotation: float = 15.0
    """Largest accepted rotation of the object relative to the hand from its planned pose once the hand has
    closed [deg]. Default 15."""
    max_translation: float = 0.02
    """Largest accepted displacement of the object's centre of mass relative to the hand, from where the
    closed hand held it, after the lift, the hold and the shake, protocol ``paper`` [m]. Default 0.02."""
    max_rotation: float = 15.0
    """Largest accepted rotation of the object relative to the hand, from where the closed hand held it,
    protocol ``paper`` [deg]. Default 15."""
    force_per_mass: float = 98.1
    """External force per object mass, protocol ``six-direction`` [N/kg]. Default 98.1 = 10 x g, the
    issue's 10 x mass x g; DexGraspBench's code applies ``10 * direction * obj_mass`` (10 N/kg, about 1 g)."""
    force_duration: float = 1.0
    """Time each external force acts, protocol ``six-direction`` [s]. Default 1.0."""
    force_max_translation: float = 0.05
    """Largest accepted displacement under each force, from where the closed hand held the object,
    protocol ``six-direction`` [m]. Default 0.05."""
    force_max_rotation: float = 15.0
    """Largest accepted rotation under each force, protocol ``six-direction`` [deg]. Default 15."""
    gravity: float = 9.81
    """Gravitational acceleration [m/s^2]. Default 9.81."""
    density: float = 500.0
    """Object density [kg/m^3], used when ``object_mass`` is None. Default 500."""
    object_mass: float | None = None
    """Object mass [kg]; overrides ``density``. Default None."""
    mu: float = 0.5
    """Coulomb friction coefficient of every hand and object shape (the epsilon metric's mu). Default 0.5."""
    joint_ke: float = 50.0
    """PD stiffness of the actuated hand joints [N m/rad]. Default 50. Prismatic joints get this (and
    ``joint_kd``, ``joint_armature``) over the square of their ``Hand.drive_arm``, ``joint_effort`` over it,
    and the ``pregrasp_open`` and ``squeeze`` margins times it: driven like a fingertip that far out."""
    joint_kd: float = 2.0
    """PD damping of the actuated hand joints [N m s/rad or N s/m]. Default 2."""
    joint_effort: float | None = 1.0
    """Most torque (force) each finger drive exerts, P and D together [N m or N]; bounds the squeeze: an
    unbounded 50 N m/rad drive 0.25 rad past contact presses a finger link with 100+ N and shoves the object.
    None: unbounded. Default 1 (about 15 N at a 7 cm fingertip)."""
    joint_armature: float = 0.01
    """Armature (reflected rotor inertia) of every moving hand joint [kg m^2 or kg]; keeps the PD
    drives stable at ``dt``. Default 0.01; ``dexgraspbench`` 0.001: with that preset's kp 5 and kd 0.1 drives,
    0.01 leaves them underdamped (damping ratio 0.2: the fingers overshoot each target stair by about half and
    shove the object while they close), 0.001 damps them at 0.7 or more. DexGraspBench's hand files set none,
    but with none the light links of URDF-primitive hands (the bundled SVH's 1e-6 kg m^2 phalanges, the
    parallel jaw's 15 g fingers) shoved the object more, not less (``bench/NOTES.md``, session 25)."""
    wrist_ke: float = 2.0e4
    """PD stiffness of the wrist about its prescribed position (the target follows the lift) [N/m].
    Default 2e4."""
    wrist_kd: float = 0.0
    """PD damping of the wrist [N s/m]. Default 0: MuJoCo's position actuator damps the absolute velocity
    (not the error to the prescribed one), so any damping brakes the lifting hand every step; with 500 it
    jolted planned grasps loose at the lift (0/12 held on an apple, against 10/12 without)."""
    wrist_armature_ratio: float = 1.0e4
    """Armature of the wrist's three prescribed DOFs as a multiple of the hand's and the object's mass together
    [1] (Newton's ``KINEMATIC_LOCK_INERTIA_RATIO`` for kinematic roots). The protocol sets the wrist's position
    and velocity before every step, but within a step MuJoCo moves it as a body of the hand's own mass: under a
    steady push the contact solve carried the light hand along with the object, the next reset stopped the
    hand and not the object, and the object slid through a grasp whose contacts were nowhere near slipping
    (Allegro on the YCB apple, ``dexgraspbench``: 8.4 mm/s at every contact, friction at 0.1-0.5 of its cone;
    bench/NOTES.md, session 23). Locked this way the hand cannot be moved by its contacts during a step, as a
    mocap-welded hand (DexGraspBench) or a robot arm cannot. 0 = the hand's own inertia only. Default 1e4."""
    object_collision: str = "coacd"
    """How MuJoCo sees the object: ``"coacd"``, a union of convex parts from CoACD's convex decomposition
    (package ``coacd``), or ``"convex_hull"``, the mesh's convex hull (what MuJoCo makes of any mesh). A
    hull fills concavities (a bottle's neck, a mug's inside) and overlaps hands that grasp there.
    Default ``"coacd"``."""
    coacd_threshold: float = 0.03
    """CoACD concavity threshold (lower: more, tighter parts) [relative to the object's size]. Default
    0.03 (37 parts, surface at most 2.7 mm outside the YCB mustard bottle; 0.05: 24 parts, 4.6 mm)."""
    object_hull_vertices: int = 64
    """Most vertices of each convex hull MuJoCo builds for the object (Newton's default). Default 64;
    ``dexgraspbench`` 4096, the full hull of every convex part (the benchmark leaves MuJoCo's no-limit default)."""
    hand_hull_vertices: int = 4096
    """Most vertices of the convex hull MuJoCo builds for each hand link mesh. Default 4096, the full hull of
    every shared hand's links (MuJoCo's own default and DexGraspBench's: no limit). Newton's default, 64,
    keeps a subset of the hull's vertices, so the simulated link lies inside the real one: up to 1.3-4.4 mm
    (0.6-2.2 mm at the 90th percentile of the hull's vertices) on the Schunk SVH's finger links."""
    backend: Backend | str = Backend.AUTO
    """MuJoCo implementation (:class:`Backend`). Default ``"auto"``."""
    contact_timeconst: float = 0.004
    """MuJoCo contact time constant (solref[0], damping ratio 1) of hand and object shapes [s]; raised to
    2 x dt when smaller (MuJoCo's stability limit). Default 0.004: with MuJoCo's 0.02 the soft contacts let
    held objects creep out during the 3 s hold (planned Barrett grasps on the YCB mustard bottle: 8/32 held
    at 0.02, 18/32 at 0.008, 21/32 at 0.004; measured before ``wrist_armature_ratio`` locked the wrist, whose
    absence made every soft contact creep)."""
    iterations: int = 100
    """MuJoCo solver iterations. Default 100."""
    ls_iterations: int = 50
    """MuJoCo line-search iterations. Default 50."""
    cone: str = "elliptic"
    """Friction cone, ``"elliptic"`` or ``"pyramidal"``. Default ``"elliptic"``."""
    impratio: float = 10.0
    """MuJoCo frictional-to-normal impedance ratio (higher: less slip). Default 10."""
    nconmax: int | None = 96
    """Contact capacity per world of MuJoCo Warp (None: Newton's estimate). Default 96."""
    njmax: int | None = 384
    """Constraint-row capacity per world of MuJoCo Warp (None: Newton's estimate, which overflowed at 64
    rows for the bundled hands on CUDA). Default 384. A batch of worlds that overflows either capacity is
    simulated again with both doubled (``warpgrasp.sim.validator.OVERFLOW_GROWTHS`` times at most, then a
    warning): what does not fit would be dropped."""
    multiccd: bool = True
    """Up to 4 contact points per convex pair instead of 1 (MuJoCo multi-CCD), so flat faces do not pivot on
    a single point. Default True."""
    max_worlds: int | None = None
    """Most worlds per Newton model (``mujoco-cpu`` always uses 1); None: 64 for ``mujoco-warp`` on the CPU,
    on CUDA all (up to 1,024) or a device-memory estimate. Larger batches are split. Default None."""
    simulate_invalid: bool = False
    """Also simulate grasps marked invalid by the planner. Default False."""
    seed: int = 0
    """Seed of the random gravity directions, mixed with each grasp's own values so a grasp's direction
    does not depend on its position in the batch. Default 0."""
    squeeze_mode: SqueezeMode | str = SqueezeMode.PLANNED
    """Finger targets of the closing (:class:`SqueezeMode`): the grasp's planned pregrasp and squeeze, or
    uniform margins. Default ``"planned"``."""
    squeeze_gain: float = 0.3
    """Factor on the planned squeeze's deflection from the grasp (``planned`` mode): how hard it presses. The
    planned deflection exerts the planned torques with drives as stiff as ``PlannerConfig.squeeze_stiffness``
    (5 N m/rad, the ``dexgraspbench`` preset's, which drives to the squeeze as returned: gain 1); this project's
    50 N m/rad drives exert 10x the planned torque per unit of gain within ``joint_effort``. Default 0.3 (3x the
    planned torques, the most loaded joints at the limit): with the wrist locked it holds as much as 1 and shoves
    far less, and 0.1 (the planned torques) holds less (every shared and bundled hand, 12 dev objects x 8 starts,
    paper protocol, 409 valid grasps, held at 0.1 / 0.3 / 1: 174 / 247 / 237, median closing shift 0.7 / 1.3 /
    3.6 mm; bench/NOTES.md, session 23)."""
    mu_torsional: float = 0.0
    """Torsional (soft-finger) friction of every shape [m]: the largest torque about a contact normal per unit
    normal force. Above 0, contacts get MuJoCo condim 4. Default 0 (condim 3)."""
    object_contact_timeconst: float | None = None
    """Contact time constant of the object's shapes [s]; MuJoCo mixes each pair's solref from both shapes.
    None: ``contact_timeconst``. Default None."""
    hand_solimp: tuple | None = None
    """MuJoCo solimp (dmin, dmax, width[, midpoint, power]) of the hand's shapes; None: MuJoCo's default
    (0.9, 0.95, 0.001, 0.5, 2). Default None."""
    noslip_iterations: int = 0
    """MuJoCo no-slip solver iterations after the main solver (removes creep of frictional contacts). Default 0."""
    target_stairs: int = 0
    """Finger targets of a closing segment advance in this many equal stairs (DexGraspBench: 10 targets of 10
    steps each) instead of a smooth ramp; 0 = smooth. Default 0."""
    force_checks: int = 1
    """Displacement checks spread over each force segment (a failure at any of them fails the grasp). Default 1."""
    stop_early: bool = True
    """Stop simulating a grasp once it has failed: a model whose worlds have all failed a check stops, and
    with one world per model (C MuJoCo) a six-direction grasp's remaining directions are skipped once one
    failed. What was not simulated is NaN in the phase columns; verdicts are the same. Default True."""
    max_start_penetration: float | None = None
    """Grasps whose hand at the pregrasp penetrates the object (or the object a link) deeper than this fail
    before simulation (phase ``start``) [m]; None: not checked. Default None."""

    def __post_init__(self):
        object.__setattr__(self, "protocol", Protocol(self.protocol))
        object.__setattr__(self, "backend", Backend(self.backend))
        object.__setattr__(self, "squeeze_mode", SqueezeMode(self.squeeze_mode))
        if self.hand_solimp is not None:
            solimp = tuple(float(v) for v in self.hand_solimp)
            if len(solimp) not in (3, 5) or not (0 < solimp[0] <= solimp[1] < 1 and solimp[2] > 0):
                raise ValueError("ValidationConfig.hand_solimp must be (dmin, dmax, width[, midpoint, power]) with "
                                 f"0 < dmin <= dmax < 1 and width > 0, got {self.hand_solimp!r}")
            object.__setattr__(self, "hand_solimp", solimp + (0.5, 2.0)[len(solimp) - 3:])
        for name in ("noslip_iterations", "target_stairs"):
            if not (isinstance(getattr(self, name), int) and getattr(self, name) >= 0):
                raise ValueError(f"ValidationConfig.{name} must be an integer >= 0, got {getattr(self, name)!r}")
        if not (isinstance(self.force_checks, int) and self.force_checks >= 1):
            raise ValueError(f"ValidationConfig.force_checks must be an integer >= 1, got {self.force_checks!r}")
        for name in ("max_start_penetration", "object_contact_timeconst"):
            if getattr(self, name) is not None and not getattr(self, name) > 0:
                raise ValueError(f"ValidationConfig.{name} must be > 0 or None, got {getattr(self, name)!r}")
        positive = ("dt", "close_duration", "lift_duration", "close_max_translation", "close_max_rotation",
                    "max_translation", "max_rotation", "force_duration",
                    "force_max_translation", "force_max_rotation", "density", "mu", "joint_ke", "iterations")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"ValidationConfig.{name} must be > 0, got {getattr(self, name)!r}")
        nonneg = ("pregrasp_open", "squeeze", "settle_duration", "lift_distance", "hold_duration", "shake_duration",
                  "force_per_mass", "gravity", "support_frequency", "joint_kd", "joint_armature", "wrist_ke",
                  "wrist_kd", "ls_iterations", "mu_torsional", "squeeze_gain", "wrist_armature_ratio")
        for name in nonneg:
            if not getattr(self, name) >= 0:
                raise ValueError(f"ValidationConfig.{name} must be >= 0, got {getattr(self, name)!r}")
        if self.joint_effort is not None and not self.joint_effort > 0:
            raise ValueError(f"ValidationConfig.joint_effort must be > 0 or None, got {self.joint_effort!r}")
        if self.object_mass is not None and not self.object_mass > 0:
            raise ValueError(f"ValidationConfig.object_mass must be > 0 or None, got {self.object_mass!r}")
        if self.max_worlds is not None and self.max_worlds < 1:
            raise ValueError(f"ValidationConfig.max_worlds must be >= 1 or None, got {self.max_worlds!r}")
        if self.squeeze_joints is not None:
            object.__setattr__(self, "squeeze_joints", tuple(str(n) for n in self.squeeze_joints))
        if self.cone not in ("elliptic", "pyramidal"):
            raise ValueError(f"ValidationConfig.cone must be 'elliptic' or 'pyramidal', got {self.cone!r}")
        if self.object_collision not in ("coacd", "convex_hull"):
            raise ValueError("ValidationConfig.object_collision must be 'coacd' or 'convex_hull', "
                             f"got {self.object_collision!r}")
        if not 0 < self.coacd_threshold <= 1:
            raise ValueError(f"ValidationConfig.coacd_threshold must be in (0, 1], got {self.coacd_threshold!r}")
        for name in ("object_hull_vertices", "hand_hull_vertices"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 4:
                raise ValueError(f"ValidationConfig.{name} must be an integer >= 4, got {value!r}")

    @classmethod
    def preset(cls, name: str | Protocol, **overrides) -> ValidationConfig:
        """The settings of a named protocol (:data:`PRESETS`), with ``overrides`` on top.

        ``"paper"`` and ``"six-direction"`` are this project's defaults for those protocols; ``"dexgraspbench"``
        is DexGraspBench's evaluation as its source sets it (see :data:`PRESETS`).
        """
        key = Protocol(name).value if not isinstance(name, Protocol) else name.value
        return cls(**{**PRESETS[key], **overrides})

    def to_dict(self) -> dict:
        """JSON-ready copy of the fields."""
        d = asdict(self)
        d["protocol"], d["backend"] = self.protocol.value, self.backend.value
        d["squeeze_mode"] = self.squeeze_mode.value
        return d


PRESETS = {
    "paper": {"protocol": "paper"},
    "six-direction": {"protocol": "six-direction"},
    # DexGraspBench's MuJoCo evaluation (src/util/hand_util.py, src/task/eval_func/fc_mocap.py,
    # config/task/eval.yaml; see shared/notes/holding.md). Where this simulator differs: the wrist is prescribed
    # (DexGraspBench welds a free root to a mocap body, slightly compliant), the finger drives are PD position
    # drives with kd 0.1 standing in for the hand files' joint damping 0.1 and an armature of 0.001 where the
    # hand files set none (see ValidationConfig.joint_armature), the start penetration is measured
    # on the meshes (warpgrasp.metrics.penetration) instead of MuJoCo's contact depths, and the object's shapes
    # keep MuJoCo's default solref/solimp (DexGraspBench sets only the hand's). Any of these makes holding harder
    # here, not easier, except the compliance of the weld and the armature (without one, the closings of light
    # URDF-primitive hands shoved the object more here: bench/NOTES.md, session 25).
    "dexgraspbench": {
        "protocol": "dexgraspbench",
        "squeeze_gain": 1.0,  # the squeeze as returned, at the drives' stiffness the planner assumed (kp 5)
        "dt": 0.004,
        "cone": "elliptic",
        "impratio": 10.0,
        "noslip_iterations": 2,
        "mu": 0.6,
        "mu_torsional": 0.02,
        "contact_timeconst": 0.005,
        "object_contact_timeconst": 0.02,
        "hand_solimp": (0.5, 0.99, 1e-4),
        "joint_ke": 5.0,
        "joint_kd": 0.1,
        "joint_effort": None,
        "joint_armature": 0.001,  # the hand files set none; see joint_armature
        "object_hull_vertices": 4096,  # MuJoCo's no-limit default, as DexGraspBench loads the convex parts
        "object_mass": 0.1,
        "close_duration": 0.8,  # 10 stairs x 10 steps pregrasp -> grasp, the same grasp -> squeeze
        "settle_duration": 0.0,
        "support_frequency": 0.0,
        "target_stairs": 10,
        "force_per_mass": 10.0,
        "force_duration": 2.0,  # 10 x 50 steps
        "force_checks": 10,
        "force_max_translation": 0.05,
        "force_max_rotation": 15.0,
        "close_max_translation": 0.05,
        "close_max_rotation": 15.0,
        "max_start_penetration": 0.01,
    },
}
"""Settings of each named protocol, for :meth:`ValidationConfig.preset`."""
