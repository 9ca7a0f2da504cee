"""A robot hand for grasp planning: kinematics, surface samples, palmar weights and link boxes.

``Hand.from_urdf`` works for any URDF hand with mesh (DAE/STL/OBJ) or primitive geometry; ``Hand.load``
opens a bundled one. Everything the planner needs is derived automatically (paper Sec. IV-D):

* surface samples with outward normals on every link (collision geometry, visual as fallback);
* the palmar-side map by visibility from a point light at the mean fingertip position;
* per-point weights (fingertip/leaf links higher), one oriented bounding box per link;
* the palm centre, approach direction, open configuration and standoff distance d_gripper.

Conventions are those of ``warpgrasp.kernels.math``: wrist pose = pose of the root link, (x, y, z, w)
quaternions, metres and radians.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .urdf import KinematicTree, load_link_meshes, parse_urdf
from . import transforms as tf

__all__ = ["Hand", "HandConfig", "BUNDLED_HANDS"]

PRIMITIVE_KINDS = {"box": 0, "cylinder": 1, "sphere": 2}
"""Shape codes of ``Hand.box_kind`` (the collision kernels' ``inside_shape``)."""
BUNDLED_HANDS = {"barrett": "barrett/barrett.urdf", "schunk_svh": "schunk_svh/schunk_svh.urdf"}
"""Names accepted by :meth:`Hand.load` and the URDF each opens under ``assets/hands``."""


@dataclass(frozen=True, kw_only=True)
class HandConfig:
    """How a hand is sampled and annotated."""

    num_points: int = 1024
    """Surface samples over the whole hand, spread by area [count]."""
    min_points_per_link: int = 8
    """Fewest samples on any link with geometry [count]."""
    tip_weight: float = 1.0
    """Palmar weight of points on fingertip (leaf) links."""
    link_weight: float = 0.2
    """Palmar weight of palmar points on every other link."""
    geometry: str = "collision"
    """Which URDF geometry to sample: "collision" (visual as fallback) or "visual"."""
    d_gripper: float | None = None
    """Standoff of the palm centre from the surface at the start [m]; None derives it from the hand size."""
    light_closure: float = 0.6
    """Where the palmar-map light is computed: fraction of the way from the open to the closed hand."""
    seed: int = 0
    """Seed of the surface sampling."""

    def __post_init__(self):
        if self.num_points < 16:
            raise ValueError(f"HandConfig.num_points must be >= 16, got {self.num_points}")
        if self.geometry not in ("collision", "visual"):
            raise ValueError(f"HandConfig.geometry must be 'collision' or 'visual', got {self.geometry!r}")
        if self.d_gripper is not None and not self.d_gripper > 0:
            raise ValueError(f"HandConfig.d_gripper must be positive [m], got {self.d_gripper}")


class Hand:
    """A hand ready for planning. Build with :meth:`from_urdf` or :meth:`load`.

    Attributes (P samples, L URDF links, NB bodies, K boxes, J actuated joints):
        name: hand name; urdf_path: absolute URDF path; urdf_sha256: hash of the file.
        joint_names: (J,) actuated joints in URDF order; joint_lower, joint_upper: (J,) float32 limits.
        link_names: (L,) URDF links; link_meshes: (L,) trimesh.Trimesh in the link frame or None.
        points, normals: (P, 3) float32 samples and outward normals in their BODY frame.
        point_link: (P,) int32 URDF link of each sample; point_body: (P,) int32 its body.
        palmar: (P,) bool palmar-side samples; point_weight: (P,) float32 palmar weight (0 dorsal).
        box_link, box_body: (K,) int32; box_T: (K, 4, 4) box frame in the body frame; box_half: (K, 3) [m].
        box_kind: (K,) int32 shape inside each box for the containment test (``PRIMITIVE_KINDS``: 0 the box
            itself, for box elements and meshes' oriented boxes; 1 a z-axis cylinder of radius
            ``box_half[0]``; 2 a sphere).
        self_pairs: (NP, 2) int32 box pairs tested for self-collision.
        palm_link: index of the palm link; palm_center: (3,) and approach: (3,) unit, in the root frame.
        light: (3,) light position used for the palmar map, root frame [m].
        open_q: (J,) float32 open (start) configuration; light_q: (J,) configuration of the palmar map.
        d_gripper: standoff of the palm centre from the surface at the start [m].
    """

    def __init__(self, tree: KinematicTree, config: HandConfig, name: str | None = None):
        self.tree = tree
        self.config = config
        self.name = name or tree.name
        self.urdf_path = tree.path
        self.urdf_sha256 = tree.sha256
        self.joint_names = list(tree.joint_names)
        self.joint_lower = tree.joint_lower.astype(np.float32)
        self.joint_upper = tree.joint_upper.astype(np.float32)
        self.link_names = list(tree.link_names)
        self.link_parts = []
        self.link_meshes = load_link_meshes(tree, config.geometry, self.link_parts)
        if all(m is None for m in self.link_meshes):
            raise ValueError(f"URDF {tree.path.name} has no link geometry to sample")
        self._sample_surface()
        self._fit_boxes()
        self._annotate()
        self._device_cache = {}

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_urdf(cls, path: str | os.PathLike, config: HandConfig | None = None, name: str | None = None) -> Hand:
        """Load any URDF hand (see the module docstring for what is derived)."""
        return cls(parse_urdf(path), config or HandConfig(), name=name)

    @classmethod
    def load(cls, name: str, config: HandConfig | None = None) -> Hand:
        """Open a bundled hand ("barrett" or "schunk_svh"), or a URDF path."""
        if name in BUNDLED_HANDS:
            from .assets import ASSETS_DIR

            return cls.from_urdf(ASSETS_DIR / "hands" / BUNDLED_HANDS[name], config, name=name)
        if name.endswith(".urdf") or Path(name).is_file():
            return cls.from_urdf(name, config)
        raise ValueError(f"unknown hand {name!r}: use one of {sorted(BUNDLED_HANDS)} or a path to a .urdf file")

    def _sample_surface(self):
        import trimesh

        tree, cfg = self.tree, self.config
        rng = np.random.default_rng(cfg.seed)
        areas = np.array([m.area if m is not None else 0.0 for m in self.link_meshes])
        has = np.flatnonzero(areas > 0)
        counts = np.zeros(len(areas), int)
        counts[has] = np.maximum(cfg.min_points_per_link, np.round(cfg.num_points * areas[has] / areas.sum()))
        pts, nrm, lnk = [], [], []
        for li in has:
            m = self.link_meshes[li].copy()
            trimesh.repair.fix_normals(m, multibody=True)
            self.link_meshes[li] = m
            cand, face = trimesh.sample.sample_surface(m, 8 * counts[li], seed=int(rng.integers(2**31)))
            keep = _farthest_points(cand, counts[li])
            T = tree.T_body_link[li]
            pts.append(cand[keep] @ T[:3, :3].T + T[:3, 3])
            nrm.append(m.face_normals[face[keep]] @ T[:3, :3].T)
            lnk.append(np.full(len(keep), li))
        self.points = np.concatenate(pts).astype(np.float32)
        self.normals = np.concatenate(nrm).astype(np.float32)
        self.point_link = np.concatenate(lnk).astype(np.int32)
        self.point_body = tree.link_body[self.point_link].astype(np.int32)

    def _fit_boxes(self):
        tree = self.tree
        # one oriented box per geometry element of each link (a link built from several primitives gets
        # several tight boxes instead of one loose one); URDF boxes, cylinders and spheres keep their exact
        # shape for the containment test (a cylinder's box reaches 0.41 r beyond it at the corners)
        box_link, box_T, box_half, box_kind = [], [], [], []
        for li, parts in enumerate(self.link_parts):
            for m in parts:
                prim = m.metadata.get("primitive")
                if prim is not None:
                    kind, T, half = prim
                else:
                    obb = m.bounding_box_oriented
                    kind, T, half = "box", np.asarray(obb.primitive.transform), 0.5 * np.asarray(obb.primitive.extents)
                box_link.append(li)
                box_T.append(tree.T_body_link[li] @ T)
                box_half.append(half)
                box_kind.append(PRIMITIVE_KINDS[kind])
        self.box_link = np.array(box_link, np.int32)
        self.box_kind = np.array(box_kind, np.int32)
        self.box_body = tree.link_body[self.box_link].astype(np.int32)
        self.box_T = np.stack(box_T)
        self.box_half = np.stack(box_half).astype(np.float32)

    def _annotate(self):
        tree, cfg = self.tree, self.config
        lo, hi = tree.joint_lower.astype(np.float64), tree.joint_upper.astype(np.float64)
        has_child = np.zeros(tree.num_bodies, bool)
        has_child[tree.body_parent[tree.body_parent >= 0]] = True
        self.leaf_body = ~has_child
        self.leaf_body[0] = False
        tips = self.leaf_body[self.point_body]
        if not tips.any():
            raise ValueError(f"hand {self.name}: no fingertip links found (no moving leaf link with geometry)")
        tip_bodies = np.unique(self.point_body[tips])

        def tip_centres(q):
            x = self.surface_points(_identity_pose(1), q[None])[0][0]
            return np.stack([x[self.point_body == b].mean(0) for b in tip_bodies])

        # spread-like joints turn fingers about the rough approach axis (mid-range fingertips minus palm
        # region); they stay at their URDF zero. The others close towards the mid-range grasp centre.
        q_mid = 0.5 * (lo + hi)
        centre = tip_centres(q_mid).mean(0)
        rough = centre - self.points[tree.link_body[self.point_link] == 0].mean(0)
        rough /= max(np.linalg.norm(rough), 1e-9)
        body_X = self.body_transforms(_identity_pose(1), q_mid[None])[0]
        self.spread_joint = np.zeros(len(lo), bool)
        for j in range(len(lo)):
            bodies = np.flatnonzero(tree.body_dof == j)
            b = bodies[np.argmax(np.abs(tree.body_mult[bodies]))]
            axis = body_X[b, :3, :3] @ tree.body_axis[b]
            self.spread_joint[j] = tree.body_type[b] == 1 and abs(axis @ rough) > 0.7
        base = np.where(self.spread_joint, np.clip(0.0, lo, hi), q_mid)
        closed, opened = base.copy(), base.copy()
        for j in np.flatnonzero(~self.spread_joint):
            mine = np.isin(tip_bodies, self._descendants(np.flatnonzero(tree.body_dof == j)))
            if not mine.any():
                continue
            dist = []
            for val in (lo[j], hi[j]):
                qq = base.copy()
                qq[j] = val
                dist.append(np.linalg.norm(tip_centres(qq)[mine] - centre, axis=1).mean())
            closed[j], opened[j] = (lo[j], hi[j]) if dist[0] <= dist[1] else (hi[j], lo[j])

        # palmar map (paper Sec. IV-D): visibility from a light at the mean fingertip of a partly closed hand
        self.light_q = (opened + cfg.light_closure * (closed - opened)).astype(np.float32)
        self.light = tip_centres(self.light_q.astype(np.float64)).mean(0)
        x = self.surface_points(_identity_pose(1), self.light_q[None])[0][0]
        self.palmar = self._visible_from(self.light, x)
        # a palmar sample faces the light: orient its normal so (meshes with inconsistent winding are common)
        X = self.body_transforms(_identity_pose(1), self.light_q[None])[0][self.point_body]
        n_world = np.einsum("pij,pj->pi", X[:, :3, :3], self.normals)
        flip = self.palmar & (np.einsum("pi,pi->p", n_world, self.light - x) < 0)
        self.normals[flip] *= -1.0
        self.point_weight = np.where(self.palmar, np.where(tips, cfg.tip_weight, cfg.link_weight), 0.0).astype(np.float32)
        if not (self.point_weight > 0).any():
            raise ValueError(f"hand {self.name}: no surface point is visible from the fingertips (palmar map empty)")

        # palm: the link fixed to the root that shows the most palmar surface
        root_links = np.flatnonzero((tree.link_body == 0) & np.array([m is not None for m in self.link_meshes]))
        if len(root_links) == 0:
            raise ValueError(f"hand {self.name}: the root link carries no geometry (no palm to place)")
        score = [np.sum(self.palmar & (self.point_link == li)) for li in root_links]
        self.palm_link = int(root_links[int(np.argmax(score))])
        palm_pts = self.point_link == self.palm_link
        self.palm_center = self.points[palm_pts].mean(0).astype(np.float64)
        palm_palmar = palm_pts & self.palmar
        a = self.normals[palm_palmar].astype(np.float64).sum(0) if palm_palmar.sum() >= 3 else self.light - self.palm_center
        self.approach = a / np.linalg.norm(a)

        # open configuration: spread-like joints at their URDF zero, the others at their opening limit,
        # all inside the joint-limit barrier band
        self.band_fraction = 0.15
        open_q = opened.copy()
        band = self.band_fraction * (hi - lo)
        self.open_q = np.clip(open_q, lo + band, hi - band).astype(np.float32)
        self.closed_q = closed.astype(np.float32)

        if cfg.d_gripper is not None:
            self.d_gripper = float(cfg.d_gripper)
        else:  # 0.8 x the farthest fingertip from the palm centre in the open hand
            pts = self.surface_points(_identity_pose(1), self.open_q[None])[0][0][tips]
            self.d_gripper = float(0.8 * np.max(np.linalg.norm(pts - self.palm_center, axis=1)))
        self.self_pairs = self._self_collision_pairs()

    def _descendants(self, bodies) -> np.ndarray:
        out = set(int(b) for b in bodies)
        changed = True
        while changed:
            changed = False
            for k in range(self.tree.num_bodies):
                if k not in out and self.tree.body_parent[k] in out:
                    out.add(k)
                    changed = True
        return np.array(sorted(out))

    def _visible_from(self, light, x) -> np.ndarray:
        import trimesh
        import warp as wp

        from .kernels.raycast import visible_from_kernel

        T = self.link_transforms(_identity_pose(1), self.light_q[None])[0]
        parts = [m.copy().apply_transform(T[i]) for i, m in enumerate(self.link_meshes) if m is not None]
        merged = trimesh.util.concatenate(parts)
        dev = wp.get_device()  # Warp's default device (the GPU build ships no CPU compiler)
        mesh = wp.Mesh(
            points=wp.array(merged.vertices.astype(np.float32), dtype=wp.vec3, device=dev),
            indices=wp.array(merged.faces.astype(np.int32).ravel(), dtype=int, device=dev),
        )
        out = wp.zeros(len(x), dtype=int, device=dev)
        wp.launch(
            visible_from_kernel,
            len(x),
            inputs=[mesh.id, wp.vec3(*light.astype(np.float32)), wp.array(x, dtype=wp.vec3, device=dev), 1.0e-3],
            outputs=[out],
            device=dev,
        )
        return out.numpy().astype(bool)

    def _self_collision_pairs(self) -> np.ndarray:
        from .collision_host import boxes_overlap_np

        tree = self.tree
        k = len(self.box_link)
        adjacent = set()
        for b in range(1, tree.num_bodies):
            adjacent.add((int(tree.body_parent[b]), b))
        configs = [self.open_q, np.clip(np.zeros_like(self.open_q), self.joint_lower, self.joint_upper), self.light_q]
        boxes_at = [self.box_poses(_identity_pose(1), c[None])[0] for c in configs]
        pairs = []
        for a in range(k):
            for c in range(a + 1, k):
                ba, bc = int(self.box_body[a]), int(self.box_body[c])
                if ba == bc or (ba, bc) in adjacent or (bc, ba) in adjacent:
                    continue
                if any(boxes_overlap_np(X[a], self.box_half[a], X[c], self.box_half[c], 0.0) for X in boxes_at):
                    continue
                pairs.append((a, c))
        return np.array(pairs, np.int32).reshape(-1, 2)

    # ------------------------------------------------------------------ kinematics (NumPy reference)
    def body_transforms(self, wrist_pose: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Body poses for wrist poses (G, 7) and joints (G, J) -> (G, NB, 4, 4) float64, object frame."""
        tree = self.tree
        wrist_pose = np.asarray(wrist_pose, np.float64).reshape(-1, 7)
        q = np.asarray(q, np.float64).reshape(len(wrist_pose), len(self.joint_names))
        vals = tree.body_values(q)
        out = np.empty((len(q), tree.num_bodies, 4, 4))
        out[:, 0] = tf.pose_to_matrix(wrist_pose)
        for b in range(1, tree.num_bodies):
            if tree.body_type[b] == 1:
                M = tf.axis_angle_matrix(tree.body_axis[b], vals[:, b])
            else:
                M = np.tile(np.eye(4), (len(q), 1, 1))
                M[:, :3, 3] = vals[:, b, None] * tree.body_axis[b]
            out[:, b] = out[:, tree.body_parent[b]] @ tree.body_X_p[b] @ M
        return out

    def link_transforms(self, wrist_pose: np.ndarray, q: np.ndarray) -> np.ndarray:
        """URDF link poses (G, L, 4, 4) float64 in the object frame."""
        X = self.body_transforms(wrist_pose, q)
        return X[:, self.tree.link_body] @ self.tree.T_body_link

    def box_poses(self, wrist_pose: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Link box frames (G, K, 4, 4) float64 in the object frame (half extents in ``box_half``)."""
        X = self.body_transforms(wrist_pose, q)
        return X[:, self.box_body] @ self.box_T

    def surface_points(self, wrist_pose: np.ndarray, q: np.ndarray, dtype=np.float32) -> tuple[np.ndarray, np.ndarray]:
        """Surface samples (G, P, 3) and outward normals (G, P, 3) of ``dtype``, object frame [m]."""
        X = self.body_transforms(wrist_pose, q)[:, self.point_body]  # (G, P, 4, 4)
        R, t = X[..., :3, :3], X[..., :3, 3]
        pts = np.einsum("gpij,pj->gpi", R, self.points) + t
        nrm = np.einsum("gpij,pj->gpi", R, self.normals)
        return pts.astype(dtype), nrm.astype(dtype)

    def link_meshes_world(self, wrist_pose: np.ndarray, q: np.ndarray) -> list:
        """Each link's mesh posed by one wrist pose (7,) and joints (J,) (None for links without geometry)."""
        T = self.link_transforms(np.asarray(wrist_pose).reshape(1, 7), np.asarray(q).reshape(1, -1))[0]
        return [m.copy().apply_transform(T[i]) if m is not None else None for i, m in enumerate(self.link_meshes)]

    def check_joints(self, q: np.ndarray, name: str = "joint_positions") -> np.ndarray:
        """Validate a (G, J) joint array, returning it as float32."""
        q = np.asarray(q, np.float32)
        if q.ndim != 2 or q.shape[1] != len(self.joint_names):
            raise ValueError(f"{name} must have shape (G, {len(self.joint_names)}) for hand {self.name}, got {q.shape}")
        if not np.isfinite(q).all():
            raise ValueError(f"{name} contains NaN or inf")
        return q

    def joint_index(self, names) -> np.ndarray:
        """Columns of the actuated joints ``names``; unknown names raise ValueError."""
        unknown = [n for n in names if n not in self.joint_names]
        if unknown:
            raise ValueError(f"hand {self.name} has no actuated joint(s) {unknown}; joints are {self.joint_names}")
        return np.array([self.joint_names.index(n) for n in names], np.int32)

    # ------------------------------------------------------------------ device data
    def device_data(self, device=None):
        """The hand's read-only arrays on ``device`` as (HandData, HandBoxes) structs, cached per device."""
        import warp as wp

        from .kernels.collision import HandBoxes
        from .kernels.fk import HandData

        device = wp.get_device(device)
        key = str(device)
        if key in self._device_cache:
            return self._device_cache[key]
        tree = self.tree
        hd = HandData()
        hd.body_X_p = wp.array(tf.matrix_to_transform7(tree.body_X_p), dtype=wp.transform, device=device)
        hd.body_axis = wp.array(tree.body_axis.astype(np.float32), dtype=wp.vec3, device=device)
        hd.body_type = wp.array(tree.body_type, dtype=int, device=device)
        hd.body_dof = wp.array(tree.body_dof, dtype=int, device=device)
        hd.body_mult = wp.array(tree.body_mult.astype(np.float32), dtype=float, device=device)
        hd.body_offset = wp.array(tree.body_offset.astype(np.float32), dtype=float, device=device)
        hd.body_chain = wp.array(tree.body_chain, dtype=int, device=device)
        hd.point_local = wp.array(self.points, dtype=wp.vec3, device=device)
        hd.normal_local = wp.array(self.normals, dtype=wp.vec3, device=device)
        hd.point_body = wp.array(self.point_body, dtype=int, device=device)
        hd.point_link = wp.array(self.point_link, dtype=int, device=device)
        hd.point_weight = wp.array(self.point_weight, dtype=float, device=device)
        hb = HandBoxes()
        hb.box_body = wp.array(self.box_body, dtype=int, device=device)
        hb.box_X = wp.array(tf.matrix_to_transform7(self.box_T), dtype=wp.transform, device=device)
        hb.box_half = wp.array(self.box_half, dtype=wp.vec3, device=device)
        hb.box_kind = wp.array(self.box_kind, dtype=int, device=device)
        pairs = self.self_pairs if len(self.self_pairs) else np.zeros((0, 2), np.int32)
        hb.pair_a = wp.array(pairs[:, 0].copy(), dtype=int, device=device)
        hb.pair_b = wp.array(pairs[:, 1].copy(), dtype=int, device=device)
        self._device_cache[key] = (hd, hb)
        return hd, hb

    @property
    def num_points(self) -> int:
        """Number of surface samples P."""
        return len(self.points)

    def __repr__(self) -> str:
        return (f"Hand({self.name!r}, joints={len(self.joint_names)}, links={len(self.link_names)}, "
                f"points={self.num_points}, palmar={int(self.palmar.sum())}, d_gripper={self.d_gripper:.3f} m)")


def _identity_pose(g: int) -> np.ndarray:
    pose = np.zeros((g, 7))
    pose[:, 6] = 1.0
    return pose


def _farthest_points(x: np.ndarray, k: int) -> np.ndarray:
    """Farthest point sampling of ``k`` rows of ``x`` (M, 3), starting at row 0 -> (k,) indices."""
    k = min(int(k), len(x))
    idx = np.zeros(k, np.int64)
    d = np.linalg.norm(x - x[0], axis=1)
    for i in range(1, k):
        idx[i] = int(np.argmax(d))
        d = np.minimum(d, np.linalg.norm(x - x[idx[i]], axis=1))
    return idx
