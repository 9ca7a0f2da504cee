"""Newton scene of the physics validation: one hand and one free object per world.

Every world is built in the hand's frame: the URDF root link sits at the origin on a translation-only D6 wrist
joint (3 prismatic DOFs, rotation locked by the joint itself, translation by a large armature within a step:
:func:`lock_wrist`) whose coordinates the protocol prescribes every step. The object is a free body placed at the
inverse of the grasp's wrist pose. Model gravity is zero; gravity acts on the object only, as an external force
whose direction per world is the object frame's -z rotated into the hand frame (see ``warpgrasp.sim``). So all
worlds share one structure, which MuJoCo Warp requires, and differ only in their initial state and drive tables.

Contacts are MuJoCo's own: hand shapes share one negative collision group (they never touch each other,
only the object), the contact gap is 0 (MuJoCo's default; Newton's 0.1 m detection gap changes MuJoCo's
contact set), and the URDF's passive joint damping and friction are dropped in favour of the PD drives.

Used by :mod:`warpgrasp.sim`; nothing here is public API.
"""

from __future__ import annotations

import tempfile
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import coacd
import numpy as np
import trimesh

from ..hand import cache
from ..hand.model import HandConfig
from ..urdf import resolve_mesh_path
from .surroundings import add_surroundings

_UNBOUNDED_EFFORT = 1.0e6  # drive limit standing for "none" [N m or N]

__all__ = ["SceneLayout", "collision_mesh", "collision_urdf", "build_template", "object_mass_properties"]


@dataclass
class SceneLayout:
    """Index layout of one world of the validation model (the same in every world).

    Attributes:
        hand_coord_names: (C,) names of the hand's moving joints (actuated and mimic) as in the URDF.
        hand_coord: (C,) int32 coordinate index of each within a world (equal to its DOF index).
        hand_driven: (C,) int32 1 for actuated joints (PD drive), 0 for mimic followers.
        actuated_index: (C,) int32 column of each coordinate in ``hand.joint_names``; for a mimic follower
            the column of its leader.
        mimic_coeffs: (C, 2) float32 (offset, multiplier): value = offset + multiplier * leader value,
            (0, 1) for actuated joints.
        lower, upper: (C,) float32 joint limits [rad or m].
        wrist_coord, wrist_dof: first wrist coordinate / DOF within a world.
        root_body: hand root body index within a world.
        obj_body: object body index within a world.
        obj_coord: first of the object's 7 free-joint coordinates within a world.
        obj_mass: object mass [kg].
        obj_com: (3,) object centre of mass in the object frame [m].
        surroundings: the static obstacles of a scene validation
            (:class:`~warpgrasp.sim.surroundings.SurroundingsLayout`), None without.
    """

    hand_coord_names: list
    hand_coord: np.ndarray
    hand_driven: np.ndarray
    actuated_index: np.ndarray
    mimic_coeffs: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    wrist_coord: int
    wrist_dof: int
    root_body: int
    obj_body: int
    obj_coord: int
    obj_mass: float
    obj_com: np.ndarray
    surroundings: object = None

    def hand_coordinates(self, q_actuated: np.ndarray) -> np.ndarray:
        """All moving hand coordinates from the actuated ones, mimic couplings applied.

        Args:
            q_actuated: (G, J) values in ``hand.joint_names`` order [rad or m].

        Returns:
            (G, C) float32 values in ``hand_coord_names`` order.
        """
        q = np.asarray(q_actuated, np.float32)[:, self.actuated_index]
        return self.mimic_coeffs[:, 0] + self.mimic_coeffs[:, 1] * q


def collision_mesh(obj):
    """The object's collision mesh as a :class:`trimesh.Trimesh` in the object frame.

    Args:
        obj: a ``trimesh.Trimesh``, a mesh file path, or an object with ``mesh`` (Trimesh or None) and
            ``points`` (N, 3) attributes, such as :class:`warpgrasp.object.ObjectCloud`.

    Returns:
        The mesh. A cloud without a mesh gets the convex hull of its points, with a warning.

    Raises:
        ValueError: unsupported input or an empty mesh.
    """
    if isinstance(obj, (str, Path)):
        mesh = trimesh.load(str(obj), force="mesh")
    elif isinstance(obj, trimesh.Trimesh):
        mesh = obj
    elif hasattr(obj, "points"):
        mesh = getattr(obj, "mesh", None)
        if mesh is None:
            warnings.warn(
                "object cloud has no mesh: validating against the convex hull of its points",
                UserWarning,
                stacklevel=3,
            )
            mesh = trimesh.convex.convex_hull(np.asarray(obj.points, np.float64))
    else:
        raise ValueError(f"obj must be a trimesh.Trimesh, a mesh path or an ObjectCloud, got {type(obj).__name__}")
    if len(mesh.faces) == 0:
        raise ValueError("obj: collision mesh has no faces")
    return mesh


