"""Settings of the physics validation (:class:`ValidationConfig`) and its enums; see
:mod:`warpgrasp.sim` for the protocols they drive. Durations are seconds of simulated time."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from enum import Enum

__all__ = ["Protocol", "Backend", "ValidationConfig"]


class Protocol(str, Enum):
    """Validation protocol."""

    PAPER = "paper"
    """Close, lift 20 cm, hold 3 s, 1 s of randomly re-directed gravity (DiPGrasp)."""
    SIX_DIRECTION = "six-direction"
    """Close, then an external force along each of +-x, +-y, +-z, gravity off (DexGraspBench)."""


class Backend(str, Enum):
    """Which MuJoCo implementation steps the worlds."""

    AUTO = "auto"
    """``mujoco-warp`` on CUDA devices, ``mujoco-cpu`` on the CPU."""
    MUJOCO_CPU = "mujoco-cpu"
    """MuJoCo's C library: one world per model, fastest on the CPU."""
    MUJOCO_WARP = "mujoco-warp"
    """MuJoCo Warp: all worlds of a model in one batch, on CUDA or (slowly) on the CPU."""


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
    """PD stiffness of the actuated hand joints [N m/rad or N/m]. Default 50."""
    joint_kd: float = 2.0
    """PD damping of the actuated hand joints [N m s/rad or N s/m]. Default 2."""
    joint_effort: float | None = 1.0
    """Most torque (force) each finger drive exerts, P and D together [N m or N]; bounds the squeeze: an
    unbounded 50 N m/rad drive 0.25 rad past contact presses a finger link with 100+ N and shoves the object.
    None: unbounded. Default 1 (about 15 N at a 7 cm fingertip)."""
    joint_armature: float = 0.01
    """Armature (reflected rotor inertia) of every moving hand joint [kg m^2 or kg]; keeps the PD
    drives stable at ``dt``. Default 0.01."""
    wrist_ke: float = 2.0e4
    """PD stiffness of the wrist about its prescribed position (the target follows the lift) [N/m].
    Default 2e4."""
    wrist_kd: float = 0.0
    """PD damping of the wrist [N s/m]. Default 0: MuJoCo's position actuator damps the absolute velocity
    (not the error to the prescribed one), so any damping brakes the lifting hand every step; with 500 it
    jolted planned grasps loose at the lift (0/12 held on an apple, against 10/12 without)."""
    object_collision: str = "coacd"
    """How MuJoCo sees the object: ``"coacd"``, a union of convex parts from CoACD's convex decomposition
    (package ``coacd``), or ``"convex_hull"``, the mesh's convex hull (what MuJoCo makes of any mesh). A
    hull fills concavities (a bottle's neck, a mug's inside) and overlaps hands that grasp there.
    Default ``"coacd"``."""
    coacd_threshold: float = 0.03
    """CoACD concavity threshold (lower: more, tighter parts) [relative to the object's size]. Default
    0.03 (37 parts, surface at most 2.7 mm outside the YCB mustard bottle; 0.05: 24 parts, 4.6 mm)."""
    object_hull_vertices: int = 64
    """Most vertices of each convex hull MuJoCo builds for the object (Newton's default). Default 64."""
    backend: Backend | str = Backend.AUTO
    """MuJoCo implementation (:class:`Backend`). Default ``"auto"``."""
    contact_timeconst: float = 0.004
    """MuJoCo contact time constant (solref[0], damping ratio 1) of hand and object shapes [s]; raised to
    2 x dt when smaller (MuJoCo's stability limit). Default 0.004: with MuJoCo's 0.02 the soft contacts let
    held objects creep out during the 3 s hold (planned Barrett grasps on the YCB mustard bottle: 8/32 held
    at 0.02, 18/32 at 0.008, 21/32 at 0.004)."""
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
    rows for the bundled hands on CUDA). Default 384."""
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

    def __post_init__(self):
        object.__setattr__(self, "protocol", Protocol(self.protocol))
        object.__setattr__(self, "backend", Backend(self.backend))
        positive = ("dt", "close_duration", "lift_duration", "close_max_translation", "close_max_rotation",
                    "max_translation", "max_rotation", "force_duration",
                    "force_max_translation", "force_max_rotation", "density", "mu", "joint_ke", "iterations")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"ValidationConfig.{name} must be > 0, got {getattr(self, name)!r}")
        nonneg = ("pregrasp_open", "squeeze", "settle_duration", "lift_distance", "hold_duration", "shake_duration",
                  "force_per_mass", "gravity", "support_frequency", "joint_kd", "joint_armature", "wrist_ke",
                  "wrist_kd", "ls_iterations")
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
        if self.object_hull_vertices < 4:
            raise ValueError(f"ValidationConfig.object_hull_vertices must be >= 4, got {self.object_hull_vertices!r}")

    def to_dict(self) -> dict:
        """JSON-ready copy of the fields."""
        d = asdict(self)
        d["protocol"], d["backend"] = self.protocol.value, self.backend.value
        return d
