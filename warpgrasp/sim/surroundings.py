"""Validation in a scene: the object on its table among its neighbours (used by :mod:`warpgrasp.sim`).

A :class:`ValidationScene` describes what surrounds the grasped object, in the object frame of the grasps:
the table (a box whose top face is the support plane) and the neighbouring objects at their poses. Both are
**static** collision shapes here (first version: a neighbour the hand pushes does not move; the table is fixed
anyway). With a table, the validator drops the paper protocol's support spring: gravity acts from the start
and the table carries the object until the hand lifts it along the table normal.

Every world is simulated in its own hand frame, so the obstacles stand at a different pose in each world:
the object-frame pose mapped through the inverse of that world's wrist pose. Newton keeps one transform per
static shape and world (``Model.shape_transform``); :class:`SceneContacts` writes them before each batch and
has the solver re-read them (MuJoCo Warp: per-world ``geom_pos``; C MuJoCo, one world per model: its
``mj_model.geom_pos``). It also watches every contact between a hand shape and an obstacle shape, every step:
the largest normal force [N] and penetration [m] per world, and the first step either passed the scene's
limit (``max_contact_force``, ``max_penetration``): a grasp whose hand hits the table or a neighbour fails in
phase ``collision``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh
import warp as wp

from .. import transforms as tf
from ..hand import cache
from ..kernels.scene_contacts import hand_obstacle_contacts_kernel

__all__ = ["SceneContacts", "SurroundingsLayout", "ValidationScene", "add_surroundings", "collision_verdicts"]

_NONE = np.iinfo(np.int32).max  # "no step yet" of the first-violation record


def _pose7(pose, what: str) -> np.ndarray:
    p = np.asarray(pose, np.float64).reshape(-1)
    if p.shape != (7,) or not np.isfinite(p).all() or not np.linalg.norm(p[3:]) > 1e-9:
        raise ValueError(f"ValidationScene: {what} must be a finite (7,) pose [x y z qx qy qz qw], got {pose!r}")
    return np.concatenate([p[:3], p[3:] / np.linalg.norm(p[3:])])


PLACEHOLDER_SPACING = 5.0  # [m] between the obstacles' placeholder frames (and from the origin) in the template

@dataclass(frozen=True)
class ValidationScene:
    """What surrounds the grasped object, in the object frame of the grasps.

    Attributes:
        up: (3,) unit vector against gravity [object frame]: gravity acts along -up, the hand lifts along +up.
            With a table it is the table normal (the z axis of ``table_pose``) and may be left None.
        table_pose: (7,) pose [x y z qx qy qz qw] of the table top's frame in the object frame (origin at the
            centre of the top face, z = the table normal), or None: no table.
        table_half_size: (2,) half side lengths of the table top [m]. Default (0.4, 0.4).
        table_thickness: thickness of the table box under its top face [m]. Default 0.02.
        obstacles: ((mesh, pose), ...) neighbouring objects: a ``trimesh.Trimesh`` in its own frame and its
            (7,) pose in the object frame. Decomposed like the object (``ValidationConfig.object_collision``).
        max_contact_force: a hand-obstacle contact pressing harder than this fails the grasp [N]. Default 1.
        max_penetration: a hand shape deeper than this in an obstacle fails the grasp [m]. Default 0.01.

    Raises:
        ValueError: neither ``up`` nor ``table_pose``, an ``up`` that is not the table normal, a malformed
            pose or mesh, or a non-positive size or limit.
    """

    up: np.ndarray | None = None
    table_pose: np.ndarray | None = None
    table_half_size: tuple = (0.4, 0.4)
    table_thickness: float = 0.02
    obstacles: tuple = field(default_factory=tuple)
    max_contact_force: float = 1.0
    max_penetration: float = 0.01

    def __post_init__(self):
        table = None if self.table_pose is None else _pose7(self.table_pose, "table_pose")
        normal = None if table is None else tf.quat_to_matrix(table[3:])[:, 2]
        up = self.up
        if up is None:
            if normal is None:
                raise ValueError("ValidationScene needs `up` (the direction against gravity) or a `table_pose`")
            up = normal
        up = np.asarray(up, np.float64).reshape(-1)
        if up.shape != (3,) or not np.isfinite(up).all() or not np.linalg.norm(up) > 1e-9:
            raise ValueError(f"ValidationScene.up must be a finite non-zero (3,) vector, got {self.up!r}")
        up = up / np.linalg.norm(up)
        if normal is not None and float(up @ normal) < 0.999:
            raise ValueError("ValidationScene.up must be the table normal (z axis of table_pose) when both are given")
        half = tuple(float(h) for h in np.asarray(self.table_half_size, np.float64).reshape(-1))
        if len(half) != 2 or not min(half) > 0 or not self.table_thickness > 0:
            raise ValueError("ValidationScene: table_half_size must be two sizes > 0 and table_thickness > 0 [m], "
                             f"got {self.table_half_size!r}, {self.table_thickness!r}")
        if not self.max_contact_force > 0 or not self.max_penetration > 0:
            raise ValueError("ValidationScene: max_contact_force [N] and max_penetration [m] must be > 0, got "
                             f"{self.max_contact_force!r}, {self.max_penetration!r}")
        obstacles = []
        for k, item in enumerate(self.obstacles):
            try:
                mesh, pose = item
            except (TypeError, ValueError):
                raise ValueError(f"ValidationScene.obstacles[{k}] must be a (mesh, pose) pair") from None
            if not (hasattr(mesh, "vertices") and hasattr(mesh, "faces")) or len(mesh.faces) == 0:
                raise ValueError(f"ValidationScene.obstacles[{k}]: the mesh must be a trimesh.Trimesh with faces")
            obstacles.append((mesh, _pose7(pose, f"obstacles[{k}] pose")))
        object.__setattr__(self, "up", up)
        object.__setattr__(self, "table_pose", table)
        object.__setattr__(self, "table_half_size", half)
        object.__setattr__(self, "obstacles", tuple(obstacles))

    @property
    def has_obstacles(self) -> bool:
        """Whether anything is simulated besides the hand and the object (a table or a neighbour)."""
        return self.table_pose is not None or len(self.obstacles) > 0

    def alone(self) -> ValidationScene:
        """The same object pose against gravity without the table and the neighbours (the paper protocol's
        support spring holds it while the fingers close): the object-only validation of the same poses."""
        return ValidationScene(up=self.up, max_contact_force=self.max_contact_force,
                               max_penetration=self.max_penetration)

    @classmethod
    def from_scene(cls, scene: dict, object_index: int, *, table: bool = True, neighbours: bool = True,
                   table_half_size: float | None = None, **limits) -> ValidationScene:
        """The surroundings of object ``object_index`` of a ``warpgrasp scenes`` scene, in that object's frame.

        Args:
            scene: a :func:`warpgrasp.data.scenes.load_scene` dict: ``object_poses`` (N, 7) object -> scene frame
                and either ``meshes`` (N trimesh, object frames) or ``object_meshes`` (N paths); the table top
                is the plane z = ``table_height`` (default 0) of the scene frame, normal +z.
            object_index: the grasped object.
            table: include the table. neighbours: include the other objects.
            table_half_size: half side of the square table [m] (default: the scene's setting, else 0.4).
            **limits: ``max_contact_force`` / ``max_penetration``.

        Raises:
            ValueError: ``object_index`` out of range.
        """
        poses = np.asarray(scene["object_poses"], np.float64).reshape(-1, 7)
        if not 0 <= int(object_index) < len(poses):
            raise ValueError(f"object_index {object_index} out of range: the scene has {len(poses)} objects")
        T_inv = np.linalg.inv(tf.pose_to_matrix(poses[object_index]))
        if table_half_size is None:
            settings = (scene.get("meta") or {}).get("settings", {}) if isinstance(scene.get("meta"), dict) else {}
            table_half_size = float(settings.get("table_half_size", 0.4))
        table_pose = None
        if table:
            T_table = np.eye(4)
            T_table[2, 3] = float(np.asarray(scene.get("table_height", 0.0)))
            table_pose = tf.matrix_to_pose(T_inv @ T_table)
        obstacles = []
        if neighbours:
            meshes = scene.get("meshes")
            if meshes is None:
                meshes = [trimesh.load(str(p), force="mesh") for p in scene["object_meshes"]]
            obstacles = [(meshes[j], tf.matrix_to_pose(T_inv @ tf.pose_to_matrix(poses[j])))
                         for j in range(len(poses)) if j != int(object_index)]
        up = T_inv[:3, :3] @ np.array([0.0, 0.0, 1.0])
        return cls(up=up, table_pose=table_pose, table_half_size=(table_half_size, table_half_size),
                   obstacles=tuple(obstacles), **limits)


@dataclass
class SurroundingsLayout:
    """Where the obstacles sit in one world of the validation model (the same in every world).

    Attributes:
        shapes: (P,) int32 template shape index of every obstacle part (the table box, each neighbour's convex
            parts).
        owner: (P,) int32 which obstacle each part belongs to: 0 the table (when there is one), then the
            neighbours in ``ValidationScene.obstacles`` order.
        local: (P, 4, 4) each part's transform in its obstacle's frame.
        poses: (O, 4, 4) each obstacle's pose in the object frame (the table box: centred under the top face).
        hand_shapes: template shapes [0, hand_shapes) are the hand's.
    """

    shapes: np.ndarray
    owner: np.ndarray
    local: np.ndarray
    poses: np.ndarray
    hand_shapes: int


def add_surroundings(builder, scene: ValidationScene, cfg, hand_shapes: int) -> SurroundingsLayout:
    """Add the table and the neighbours of ``scene`` to a one-world builder as static shapes (body -1) in the
    object's collision group, each neighbour as convex parts when ``cfg.object_collision`` is ``"coacd"``.
    Their transforms here are placeholders, each obstacle ``PLACEHOLDER_SPACING`` away from the origin and from
    the others, so the model's first forward pass (MuJoCo's, at the template's pose) sees no contact with them
    (at the origin a neighbour's many convex parts inside the hand overflowed C MuJoCo's arena):
    :meth:`SceneContacts.place` sets them per world."""
    import newton  # heavy (seconds to import), needed by the simulation only

    shape_cfg = newton.ModelBuilder.ShapeConfig(density=0.0, mu=cfg.mu, gap=0.0, collision_group=1)
    poses, labels = [], []

    def placeholder(o: int) -> np.ndarray:  # obstacle o's frame while the template is built
        T = np.eye(4)
        T[:3, 3] = (PLACEHOLDER_SPACING * (o + 1), 0.0, -PLACEHOLDER_SPACING)
        return T

    if scene.table_pose is not None:
        hx, hy = scene.table_half_size
        hz = 0.5 * scene.table_thickness
        builder.add_shape_box(-1, xform=wp.transform(wp.vec3(*placeholder(0)[:3, 3]), wp.quat_identity()), hx=hx,
                              hy=hy, hz=hz, cfg=shape_cfg, label="scene_table")
        T = tf.pose_to_matrix(scene.table_pose)
        centre = np.eye(4)
        centre[2, 3] = -hz  # the box's centre lies half its thickness under the top face
        poses.append(T @ centre)
        labels.append("scene_table")
    meshes = []
    for k, (mesh, pose) in enumerate(scene.obstacles):
        label = f"scene_obstacle_{k}"
        s = builder.add_shape_mesh(-1, xform=wp.transform(wp.vec3(*placeholder(len(labels))[:3, 3]),
                                                          wp.quat_identity()), cfg=shape_cfg, label=label,
                                   mesh=newton.Mesh(np.asarray(mesh.vertices, np.float32),
                                                    np.asarray(mesh.faces, np.int32).ravel(),
                                                    maxhullvert=cfg.object_hull_vertices))
        meshes.append(s)
        poses.append(tf.pose_to_matrix(pose))
        labels.append(label)
    if meshes and cfg.object_collision == "coacd":
        builder.approximate_meshes("coacd", shape_indices=meshes, raise_on_failure=False,
                                   threshold=cfg.coacd_threshold, cache_dir=cache.coacd_cache_dir())
    shapes, owner, local = [], [], []
    for s, label in enumerate(builder.shape_label):
        for o, name in enumerate(labels):
            if builder.shape_body[s] == -1 and (label == name or label.startswith(name + "_convex_")):
                shapes.append(s)
                owner.append(o)
                # the part in its obstacle's frame (CoACD's parts carry their offset from the placeholder)
                local.append(np.linalg.inv(placeholder(o)) @ tf.pose_to_matrix(
                    np.asarray(builder.shape_transform[s], np.float64)))
    return SurroundingsLayout(np.asarray(shapes, np.int32), np.asarray(owner, np.int32),
                              np.asarray(local, np.float64).reshape(-1, 4, 4),
                              np.asarray(poses, np.float64).reshape(-1, 4, 4), int(hand_shapes))


class SceneContacts:
    """The obstacles of one :class:`~warpgrasp.sim.worlds.WorldBatch`: their per-world poses and the record of
    hand-obstacle contacts (see the module docstring). The batch calls :meth:`reset` when it loads new worlds
    and :meth:`after_step` after every solver step.

    Args:
        batch: the world batch (its ``model``, ``solver``, ``step`` counter and ``world_count``).
        layout: the template's :class:`SurroundingsLayout`.
        scene: the :class:`ValidationScene` (its limits).
    """

    def __init__(self, batch, layout: SurroundingsLayout, scene: ValidationScene):
        self.batch, self.layout, self.scene = batch, layout, scene
        solver = batch.solver
        self.cpu = bool(solver.use_mujoco_cpu)
        mapping = solver.mjc_geom_to_newton_shape.numpy()  # (worlds in MuJoCo, ngeom) -> Newton shape
        w = batch.world_count
        shapes_per_world = batch.model.shape_count // w
        local = mapping[0] % max(shapes_per_world, 1)  # world 0's shapes are the template's
        role = np.zeros(mapping.shape[1], np.int32)
        role[(mapping[0] >= 0) & (local < layout.hand_shapes)] = 1
        part_of = {int(s): p for p, s in enumerate(layout.shapes)}
        self.geoms = np.array([g for g in range(len(role)) if mapping[0, g] >= 0 and int(local[g]) in part_of],
                              np.int32)  # (P',) the obstacle parts MuJoCo knows (degenerate parts may be dropped)
        self.geom_part = np.array([part_of[int(local[g])] for g in self.geoms], np.int32)
        role[self.geoms] = 2
        self.role = role
        self.global_shapes = mapping[:, self.geoms]  # (W, P') Newton shape of each obstacle geom per world
        self.elliptic = batch.cfg.cone == "elliptic"
        dev = batch.device
        self.force = wp.zeros(w, dtype=wp.float32, device=dev)
        self.depth = wp.zeros(w, dtype=wp.float32, device=dev)
        self.first = wp.full(w, _NONE, dtype=wp.int32, device=dev)
        self._role_dev = None if self.cpu else wp.array(role, dtype=wp.int32, device=dev)
        self._host = np.zeros(6)
        if self.cpu:
            import mujoco  # the C MuJoCo of the CPU backend (seconds to import), simulation only

            # C MuJoCo's midphase tests a body pair through the body's bounding-volume tree, built at compile time:
            # for the world body it keeps the obstacles at their placeholder poses, and contacts at their real
            # poses are missed. Without the midphase every geom pair of two overlapping bodies is tested.
            solver.mj_model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_MIDPHASE)

    def place(self, obj_q: np.ndarray) -> None:
        """Pose the obstacles of every world from its object pose in the hand frame ``obj_q`` (W, 7)."""
        T_obj = tf.pose_to_matrix(np.asarray(obj_q, np.float64))  # (W, 4, 4) object -> hand frame
        lay = self.layout
        part = lay.poses[lay.owner[self.geom_part]] @ lay.local[self.geom_part]  # (P', 4, 4) object frame
        hand = np.einsum("wij,pjk->wpik", T_obj, part)  # (W, P', 4, 4)
        model = self.batch.model
        xf = model.shape_transform.numpy()
        xf[self.global_shapes.reshape(-1)] = tf.matrix_to_pose(hand).reshape(-1, 7)
        model.shape_transform.assign(xf.astype(np.float32))
        import newton  # heavy (seconds to import), needed by the simulation only

        solver = self.batch.solver
        solver.notify_model_changed(newton.ModelFlags.SHAPE_PROPERTIES)
        if self.cpu:  # C MuJoCo keeps its own model: copy the obstacle geoms' new poses over
            m = solver.mj_model
            m.geom_pos[self.geoms] = solver.mjw_model.geom_pos.numpy()[0][self.geoms]
            m.geom_quat[self.geoms] = solver.mjw_model.geom_quat.numpy()[0][self.geoms]
            # a geom compiled at its body's frame (identity placeholder) is flagged "same frame" and then
            # follows the body, whatever its geom_pos says: unflag it (mjSAMEFRAME_NONE)
            m.geom_sameframe[self.geoms] = 0

    def reset(self) -> None:
        """Forget the contacts of the previous worlds."""
        self.force.zero_()
        self.depth.zero_()
        self.first.fill_(_NONE)

    def after_step(self) -> None:
        """Record this step's hand-obstacle contacts (after ``solver.step``, before the step counter advances)."""
        solver = self.batch.solver
        if self.cpu:
            self._host_step(solver)
            return
        d = solver.mjw_data
        c = d.contact
        wp.launch(hand_obstacle_contacts_kernel, dim=c.dist.shape[0],
                  inputs=[self.batch.step, d.nacon, c.geom, c.dist, c.dim, c.efc_address, c.worldid, d.efc.force,
                          self._role_dev, int(self.elliptic), float(self.scene.max_contact_force),
                          float(self.scene.max_penetration)],
                  outputs=[self.force, self.depth, self.first], device=self.batch.device)

    def _host_step(self, solver) -> None:
        import mujoco  # the C MuJoCo of the CPU backend (seconds to import), simulation only

        d = solver.mj_data
        n = int(d.ncon)
        if n == 0:
            return
        geom = d.contact.geom[:n]
        roles = self.role[geom]
        hits = np.flatnonzero(roles[:, 0] * roles[:, 1] == 2)
        if not len(hits):
            return
        force = 0.0
        for i in hits:
            mujoco.mj_contactForce(solver.mj_model, d, int(i), self._host)
            force = max(force, float(self._host[0]))
        depth = float(-d.contact.dist[hits].min())
        f, p = self.force.numpy(), self.depth.numpy()  # CPU arrays: views, written in place
        f[0], p[0] = max(f[0], force), max(p[0], depth)
        if force > self.scene.max_contact_force or depth > self.scene.max_penetration:
            first = self.first.numpy()
            first[0] = min(first[0], int(self.batch.step.numpy()[0]))

    def read(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(force (W,) [N], penetration (W,) [m], first step past a limit (W,) int, -1 for none) so far."""
        first = self.first.numpy().astype(np.int64)
        return self.force.numpy().copy(), self.depth.numpy().copy(), np.where(first == _NONE, -1, first)


def collision_verdicts(first: np.ndarray, ok: np.ndarray, check_steps) -> np.ndarray:
    """Which simulated grasps hit an obstacle, and whether that was their first failure.

    Args:
        first: (k,) first step a hand-obstacle contact passed a limit, -1 for none.
        ok: (k, P) whether each phase check passed.
        check_steps: (P,) the step at which each check is made (the end of its phase).

    Returns:
        (k,) int8: 0 no hit; 1 hit after an earlier failed check (that check stays the failed phase); 2 hit
        first (failed phase ``collision``): no check failed, or the first failed check ends after the hit.
    """
    first = np.asarray(first, np.int64).reshape(-1)
    if not len(first):
        return np.zeros(0, np.int8)
    ok = np.asarray(ok, bool).reshape(len(first), -1)
    ends = np.asarray(check_steps, np.int64).reshape(-1)
    failed = ~ok.all(axis=1)
    first_bad = np.where(failed, np.argmax(~ok, axis=1), 0)
    out = np.zeros(len(first), np.int8)
    hit = first >= 0
    out[hit] = 1
    out[hit & (~failed | (first < ends[first_bad]))] = 2
    return out