def object_mass_properties(mesh, density: float, mass: float | None):
    """Mass [kg], centre of mass (3,) [m] and inertia about it (3, 3) [kg m^2] of a solid object.

    A watertight mesh is integrated as is; any other mesh as its convex hull (MuJoCo collides with the
    hull anyway). ``mass`` overrides ``density`` when given; the inertia is scaled to match.
    """
    solid = mesh if mesh.is_watertight and mesh.volume > 0 else mesh.convex_hull
    volume = float(solid.volume)
    if not volume > 0:
        raise ValueError("obj: collision mesh encloses no volume")
    rho = float(mass) / volume if mass is not None else float(density)
    return rho * volume, np.asarray(solid.center_mass, np.float64), rho * np.asarray(solid.moment_inertia)


def collision_urdf(urdf_path, out_dir) -> Path:
    """A copy of a URDF without its ``<visual>`` elements, its mesh paths made absolute, in ``out_dir``.

    Visual shapes never touch anything in the simulation (density 0, no collision flags) but cost Newton's
    ``finalize`` and the MuJoCo conversion as much per world as a colliding shape: half the shapes of both
    bundled hands are visual. Mesh paths resolve as :func:`warpgrasp.urdf.resolve_mesh_path` resolves them
    for the planner (relative, ``file://`` and ``package://`` paths), so the copy loads from any folder.

    Args:
        urdf_path: the hand's URDF file.
        out_dir: an existing folder to write ``<stem>.collision.urdf`` into.

    Returns:
        The written file's path.

    Raises:
        ValueError: the file is not parseable URDF XML.
    """
    urdf_path = Path(urdf_path).resolve()
    try:
        tree = ET.parse(urdf_path)
    except ET.ParseError as exc:
        raise ValueError(f"{urdf_path}: not a readable URDF ({exc})") from None
    for link in tree.getroot().iter("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
    for mesh in tree.getroot().iter("mesh"):
        filename = mesh.get("filename")
        if filename:
            mesh.set("filename", str(resolve_mesh_path(filename, urdf_path).resolve()))
    out = Path(out_dir) / f"{urdf_path.stem}.collision.urdf"
    tree.write(out, encoding="utf-8", xml_declaration=True)
    return out


def _solref_gains(timeconst: float, dt: float) -> tuple[float, float]:
    """Newton's (ke, kd) for MuJoCo solref (timeconst, damping ratio 1): timeconst = 2 / kd and dampratio =
    kd / 2 / sqrt(ke); the time constant is raised to 2 x dt when smaller (MuJoCo's own stability limit)."""
    kd = 2.0 / max(timeconst, 2.0 * dt)
    return (kd / 2.0) ** 2, kd


def set_contact_properties(builder, hand_shapes: int, cfg) -> None:
    """Friction, contact stiffness and MuJoCo contact dimension of every shape of a one-world builder.

    Shapes ``[0, hand_shapes)`` are the hand's, the rest the object's. Every shape gets ``mu`` (and, with
    ``mu_torsional`` > 0, that torsional friction and MuJoCo condim 4); hand shapes get solref
    (``contact_timeconst``, 1) and, when set, ``hand_solimp``; object shapes solref
    (``object_contact_timeconst`` or ``contact_timeconst``, 1). MuJoCo mixes a contact's parameters from its
    two shapes. Contact stiffness matters: with MuJoCo's default 0.02 s light finger links sink a centimetre
    into the object under their PD squeeze, and the grip then slips at the lift.
    """
    hand_gains = _solref_gains(cfg.contact_timeconst, cfg.dt)
    obj_const = cfg.object_contact_timeconst if cfg.object_contact_timeconst is not None else cfg.contact_timeconst
    obj_gains = _solref_gains(obj_const, cfg.dt)
    attrs = builder.custom_attributes
    for s in range(len(builder.shape_material_mu)):
        hand = s < hand_shapes
        builder.shape_material_mu[s] = cfg.mu
        builder.shape_material_ke[s], builder.shape_material_kd[s] = hand_gains if hand else obj_gains
        if cfg.mu_torsional > 0:
            builder.shape_material_mu_torsional[s] = cfg.mu_torsional
            attrs["mujoco:condim"].values[s] = 4
        if hand and cfg.hand_solimp is not None:
            attrs["mujoco:geom_solimp"].values[s] = attrs["mujoco:geom_solimp"].dtype(*cfg.hand_solimp)


def lock_wrist(builder, wrist_joint: int, obj_body: int, ratio: float) -> None:
    """Armature on the prescribed wrist's DOFs: ``ratio`` times the mass of every body up to and including the
    object (the hand's and the object's), so within a MuJoCo step the contacts cannot move the hand, whose
    position and velocity the protocol resets between steps (``ValidationConfig.wrist_armature_ratio``)."""
    armature = ratio * float(np.sum(builder.body_mass[: obj_body + 1]))
    start = builder.joint_qd_start[wrist_joint]
    for d in range(start, start + 3):
        builder.joint_armature[d] = armature


def build_template(hand, mesh, cfg, scene=None):
    """One world: the hand on its prescribed wrist joint plus the free object (and, with a ``scene`` that has
    a table or neighbours, those as static shapes, posed per world later).

    Args:
        hand: object with ``urdf_path`` and ``joint_names`` (actuated joints, URDF order).
        mesh: the object's collision mesh (``trimesh.Trimesh``) in the object frame.
        cfg: a :class:`warpgrasp.sim.validator.ValidationConfig`.
        scene: a :class:`~warpgrasp.sim.surroundings.ValidationScene` or None.

    Returns:
        (builder, layout): a ``newton.ModelBuilder`` holding one world, and its :class:`SceneLayout`.

    Raises:
        ValueError: the URDF lacks one of ``hand.joint_names``.
    """
    import newton  # heavy (seconds to import), needed by the simulation only

    dof = newton.ModelBuilder.JointDofConfig
    builder = newton.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    # MuJoCo's own contacts: Newton's default detection gap (0.1 m) becomes MuJoCo's geom gap, which changes
    # which contacts the solver uses and let a frictional pinch creep out of the hand; MuJoCo's default is 0
    builder.rigid_gap = 0.0
    newton.solvers.SolverMuJoCo.register_custom_attributes(builder)
    wrist_axes = [
        dof(axis=axis, target_ke=cfg.wrist_ke, target_kd=cfg.wrist_kd, actuator_mode=newton.JointTargetMode.POSITION)
        for axis in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    ]
    with tempfile.TemporaryDirectory(prefix="warpgrasp-urdf-") as tmp:
        builder.add_urdf(
            str(collision_urdf(hand.urdf_path, tmp)),  # collision shapes only, from a file (absolute mesh paths)
            base_joint={"joint_type": newton.JointType.D6, "linear_axes": wrist_axes, "angular_axes": []},
            enable_self_collisions=True,  # no per-pair filters: the collision groups below keep the hand apart
            mesh_maxhullvert=cfg.hand_hull_vertices,
        )
    wrist_joint = 0
    root_body = builder.joint_child[wrist_joint]
    actuated = list(hand.joint_names)
    names, coords, driven, act_idx, coeffs, lower, upper = [], [], [], [], [], [], []
    label_to_joint = {label.rsplit("/", 1)[-1]: j for j, label in enumerate(builder.joint_label)}
    missing = [n for n in actuated if n not in label_to_joint]
    if missing:
        raise ValueError(f"hand.joint_names not in {hand.urdf_path}: {missing}")
    prismatic_arm = float(getattr(getattr(hand, "config", None), "prismatic_arm", HandConfig.prismatic_arm))
    for j, label in enumerate(builder.joint_label):
        if j == wrist_joint or builder.joint_type[j] not in (newton.JointType.REVOLUTE, newton.JointType.PRISMATIC):
            continue
        name = label.rsplit("/", 1)[-1]
        d = builder.joint_qd_start[j]
        leader = builder.joint_mimic_joint[j]
        # a prismatic joint is driven like a revolute joint's fingertip at the hand's prismatic_arm (Hand.drive_arm)
        arm = prismatic_arm if builder.joint_type[j] == newton.JointType.PRISMATIC else 1.0
        if name in actuated:
            act_idx.append(actuated.index(name))
            coeffs.append((0.0, 1.0))
            builder.joint_target_ke[d] = cfg.joint_ke / arm**2
            builder.joint_target_kd[d] = cfg.joint_kd / arm**2
            builder.joint_target_mode[d] = int(newton.JointTargetMode.POSITION)
            # unbounded: a limit far above any drive torque (a URDF's own effort, or its 0, would apply otherwise)
            effort = cfg.joint_effort / arm if cfg.joint_effort is not None else _UNBOUNDED_EFFORT
            builder.joint_effort_limit[d] = effort
            driven.append(1)
        elif leader >= 0:
            leader_name = builder.joint_label[leader].rsplit("/", 1)[-1]
            if leader_name not in actuated:
                raise ValueError(f"mimic joint {name} follows {leader_name}, which is not in hand.joint_names")
            act_idx.append(actuated.index(leader_name))
            coeffs.append(tuple(float(c) for c in builder.joint_mimic_coeffs[j]))
            builder.joint_target_ke[d] = 0.0
            builder.joint_target_kd[d] = 0.0
            builder.joint_target_mode[d] = int(newton.JointTargetMode.NONE)
            driven.append(0)
        else:
            raise ValueError(f"joint {name} of {hand.urdf_path} is neither actuated nor a mimic follower")
        builder.joint_armature[d] = cfg.joint_armature / arm**2
        builder.joint_damping[d] = 0.0  # URDF <dynamics> (e.g. 100 N m s/rad in bh282.urdf) would stall the PD
        builder.joint_friction[d] = 0.0
        names.append(name)
        coords.append(builder.joint_q_start[j])
        lower.append(builder.joint_limit_lower[d])
        upper.append(builder.joint_limit_upper[d])
    for s in range(len(builder.shape_material_mu)):
        # one negative group: hand shapes never collide with each other, only with the object (group 1). As
        # pair filters, the 2,000+ hand-hand exclusions of a 67-primitive hand defeat Newton's exact MuJoCo
        # contype/conaffinity compiler, whose fallback (graph colouring) launches a CPU kernel
        builder.shape_collision_group[s] = -1
    hand_shapes = len(builder.shape_material_mu)

    mass, com, inertia = object_mass_properties(mesh, cfg.density, cfg.object_mass)
    obj_body = builder.add_body(mass=mass, com=com.tolist(), inertia=inertia.tolist(), lock_inertia=True,
                                label="object")
    shape_cfg = newton.ModelBuilder.ShapeConfig(density=0.0, mu=cfg.mu, gap=0.0, collision_group=1)
    obj_shape = builder.add_shape_mesh(
        obj_body,
        mesh=newton.Mesh(np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.int32).ravel(),
                         maxhullvert=cfg.object_hull_vertices),
        cfg=shape_cfg,
        label="object_mesh",
    )
    if cfg.object_collision == "coacd":
        coacd.set_log_level("error")
        # MuJoCo collides a mesh as its convex hull: decompose a non-convex object into convex parts first
        # (should CoACD fail on a mesh, Newton warns and falls back to the hull: the run goes on)
        builder.approximate_meshes("coacd", shape_indices=[obj_shape], raise_on_failure=False,
                                   threshold=cfg.coacd_threshold, cache_dir=cache.coacd_cache_dir())
    surroundings = None
    if scene is not None and scene.has_obstacles:
        surroundings = add_surroundings(builder, scene, cfg, hand_shapes)
    set_contact_properties(builder, hand_shapes, cfg)  # obstacles get the object's contact settings
    lock_wrist(builder, wrist_joint, obj_body, cfg.wrist_armature_ratio)
    obj_joint = builder.joint_child.index(obj_body)
    layout = SceneLayout(
        hand_coord_names=names,
        hand_coord=np.asarray(coords, np.int32),
        hand_driven=np.asarray(driven, np.int32),
        actuated_index=np.asarray(act_idx, np.int32),
        mimic_coeffs=np.asarray(coeffs, np.float32).reshape(-1, 2),
        lower=np.asarray(lower, np.float32),
        upper=np.asarray(upper, np.float32),
        wrist_coord=int(builder.joint_q_start[wrist_joint]),
        wrist_dof=int(builder.joint_qd_start[wrist_joint]),
        root_body=int(root_body),
        obj_body=int(obj_body),
        obj_coord=int(builder.joint_q_start[obj_joint]),
        obj_mass=float(mass),
        obj_com=com.astype(np.float32),
        surroundings=surroundings,
    )
    return builder, layout
