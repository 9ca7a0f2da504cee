"""A robot hand for grasp planning: kinematics, surface samples, palmar weights and link boxes.

``Hand.from_urdf`` works for any URDF hand with mesh (DAE/STL/OBJ) or primitive geometry; ``Hand.load``
opens a bundled one. Everything the planner needs is derived automatically, each step a function of
:mod:`warpgrasp.hand.setup` (paper Sec. IV-D, extended):

* surface samples with outward normals on every link (collision geometry, visual as fallback; links above
  the palm sampled sparsely);
* fingertips, the palm and the locked joints above it, the palm centre and approach direction;
* each joint's role (closing, spread, locked) and closing sign, the open and closed configurations;
* the palmar-side map by visibility from lights filling the grasp cavity, per-point weights (fingertips
  higher), one collision shape per geometry element (URDF primitives exactly, meshes as convex hulls);
* the standoff distance d_gripper.

The derived set-up is cached on disk (:mod:`warpgrasp.hand.cache`, keyed by the URDF's and meshes' bytes,
the ``HandConfig`` and the set-up code), so a hand is set up once per machine.

Conventions are those of ``warpgrasp.kernels.math``: wrist pose = pose of the root link, (x, y, z, w)
quaternions, metres and radians.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
import warp as wp
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError
from threadpoolctl import threadpool_limits

from .. import transforms as tf
from ..assets import ASSETS_DIR
from ..collision_host import boxes_overlap_many
from ..kernels.collision import HandBoxes
from ..kernels.contact import HandLinks
from ..kernels.fk import HandData
from ..object import farthest_point_indices
from ..urdf import JOINT_PRISMATIC, KinematicTree, load_link_meshes, parse_urdf
from . import cache as hand_cache
from . import setup
from .describe import describe, render
from .edges import edge_samples

__all__ = ["BUNDLED_HANDS", "Hand", "HandConfig", "resolve_hand"]

PRIMITIVE_KINDS = {"box": 0, "cylinder": 1, "sphere": 2, "hull": 3}
"""Shape codes of ``Hand.box_kind`` (``kernels.contact.shape_gap_kernel``)."""
BUNDLED_HANDS = {"barrett": "barrett/barrett.urdf", "schunk_svh": "schunk_svh/schunk_svh.urdf",
                 "parallel_jaw": "parallel_jaw/parallel_jaw.urdf"}
"""Names accepted by :meth:`Hand.load` and the URDF each opens under ``assets/hands``."""


@dataclass(frozen=True, kw_only=True)
class HandConfig:
    """How a hand is sampled and annotated."""

    num_points: int = 1024
    """Surface samples over the whole hand, spread by area [count]."""
    min_points_per_link: int = 8
    """Fewest samples on any link with geometry [count]."""
    arm_point_share: float = 0.1
    """Sampling density of links above the palm (a forearm, a wrist) relative to the hand's own links."""
    tip_weight: float = 1.0
    """Palmar weight of points on fingertip (leaf) links."""
    link_weight: float = 0.2
    """Palmar weight of palmar points on every other link."""
    geometry: str = "collision"
    """Which URDF geometry to sample: "collision" (visual as fallback) or "visual"."""
    mesh_roots: tuple = ()
    """Folders besides the URDF's own (and a ``package://`` path's package folder) that its mesh files may be
    read from; a mesh path resolving elsewhere (``../../etc/...``) is refused. ``--mesh-root DIR`` on the
    command line."""
    d_gripper: float | None = None
    """Standoff of the palm centre from the surface at the start [m]; None derives it from the hand size."""
    open_beyond_zero: float = 0.3
    """How far the open hand's closing joints go past the URDF zero towards their opening limit, as a
    fraction of that stretch (``warpgrasp.hand.setup.open_closed``)."""
    light_closure: float = 0.35
    """Where the palmar-map light is computed: fraction of the way from the open to the closed hand."""
    seed: int = 0
    """Seed of the surface sampling."""
    # overrides of the automatic set-up (warpgrasp.hand.setup), for a user who knows the hand better
    palm_link: str | None = None
    """URDF link whose body is the palm; None: the deepest body above every fingertip."""
    tip_links: tuple | None = None
    """URDF links that are fingertips; None: moving leaf links with geometry."""
    approach: tuple | None = None
    """Approach direction (3,) in the root frame (need not be unit); None: derived from the palm surface."""
    closing: dict | None = None
    """Joint name -> +1 or -1: joints that close the hand and the sign that closes them."""
    spread_joints: tuple | None = None
    """Joints that turn fingers sideways: kept at their neutral value when opening and closing."""
    joint_values: dict | None = None
    """Joint name -> value [rad or m]: joints locked at that value (joints above the palm are locked at
    their URDF zero, clipped into the limits, unless named here)."""
    prismatic_arm: float = 0.05
    """Lever arm at which drive settings given in rotational units carry over to prismatic joints [m]
    (``Hand.drive_arm``): a prismatic finger is driven like the fingertip of a revolute joint this far out, so
    stiffness, damping and armature are divided by its square, efforts (N m) by it, and joint margins (rad)
    multiplied by it. 0.05: DexGraspBench's kp 5 N m/rad becomes 2,000 N/m, a 1 N m effort 20 N."""
    edge_samples: int = 0
    """Extra samples on the collision shapes' edges and corners (box corners and edge midpoints, cylinder rims;
    :mod:`warpgrasp.hand.edges`), farthest from the area samples first, so a box edge cannot sink into the object
    between samples a centimetre apart; they carry no palmar weight (the gaps, the penetration test and the
    barrier see them, the surface-matching terms do not) [count]; 0 = none (the default: 256 cut Allegro's valid
    grasps deeper than 1 mm in the true mesh from 42 % to 12 %, but cost Barrett a fifth of its valid grasps,
    bench/NOTES.md session 10)."""
    edge_gap: float = 0.002
    """Least distance of an edge sample from every other sample of its body [m]."""

    def __post_init__(self):
        if self.num_points < 16:
            raise ValueError(f"HandConfig.num_points must be >= 16, got {self.num_points}")
        if self.geometry not in ("collision", "visual"):
            raise ValueError(f"HandConfig.geometry must be 'collision' or 'visual', got {self.geometry!r}")
        if self.d_gripper is not None and not self.d_gripper > 0:
            raise ValueError(f"HandConfig.d_gripper must be positive [m], got {self.d_gripper}")
        if self.approach is not None and (np.shape(self.approach) != (3,) or not np.linalg.norm(self.approach) > 0):
            raise ValueError(f"HandConfig.approach must be a non-zero 3-vector, got {self.approach!r}")
        if not self.prismatic_arm > 0:
            raise ValueError(f"HandConfig.prismatic_arm must be a positive length [m], got {self.prismatic_arm!r}")
        if isinstance(self.edge_samples, bool) or not isinstance(self.edge_samples, int) or self.edge_samples < 0:
            raise ValueError(f"HandConfig.edge_samples must be an integer >= 0, got {self.edge_samples!r}")
        if not self.edge_gap >= 0:
            raise ValueError(f"HandConfig.edge_gap must be a distance >= 0 [m], got {self.edge_gap!r}")
        for name, s in (self.closing or {}).items():
            if s not in (1, -1):
                raise ValueError(f"HandConfig.closing[{name!r}] must be +1 or -1, got {s!r}")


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
            itself; 1 a z-axis cylinder of radius ``box_half[0]``; 2 a sphere; 3 a mesh element's convex hull,
            planes ``hull_planes[hull_start[k]:hull_start[k + 1]]`` (n, d) with n . x + d <= 0 inside, box frame).
        self_pairs: (NP, 2) int32 box pairs tested for self-collision.
        hull_planes: (M, 4) float32 convex-hull planes of the mesh shapes; hull_start: (K + 1,) int32 offsets.
        tip_bodies: (F,) fingertip bodies; palm_body: the palm's body; leaf_body: (NB,) bool fingertip bodies.
        in_hand: (P,) bool samples of the palm and the fingers (not of an arm above the palm).
        palm_link: index of the palm link; palm_center: (3,) [m] and approach: (3,) unit, in the root frame.
        joint_role: (J,) int32 ``setup.ROLE_*``; closing_sign: (J,) float32 +1 / -1, the direction that closes
            each joint; joint_closure: (J,) float64 its closure score; spread_joint, locked_joint: (J,) bool.
        lights: (NL, 3) palmar-map lights and light: (3,) their mean, root frame [m].
        open_q, closed_q: (J,) float32 open (start, before the planner's barrier band) and closed
            configurations; light_q: (J,) float32 configuration of the palmar map [rad or m].
        d_gripper: standoff of the palm centre from the surface at the start [m].
    """

    def __init__(self, tree: KinematicTree, config: HandConfig, name: str | None = None, cache: bool | None = None):
        self.tree = tree
        self.config = config
        self.name = name or tree.name
        self.urdf_path = tree.path
        self.urdf_sha256 = tree.sha256
        self.joint_names = list(tree.joint_names)
        self.joint_lower = tree.joint_lower.astype(np.float32)
        self.joint_upper = tree.joint_upper.astype(np.float32)
        self.link_names = list(tree.link_names)
        self._device_cache = {}
        use_cache = hand_cache.enabled() if cache is None else bool(cache)
        key = hand_cache.hand_key(tree, config) if use_cache else None
        entry = hand_cache.entry_path(tree, key) if use_cache else None
        state = hand_cache.read(entry, key) if use_cache else None
        if state is not None and self._restore(state):
            return
        with _one_blas_thread():
            parts = []
            self.link_meshes = load_link_meshes(tree, config.geometry, parts, config.mesh_roots)
            if all(m is None for m in self.link_meshes):
                raise ValueError(f"URDF {tree.path.name} has no link geometry to sample")
            self._find_palm()
            self._sample_surface()
            self._fit_boxes(parts)
            self._annotate()
            self._add_edge_samples()
        state = self._derived_state() if use_cache else None
        if state is not None:
            hand_cache.write(entry, key, *state)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_urdf(cls, path: str | os.PathLike, config: HandConfig | None = None, name: str | None = None,
                  cache: bool | None = None) -> Hand:
        """Load any URDF hand (see the module docstring for what is derived).

        ``cache``: read and write the derived set-up in the on-disk cache (:mod:`warpgrasp.hand.cache`);
        None follows ``WARPGRASP_CACHE`` (on unless 0).
        """
        return cls(parse_urdf(path), config or HandConfig(), name=name, cache=cache)

    @classmethod
    def load(cls, name: str, config: HandConfig | None = None, cache: bool | None = None) -> Hand:
        """Open a bundled hand ("barrett" or "schunk_svh", ".urdf" optional), a URDF path, or a folder holding
        one URDF; ``cache`` as in :meth:`from_urdf`."""
        return cls.from_urdf(resolve_hand(name), config, name=_bundled(name), cache=cache)

    def _find_palm(self):
        """Fingertip bodies and the palm body from which links carry geometry (HandConfig overrides)."""
        tree, cfg = self.tree, self.config
        geometry_body = tree.link_body[[i for i, m in enumerate(self.link_meshes) if m is not None]]
        tips = setup.fingertip_bodies(tree, geometry_body)
        if cfg.tip_links is not None:
            tips = np.unique(tree.link_body[self.link_index(cfg.tip_links)])
        if not len(tips):
            raise ValueError(f"hand {self.name}: no fingertip links found (no moving leaf link with geometry)")
        palm = setup.palm_body(tree, tips, geometry_body)
        if cfg.palm_link is not None:
            palm = int(tree.link_body[self.link_index([cfg.palm_link])[0]])
        self.tip_bodies, self.palm_body = tips, palm

    def _sample_surface(self):
        tree, cfg = self.tree, self.config
        rng = np.random.default_rng(cfg.seed)
        in_hand = setup.descendants(tree, [self.palm_body])[tree.link_body]  # (L,) links of palm and fingers
        areas = np.array([m.area if m is not None else 0.0 for m in self.link_meshes])
        areas = areas * np.where(in_hand, 1.0, cfg.arm_point_share)
        has = np.flatnonzero(areas > 0)
        counts = np.zeros(len(areas), int)
        counts[has] = np.maximum(cfg.min_points_per_link, np.round(cfg.num_points * areas[has] / areas.sum()))
        pts, nrm, lnk = [], [], []
        for li in has:
            m = self.link_meshes[li].copy()
            trimesh.repair.fix_normals(m, multibody=True)
            self.link_meshes[li] = m
            cand, face = trimesh.sample.sample_surface(m, 8 * counts[li], seed=int(rng.integers(2**31)))
            keep = farthest_point_indices(cand, counts[li])
            T = tree.T_body_link[li]
            pts.append(cand[keep] @ T[:3, :3].T + T[:3, 3])
            nrm.append(m.face_normals[face[keep]] @ T[:3, :3].T)
            lnk.append(np.full(len(keep), li))
        self.points = np.concatenate(pts).astype(np.float32)
        self.normals = np.concatenate(nrm).astype(np.float32)
        self.point_link = np.concatenate(lnk).astype(np.int32)
        self.point_body = tree.link_body[self.point_link].astype(np.int32)

    def _fit_boxes(self, link_parts: list):
        tree = self.tree
        # one oriented box per geometry element of each link (a link built from several primitives gets
        # several tight boxes instead of one loose one); URDF boxes, cylinders and spheres keep their exact
        # shape for the containment test (a cylinder's box reaches 0.41 r beyond it at the corners)
        box_link, box_T, box_half, box_kind, planes = [], [], [], [], []
        for li, parts in enumerate(link_parts):
            for m in parts:
                prim = m.metadata.get("primitive")
                if prim is not None:
                    kind, T, half = prim
                else:  # a mesh element: its convex hull (what MuJoCo collides), inside its oriented box
                    obb = m.bounding_box_oriented
                    kind, T, half = "hull", np.asarray(obb.primitive.transform), 0.5 * np.asarray(obb.primitive.extents)
                    planes.append(_hull_planes(np.asarray(m.vertices) @ T[:3, :3] - T[:3, 3] @ T[:3, :3]))
                if kind != "hull":
                    planes.append(np.zeros((0, 4)))
                box_link.append(li)
                box_T.append(tree.T_body_link[li] @ T)
                box_half.append(half)
                box_kind.append(PRIMITIVE_KINDS[kind])
        self.box_link = np.array(box_link, np.int32)
        self.box_kind = np.array(box_kind, np.int32)
        self.box_body = tree.link_body[self.box_link].astype(np.int32)
        self.box_T = np.stack(box_T)
        self.box_half = np.stack(box_half).astype(np.float32)
        self.hull_planes = np.concatenate(planes).astype(np.float32).reshape(-1, 4)
        self.hull_start = np.concatenate([[0], np.cumsum([len(p) for p in planes])]).astype(np.int32)

    def _annotate(self):
        """Derive everything the planner needs (``warpgrasp.hand.setup``, in its order); HandConfig overrides."""
        tree, cfg = self.tree, self.config
        lo, hi = tree.joint_lower.astype(np.float64), tree.joint_upper.astype(np.float64)
        tips, palm = self.tip_bodies, self.palm_body
        self.leaf_body = np.zeros(tree.num_bodies, bool)
        self.leaf_body[tips] = True
        on_tip = self.leaf_body[self.point_body]
        self.in_hand = setup.descendants(tree, [palm])[self.point_body]

        locked = setup.wrist_joints(tree, palm)
        lock_value = np.clip(0.0, lo, hi)
        for name, value in (cfg.joint_values or {}).items():
            j = self.joint_index([name])[0]
            locked[j], lock_value[j] = True, float(np.clip(value, lo[j], hi[j]))
        self.locked_joint = locked
        neutral = lock_value  # the URDF zero clipped into the limits, locked joints at their values

        centre, approach = setup.palm_frame(self, neutral, palm, tips, locked, seed=cfg.seed)
        if cfg.approach is not None:
            approach = np.asarray(cfg.approach, np.float64) / np.linalg.norm(cfg.approach)
        roles = setup.joint_roles(self, neutral, tips, centre, approach, locked)
        for name, s in (cfg.closing or {}).items():
            j = self.joint_index([name])[0]
            roles.role[j], roles.sign[j] = setup.ROLE_CLOSE, 1.0 if s > 0 else -1.0
        for name in cfg.spread_joints or ():
            roles.role[self.joint_index([name])[0]] = setup.ROLE_SPREAD
        self.joint_role, self.closing_sign = roles.role, roles.sign.astype(np.float32)
        self.joint_closure = roles.closure
        self.spread_joint = roles.role == setup.ROLE_SPREAD
        opened, closed = setup.open_closed(lo, hi, roles, lock_value, band=0.0, beyond_zero=cfg.open_beyond_zero)
        self.open_q, self.closed_q = opened.astype(np.float32), closed.astype(np.float32)

        # palmar map from the cavity of the half-closed hand (paper Sec. IV-D)
        self.light_q = (opened + cfg.light_closure * (closed - opened)).astype(np.float32)
        lights = setup.cavity_lights(self, self.light_q, self.in_hand, seed=cfg.seed)
        if not len(lights):  # no cavity: one light in front of the palm
            reach = np.linalg.norm(setup.points_at(self, self.light_q)[0][on_tip] - centre, axis=1).max()
            lights = (centre + 0.5 * reach * approach)[None]
        self.lights = lights
        self.light = lights.mean(0)
        self.palmar, flip = setup.palmar_map(self, self.light_q, lights, self.in_hand)
        self.normals[flip] *= -1.0

        # palm centre and approach, again from the palm's palmar samples when it has enough of them
        palm_palmar = self.palmar & (self.point_body == palm)
        if palm_palmar.sum() >= 3 and cfg.approach is None:
            x, n = setup.points_at(self, neutral)
            a = setup.dominant_normal(n[palm_palmar], np.ones(int(palm_palmar.sum())))
            face = n[palm_palmar] @ a > setup.FACE_COS
            if a @ approach > 0.5 and face.sum() >= 3:
                centre, approach = x[palm_palmar][face].mean(0), a
        self.palm_center, self.approach = centre.astype(np.float64), approach.astype(np.float64)
        # the palm's palmar surface is its face towards the approach (lit flanks of a puck-shaped palm are not)
        self.palmar = np.where(self.point_body == palm, setup.palm_surface(self, self.open_q, palm, self.approach),
                               self.palmar)
        self.point_weight = setup.point_weights(self.palmar, on_tip, cfg.tip_weight, cfg.link_weight)
        if not (self.point_weight > 0).any():
            raise ValueError(f"hand {self.name}: no surface point is visible from the grasp cavity (palmar map empty)")
        palm_links = np.flatnonzero(tree.link_body == palm)
        score = [np.sum(self.palmar & (self.point_link == li)) + 1e-3 * np.sum(self.point_link == li)
                 for li in palm_links]
        self.palm_link = int(palm_links[int(np.argmax(score))]) if len(palm_links) else 0
        self.d_gripper = (float(cfg.d_gripper) if cfg.d_gripper is not None
                          else setup.standoff(self, self.open_q, centre, on_tip))
        self.self_pairs = self._self_collision_pairs()

    def _add_edge_samples(self):
        """Append :func:`warpgrasp.hand.edges.edge_samples` (no palmar weight) after the set-up that reads the area
        samples, keeping every per-sample array grouped by link."""
        pts, nrm, link = edge_samples(self, self.config.edge_samples, self.config.edge_gap)
        if not len(pts):
            return
        body = self.tree.link_body[link].astype(np.int32)
        in_hand = setup.descendants(self.tree, [self.palm_body])[body]
        cat = {"points": pts, "normals": nrm, "point_link": link, "point_body": body,
               "palmar": np.zeros(len(pts), bool), "point_weight": np.zeros(len(pts), np.float32), "in_hand": in_hand}
        merged = {k: np.concatenate([getattr(self, k), v.astype(getattr(self, k).dtype)]) for k, v in cat.items()}
        order = np.argsort(merged["point_link"], kind="stable")  # consumers index samples by link ranges
        for k, v in merged.items():
            setattr(self, k, v[order])

    # ------------------------------------------------------------------ on-disk cache (hand/cache.py)
    _INPUTS = frozenset({"tree", "config", "name", "urdf_path", "urdf_sha256", "joint_names", "joint_lower",
                         "joint_upper", "link_names", "link_meshes", "_device_cache"})
    """Attributes set from the URDF and the arguments, never cached; every other one is derived."""

    def _derived_state(self) -> tuple[dict, dict] | None:
        """(arrays, scalars) of everything the set-up derived, the repaired link meshes as flat arrays; None
        when an attribute is of a kind an entry cannot hold (then nothing is cached)."""
        arrays, scalars = {}, {}
        for k, v in vars(self).items():
            if k in self._INPUTS:
                continue
            if isinstance(v, np.ndarray) and v.dtype != object:
                arrays[k] = v
            elif isinstance(v, np.generic):
                arrays["scalar__" + k] = np.asarray(v)
            elif isinstance(v, (bool, int, float)):
                scalars[k] = v
            else:
                return None
        meshes = [m for m in self.link_meshes if m is not None]
        arrays["mesh__has"] = np.array([m is not None for m in self.link_meshes], bool)
        arrays["mesh__vertices"] = np.concatenate([np.asarray(m.vertices) for m in meshes])
        arrays["mesh__faces"] = np.concatenate([np.asarray(m.faces) for m in meshes])
        arrays["mesh__vertex_count"] = np.array([len(m.vertices) for m in meshes], np.int64)
        arrays["mesh__face_count"] = np.array([len(m.faces) for m in meshes], np.int64)
        return arrays, scalars

    def _restore(self, state: dict) -> bool:
        """Set the attributes of :meth:`_derived_state` from a cache entry; False (nothing set) when the entry
        does not fit this URDF."""
        try:
            arrays = dict(state["arrays"])
            have = arrays.pop("mesh__has")
            vertices = np.split(arrays.pop("mesh__vertices"), np.cumsum(arrays.pop("mesh__vertex_count"))[:-1])
            faces = np.split(arrays.pop("mesh__faces"), np.cumsum(arrays.pop("mesh__face_count"))[:-1])
            if len(have) != len(self.link_names) or have.sum() != len(vertices) or len(vertices) != len(faces):
                return False
        except (KeyError, ValueError):
            return False
        it = iter(zip(vertices, faces, strict=True))
        self.link_meshes = [trimesh.Trimesh(*next(it), process=False) if h else None for h in have]
        for k, v in arrays.items():
            if k.startswith("scalar__"):
                setattr(self, k[len("scalar__"):], v[()])
            else:
                setattr(self, k, v)
        for k, v in state["scalars"].items():
            setattr(self, k, v)
        return True

    def link_index(self, names) -> np.ndarray:
        """Indices of the URDF links ``names``; unknown names raise ValueError."""
        unknown = [n for n in names if n not in self.link_names]
        if unknown:
            raise ValueError(f"hand {self.name} has no link(s) {unknown}; links are {self.link_names}")
        return np.array([self.link_names.index(n) for n in names], np.int32)

    def _self_collision_pairs(self) -> np.ndarray:
        """(NP, 2) int32 box pairs (a < c) to test for self-collision: boxes of different, non-adjacent bodies
        that overlap in none of the open, zero and palmar-map configurations (boxes that touch there touch
        by construction). All pairs are tested at once (``collision_host.boxes_overlap_many``)."""
        tree = self.tree
        k = len(self.box_link)
        a, c = np.triu_indices(k, 1)
        ba, bc = self.box_body[a], self.box_body[c]
        adjacent = np.zeros((tree.num_bodies, tree.num_bodies), bool)
        adjacent[tree.body_parent[1:], np.arange(1, tree.num_bodies)] = True
        keep = (ba != bc) & ~adjacent[ba, bc] & ~adjacent[bc, ba]
        a, c = a[keep], c[keep]
        configs = [self.open_q, np.clip(np.zeros_like(self.open_q), self.joint_lower, self.joint_upper), self.light_q]
        for q in configs:
            X = self.box_poses(_identity_pose(1), q[None])[0]
            free = ~boxes_overlap_many(X[a], self.box_half[a], X[c], self.box_half[c], 0.0)
            a, c = a[free], c[free]
        return np.stack([a, c], 1).astype(np.int32).reshape(-1, 2)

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
        order = np.argsort(self.point_body, kind="stable").astype(np.int32)
        hd.body_points = wp.array(order, dtype=int, device=device)
        hd.palmar_points = wp.array(np.flatnonzero(self.point_weight > 0).astype(np.int32), dtype=int, device=device)
        starts = np.searchsorted(self.point_body[order], np.arange(tree.num_bodies + 1)).astype(np.int32)
        hd.body_point_start = wp.array(starts, dtype=int, device=device)
        hb = HandBoxes()
        hb.box_body = wp.array(self.box_body, dtype=int, device=device)
        hb.box_X = wp.array(tf.matrix_to_transform7(self.box_T), dtype=wp.transform, device=device)
        hb.box_half = wp.array(self.box_half, dtype=wp.vec3, device=device)
        hb.box_kind = wp.array(self.box_kind, dtype=int, device=device)
        hb.hull_planes = wp.array(self.hull_planes if len(self.hull_planes) else np.zeros((1, 4), np.float32),
                                  dtype=wp.vec4, device=device)
        hb.hull_start = wp.array(self.hull_start, dtype=int, device=device)
        pairs = self.self_pairs if len(self.self_pairs) else np.zeros((0, 2), np.int32)
        hb.pair_a = wp.array(pairs[:, 0].copy(), dtype=int, device=device)
        hb.pair_b = wp.array(pairs[:, 1].copy(), dtype=int, device=device)
        self._device_cache[key] = (hd, hb)
        return hd, hb

    def link_data(self, device=None):
        """The hand's per-link layout and joint roles on ``device`` as a ``HandLinks`` struct, cached."""
        device = wp.get_device(device)
        key = ("links", str(device))
        if key in self._device_cache:
            return self._device_cache[key]
        L = len(self.link_names)
        hl = HandLinks()
        hl.link_point_start = wp.array(np.searchsorted(self.point_link, np.arange(L + 1)).astype(np.int32), dtype=int,
                                       device=device)
        hl.link_shape_start = wp.array(np.searchsorted(self.box_link, np.arange(L + 1)).astype(np.int32), dtype=int,
                                       device=device)
        hl.joint_links = wp.array(self.joint_links.astype(np.int32), dtype=int, device=device)
        hl.closes = wp.array((self.joint_role == setup.ROLE_CLOSE).astype(np.int32), dtype=int, device=device)
        hl.sign = wp.array(self.closing_sign.astype(np.float32), dtype=float, device=device)
        self._device_cache[key] = hl
        return hl

    @property
    def joint_links(self) -> np.ndarray:
        """(J, L) bool: the links each actuated joint moves (links of the bodies it drives and below)."""
        tree = self.tree
        out = np.zeros((len(self.joint_names), len(self.link_names)), bool)
        for j in range(len(self.joint_names)):
            out[j] = setup.descendants(tree, np.flatnonzero(tree.body_dof == j))[tree.link_body]
        return out

    @property
    def joint_prismatic(self) -> np.ndarray:
        """(J,) bool: actuated joints that are prismatic (values in m, drive efforts in N)."""
        tree = self.tree
        return np.array([np.any(tree.body_type[tree.body_dof == j] == JOINT_PRISMATIC)
                         for j in range(len(self.joint_names))], bool)

    @property
    def drive_arm(self) -> np.ndarray:
        """(J,) float64 lever arm of each actuated joint's drive [m per rad]: 1 for revolute joints (settings in
        rotational units apply as given), ``config.prismatic_arm`` for prismatic ones. A setting converts as:
        angle x arm, torque / arm, stiffness, damping and armature / arm**2 (``HandConfig.prismatic_arm``)."""
        return np.where(self.joint_prismatic, float(self.config.prismatic_arm), 1.0)

    def describe(self) -> str:
        """What the automatic set-up derived, as text (:func:`warpgrasp.hand.describe.describe`)."""
        return describe(self)

    def render(self, path, size: int = 260, device=None):
        """Picture of the derived set-up written to ``path`` (:func:`warpgrasp.hand.describe.render`)."""
        return render(self, path, size=size, device=device)

    @property
    def num_points(self) -> int:
        """Number of surface samples P."""
        return len(self.points)

    def __repr__(self) -> str:
        return (f"Hand({self.name!r}, joints={len(self.joint_names)}, links={len(self.link_names)}, "
                f"points={self.num_points}, palmar={int(self.palmar.sum())}, d_gripper={self.d_gripper:.3f} m)")


def _one_blas_thread():
    """A context in which BLAS / LAPACK run on one thread (``threadpoolctl``).

    The set-up makes thousands of tiny LAPACK calls (SciPy's Delaunay barycentric transforms in the cavity
    search, trimesh's oriented bounds); with OpenBLAS threads competing for a busy CPU each call can wait on
    thread hand-offs, and a set-up of 0.4 s took 5-50 s on a 2-core machine running anything else. The results
    are the same on one thread.
    """
    return threadpool_limits(limits=1, user_api="blas")


def _bundled(name: str) -> str | None:
    """The bundled hand ``name`` names ("barrett", "barrett.urdf"), or None."""
    name = str(name)
    stem = name[: -len(".urdf")] if name.endswith(".urdf") else name
    return stem if stem in BUNDLED_HANDS and (name == stem or not Path(name).exists()) else None


def resolve_hand(name: str | os.PathLike) -> Path:
    """The URDF ``--hand`` / :meth:`Hand.load` means: a bundled hand's ("barrett", "schunk_svh", ".urdf"
    optional), a URDF path, or the one URDF of a folder.

    Raises:
        ValueError: an unknown name, or a folder without exactly one URDF (the message names it).
        FileNotFoundError: a ``.urdf`` path that does not exist.
    """
    bundled = _bundled(name)
    if bundled is not None:
        return ASSETS_DIR / "hands" / BUNDLED_HANDS[bundled]
    p = Path(name).expanduser()
    if p.is_dir():
        urdfs = sorted(p.glob("*.urdf"))
        if len(urdfs) != 1:
            raise ValueError(f"hand folder {name} must hold exactly one .urdf, found {[u.name for u in urdfs]}")
        return urdfs[0]
    if p.is_file():
        return p
    if str(name).endswith(".urdf"):
        raise FileNotFoundError(f"URDF file not found: {p.resolve()}")
    raise ValueError(f"unknown hand {str(name)!r}: use one of {sorted(BUNDLED_HANDS)}, a .urdf file or a folder "
                     f"holding one")


def _identity_pose(g: int) -> np.ndarray:
    pose = np.zeros((g, 7))
    pose[:, 6] = 1.0
    return pose


HULL_PLANES = 64
"""Most planes per mesh element's convex hull (the containment and gap tests loop over them per object point)."""
HULL_EXCESS = 1.0e-4
"""The plane selection stops once the polytope reaches no farther than this outside the hull [m]."""


def _hull_planes(vertices: np.ndarray, max_planes: int = HULL_PLANES, tol: float = HULL_EXCESS) -> np.ndarray:
    """Face planes (F, 4) of the convex hull of ``vertices`` (N, 3): unit normal n and offset d with
    n . x + d <= 0 inside; coplanar facets merged, at most ``max_planes``.

    A hull with more distinct faces keeps those that bound it tightest, chosen greedily: from the faces that
    support the 14 axis and diagonal directions, each step adds the face that the current polytope's vertex
    farthest outside the hull lies farthest outside of, until that vertex is within ``tol`` of the hull. The
    polytope of a subset always contains the hull (the containment test stays conservative), and this choice
    keeps its bulge small: keeping the largest faces instead left the polytopes of rounded fingertips up to
    4.4 mm outside their hulls (the shared SVH; 0.6-1.1 mm with 48 planes chosen this way, 0.3-0.9 mm with
    64), so the gap tests found fingertips touching 1-3 mm short of the surface (``bench/NOTES.md``, session 24).
    """
    try:
        hull = ConvexHull(np.asarray(vertices, np.float64))
    except QhullError:
        return np.zeros((0, 4))
    eq = hull.equations / np.linalg.norm(hull.equations[:, :3], axis=1, keepdims=True)
    tri = hull.points[hull.simplices]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    key = np.round(eq / np.array([1e-3, 1e-3, 1e-3, 1e-4]))
    _, group = np.unique(key, axis=0, return_inverse=True)
    group = group.reshape(-1)
    total = np.bincount(group, weights=area)
    first = np.full(len(total), len(group))  # the first facet of each group
    np.minimum.at(first, group, np.arange(len(group)))
    faces = eq[first[np.argsort(-total)]]  # (F, 4) distinct faces, largest first
    if len(faces) <= max_planes:
        return faces
    centre = hull.points[hull.vertices].mean(axis=0)
    dirs = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1]], np.float64)
    dirs = np.concatenate([dirs, -dirs, np.array(np.meshgrid([1, -1], [1, -1], [1, -1])).reshape(3, -1).T / np.sqrt(3)])
    chosen = list(dict.fromkeys(int(i) for i in np.argmax(dirs @ faces[:, :3].T, axis=1)))
    try:
        while len(chosen) < max_planes:
            corners = HalfspaceIntersection(faces[chosen], centre).intersections  # (V, 3)
            out = corners @ faces[:, :3].T + faces[:, 3]  # (V, F) how far each corner is outside each face
            worst = int(np.argmax(out.max(axis=1)))
            if out[worst].max() < tol:
                break
            chosen.append(int(np.argmax(out[worst])))
    except QhullError:  # a degenerate start (unbounded or flat): the largest faces
        return faces[:max_planes]
    return faces[chosen]
