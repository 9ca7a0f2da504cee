"""URDF parsing: the kinematic tree flattened to arrays, and the links' geometry as meshes.

The tree is parsed by ``yourdfpy`` and reduced to *bodies*: the root link plus the child link of every
moving (revolute, continuous or prismatic) joint. Links attached through fixed joints are merged into the
body they hang from, with a constant offset, so forward kinematics only walks moving joints.

Conventions: transforms are 4x4 homogeneous matrices ``T_a_b`` mapping points in frame ``b`` to frame ``a``
(``p_a = T_a_b @ p_b``); lengths in metres, angles in radians.
"""

from __future__ import annotations

import hashlib
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
import yourdfpy

__all__ = ["KinematicTree", "parse_urdf", "load_link_meshes", "mesh_files", "JOINT_FIXED", "JOINT_REVOLUTE",
           "JOINT_PRISMATIC"]

JOINT_FIXED = 0
JOINT_REVOLUTE = 1
JOINT_PRISMATIC = 2

MAX_DEPTH = 8
"""Most moving joints between the root and any body; the FK kernel unrolls this many steps."""


@dataclass
class KinematicTree:
    """A hand's kinematic tree as flat arrays (bodies in topological order, body 0 is the root).

    Attributes:
        name: robot name from the URDF.
        path: absolute URDF path.
        sha256: hash of the URDF file's bytes.
        root_link: name of the root link.
        link_names: all URDF links, (L,).
        link_body: (L,) int32 body each link is rigidly attached to.
        T_body_link: (L, 4, 4) float64 constant link pose in its body's frame.
        body_names: (NB,) name of each body's (moving-joint child) link.
        body_parent: (NB,) int32 parent body, -1 for the root.
        body_X_p: (NB, 4, 4) float64 joint frame in the parent body's frame (fixed joints folded in).
        body_axis: (NB, 3) float64 unit joint axis in the joint frame.
        body_type: (NB,) int32 JOINT_FIXED (root only), JOINT_REVOLUTE or JOINT_PRISMATIC.
        body_dof: (NB,) int32 actuated joint driving the body, -1 for the root.
        body_mult: (NB,) float64 joint value = mult * q[dof] + offset (mimic couplings; 1, 0 otherwise).
        body_offset: (NB,) float64 see ``body_mult`` [rad or m].
        body_joint_names: (NB,) name of the joint above each body ("" for the root).
        body_lower, body_upper: (NB,) float64 URDF limits of the joint above each body.
        joint_names: (J,) actuated joints (moving, not mimic) in URDF order.
        joint_lower, joint_upper: (J,) float64 limits [rad or m].
        body_chain: (NB, MAX_DEPTH) int32 moving ancestors of each body from the body upwards, -1 padded
            (entry 0 is the body itself for non-root bodies).
    """

    name: str
    path: Path
    sha256: str
    root_link: str
    link_names: list
    link_body: np.ndarray
    T_body_link: np.ndarray
    body_names: list
    body_parent: np.ndarray
    body_X_p: np.ndarray
    body_axis: np.ndarray
    body_type: np.ndarray
    body_dof: np.ndarray
    body_mult: np.ndarray
    body_offset: np.ndarray
    body_joint_names: list
    body_lower: np.ndarray
    body_upper: np.ndarray
    joint_names: list
    joint_lower: np.ndarray
    joint_upper: np.ndarray
    body_chain: np.ndarray
    urdf: object  # the yourdfpy.URDF, for geometry and reference FK

    @property
    def num_bodies(self) -> int:
        """Number of bodies NB (root plus one per moving joint)."""
        return len(self.body_names)

    def body_values(self, q: np.ndarray) -> np.ndarray:
        """Joint value of every body for actuated joints ``q`` (..., J) -> (..., NB) (0 for the root)."""
        q = np.asarray(q, np.float64)
        dof = np.maximum(self.body_dof, 0)
        v = self.body_mult * q[..., dof] + self.body_offset
        return np.where(self.body_dof >= 0, v, 0.0)

    def full_configuration(self, q: np.ndarray) -> dict:
        """Every moving URDF joint's value (mimic followers included) for actuated ``q`` (J,)."""
        v = self.body_values(q)
        return {n: float(v[b]) for b, n in enumerate(self.body_joint_names) if b > 0}


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def parse_urdf(path: str | os.PathLike) -> KinematicTree:
    """Parse a hand URDF into a :class:`KinematicTree`.

    Raises:
        FileNotFoundError: the file does not exist.
        ValueError: malformed URDF, no actuated joint, unsupported joint type, or a mimic joint that names
            an unknown joint (each message names the file and the problem).
    """
    path = Path(path).expanduser().resolve()
    if not path.is_file():
        raise FileNotFoundError(f"URDF file not found: {path}")

    try:
        root_el = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ValueError(f"malformed URDF {path.name}: {exc}") from None
    if root_el.tag != "robot":
        raise ValueError(f"malformed URDF {path.name}: root element is <{root_el.tag}>, expected <robot>")
    try:
        urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    except Exception as exc:  # yourdfpy/lxml raise many kinds
        raise ValueError(f"malformed URDF {path.name}: {type(exc).__name__}: {exc}") from None
    robot = urdf.robot
    if robot is None or not robot.links:
        raise ValueError(f"malformed URDF {path.name}: no <link> elements")
    links = [lk.name for lk in robot.links]
    joints = {j.name: j for j in robot.joints}
    for j in robot.joints:
        if j.parent not in links or j.child not in links:
            raise ValueError(f"malformed URDF {path.name}: joint {j.name!r} connects unknown links")
        if j.type not in ("fixed", "revolute", "continuous", "prismatic"):
            raise ValueError(f"URDF {path.name}: joint {j.name!r} has unsupported type {j.type!r}")
        if j.mimic is not None and j.mimic.joint not in joints:
            raise ValueError(f"URDF {path.name}: mimic joint {j.name!r} names unknown joint {j.mimic.joint!r}")
    children = {j.child for j in robot.joints}
    roots = [lk for lk in links if lk not in children]
    if len(roots) != 1:
        raise ValueError(f"malformed URDF {path.name}: expected one root link, found {roots}")
    root = roots[0]

    # Actuated joints: moving, not mimic, in URDF order. Mimic chains are folded to their actuated leader.
    moving = [j for j in robot.joints if j.type != "fixed"]
    actuated = [j.name for j in moving if j.mimic is None]
    if not actuated:
        raise ValueError(f"URDF {path.name} has no actuated joints (all joints are fixed or mimic)")

    def resolve_mimic(name, seen=()):
        j = joints[name]
        if j.mimic is None:
            return name, 1.0, 0.0
        if name in seen:
            raise ValueError(f"URDF {path.name}: mimic joints form a cycle through {name!r}")
        leader = joints[j.mimic.joint]
        if leader.type == "fixed":
            raise ValueError(f"URDF {path.name}: mimic joint {name!r} follows fixed joint {leader.name!r}")
        base, m, o = resolve_mimic(leader.name, seen + (name,))
        mult = float(j.mimic.multiplier if j.mimic.multiplier is not None else 1.0)
        off = float(j.mimic.offset if j.mimic.offset is not None else 0.0)
        return base, mult * m, mult * o + off

    by_parent: dict[str, list] = {}
    for j in robot.joints:
        by_parent.setdefault(j.parent, []).append(j)

    body_names, body_parent, X_p, axes, types, dofs, mults, offs, jnames, lows, ups = ([] for _ in range(11))
    link_body, T_bl = {}, {}

    def add_body(link, parent_body, Xp, joint):
        b = len(body_names)
        body_names.append(link)
        body_parent.append(parent_body)
        X_p.append(Xp)
        if joint is None:
            axes.append(np.array([0.0, 0.0, 1.0]))
            types.append(JOINT_FIXED), dofs.append(-1), mults.append(1.0), offs.append(0.0)
            jnames.append(""), lows.append(0.0), ups.append(0.0)
        else:
            ax = np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), np.float64)
            n = np.linalg.norm(ax)
            if n < 1e-9:
                raise ValueError(f"URDF {path.name}: joint {joint.name!r} has a zero axis")
            axes.append(ax / n)
            types.append(JOINT_PRISMATIC if joint.type == "prismatic" else JOINT_REVOLUTE)
            base, m, o = resolve_mimic(joint.name)
            dofs.append(actuated.index(base)), mults.append(m), offs.append(o)
            jnames.append(joint.name)
            lo, hi = _limits(joint)
            lows.append(lo), ups.append(hi)
        return b

    def visit(link, body, T_body):
        link_body[link] = body
        T_bl[link] = T_body
        for j in by_parent.get(link, []):
            origin = np.asarray(j.origin if j.origin is not None else np.eye(4), np.float64)
            if j.type == "fixed":
                visit(j.child, body, T_body @ origin)
            else:
                nb = add_body(j.child, body, T_body @ origin, j)
                visit(j.child, nb, np.eye(4))

    add_body(root, -1, np.eye(4), None)
    visit(root, 0, np.eye(4))

    nb = len(body_names)
    chain = -np.ones((nb, MAX_DEPTH), np.int32)
    for b in range(1, nb):
        k, d = b, 0
        while k > 0:
            if d >= MAX_DEPTH:
                raise ValueError(f"URDF {path.name}: more than {MAX_DEPTH} moving joints above link {body_names[b]!r}")
            chain[b, d] = k
            k, d = body_parent[k], d + 1

    a_lo = np.array([lows[jnames.index(n)] for n in actuated])
    a_hi = np.array([ups[jnames.index(n)] for n in actuated])

    return KinematicTree(
        name=robot.name or path.stem,
        path=path,
        sha256=_sha256(path),
        root_link=root,
        link_names=links,
        link_body=np.array([link_body[lk] for lk in links], np.int32),
        T_body_link=np.stack([T_bl[lk] for lk in links]),
        body_names=body_names,
        body_parent=np.array(body_parent, np.int32),
        body_X_p=np.stack(X_p),
        body_axis=np.stack(axes),
        body_type=np.array(types, np.int32),
        body_dof=np.array(dofs, np.int32),
        body_mult=np.array(mults),
        body_offset=np.array(offs),
        body_joint_names=jnames,
        body_lower=np.array(lows),
        body_upper=np.array(ups),
        joint_names=actuated,
        joint_lower=a_lo,
        joint_upper=a_hi,
        body_chain=chain,
        urdf=urdf,
    )


def _limits(joint) -> tuple[float, float]:
    if joint.type == "continuous" or joint.limit is None or joint.limit.lower is None:
        if joint.type == "prismatic":
            raise ValueError(f"prismatic joint {joint.name!r} has no <limit lower upper>")
        return -np.pi, np.pi
    lo, hi = float(joint.limit.lower), float(joint.limit.upper if joint.limit.upper is not None else 0.0)
    if hi < lo:
        raise ValueError(f"joint {joint.name!r} has lower limit {lo} above upper limit {hi}")
    return lo, hi


def resolve_mesh_path(filename: str, urdf_path: Path) -> Path:
    """Find a URDF ``<mesh filename>`` on disk: relative to the URDF, ``file://`` or ``package://pkg/...``.

    ``package://pkg/rest`` is looked up in every ancestor folder of the URDF that is named ``pkg`` or that
    holds a folder ``pkg``, then relative to the URDF's folder.
    """
    if filename.startswith("file://"):
        filename = filename[len("file://") :]
    if filename.startswith("package://"):
        pkg, _, rest = filename[len("package://") :].partition("/")
        for parent in [urdf_path.parent, *urdf_path.parents]:
            for cand in (parent / rest if parent.name == pkg else None, parent / pkg / rest, parent / rest):
                if cand is not None and cand.is_file():
                    return cand
        return urdf_path.parent / rest
    p = Path(filename)
    return p if p.is_absolute() else urdf_path.parent / p


def load_link_meshes(tree: KinematicTree, prefer: str = "collision", parts_out: list | None = None,
                     mesh_roots=()) -> list:
    """Geometry of every link as one ``trimesh.Trimesh`` in the link frame (None for links without any).

    When ``parts_out`` is a list, it receives per link the list of its geometry elements (one mesh per
    ``<collision>``/``<visual>`` element), e.g. for one bounding box per element. A box, cylinder or sphere
    element's mesh carries ``metadata["primitive"] = (kind, T, half)``: kind "box", "cylinder" (axis z) or
    "sphere", T (4, 4) its frame in the link frame and half (3,) its half extents [m].

    Args:
        tree: the parsed hand.
        prefer: "collision" (visual geometry as fallback) or "visual" (collision as fallback).
        mesh_roots: folders besides the URDF's own (and a ``package://`` path's package folder) that mesh
            files may be read from; a mesh path resolving anywhere else is refused.

    Raises:
        ValueError: a mesh file is missing, outside the allowed folders, or cannot be loaded (the message
            names link and file).
    """
    out = []
    for link in tree.urdf.robot.links:
        parts = []
        for e in _geometry_elements(link, prefer):
            g = e.geometry
            if g is None:
                continue
            prim = None  # exact primitive: (kind, half extents) in the element frame, see PRIMITIVE_KINDS
            if g.box is not None:
                m = trimesh.creation.box(extents=np.asarray(g.box.size, float))
                prim = ("box", 0.5 * np.asarray(g.box.size, float))
            elif g.cylinder is not None:
                r, length = float(g.cylinder.radius), float(g.cylinder.length)
                m = trimesh.creation.cylinder(radius=r, height=length, sections=24)
                prim = ("cylinder", np.array([r, r, 0.5 * length]))
            elif g.sphere is not None:
                r = float(g.sphere.radius)
                m = trimesh.creation.icosphere(subdivisions=2, radius=r)
                prim = ("sphere", np.array([r, r, r]))
            elif g.mesh is not None:
                fpath = _checked_mesh_path(tree, link.name, g.mesh.filename, mesh_roots)
                try:
                    m = trimesh.load(str(fpath), force="mesh")
                except Exception as exc:
                    raise ValueError(f"link {link.name!r}: cannot load mesh {fpath.name}: {exc}") from None
                if not isinstance(m, trimesh.Trimesh) or len(m.faces) == 0:
                    raise ValueError(f"link {link.name!r}: mesh {fpath.name} has no triangles")
                if g.mesh.scale is not None:
                    m.apply_scale(np.broadcast_to(np.asarray(g.mesh.scale, float), (3,)))
                    if np.prod(np.broadcast_to(np.asarray(g.mesh.scale, float), (3,))) < 0:
                        m.invert()
            else:
                continue
            origin = e.origin if e.origin is not None else np.eye(4)
            m.apply_transform(np.asarray(origin, float))
            if prim is not None:
                m.metadata["primitive"] = (prim[0], np.asarray(origin, float).copy(), prim[1])
            parts.append(m)
        out.append(trimesh.util.concatenate(parts) if parts else None)
        if parts_out is not None:
            parts_out.append(parts)
    return out


def _geometry_elements(link, prefer: str) -> list:
    """The ``<collision>`` (or, ``prefer="visual"``, ``<visual>``) elements of a URDF link, the other kind
    when it has none."""
    first, second = (link.collisions, link.visuals) if prefer == "collision" else (link.visuals, link.collisions)
    return first if first else second


def _checked_mesh_path(tree: KinematicTree, link: str, filename: str, mesh_roots=()) -> Path:
    """The file a link's ``<mesh filename>`` names, refused (ValueError naming link and file) when it is
    missing or resolves outside the hand's folder, the ``package://`` folder and ``mesh_roots``."""
    fpath = resolve_mesh_path(filename, tree.path)
    if not fpath.is_file():
        raise ValueError(f"link {link!r}: mesh file not found: {filename} (looked at {fpath})")
    allowed = [tree.path.parent, *map(Path, mesh_roots)]
    if filename.startswith("package://"):  # the ROS package folder the path names
        pkg = filename[len("package://"):].partition("/")[0]
        allowed += [p for p in (tree.path.parent, *tree.path.parents) if p.name == pkg]
        allowed += [p / pkg for p in (tree.path.parent, *tree.path.parents) if (p / pkg).is_dir()]
    real = fpath.resolve()
    if not any(real.is_relative_to(Path(a).resolve()) for a in allowed):
        raise ValueError(f"link {link!r}: mesh path {filename} resolves to {real}, outside the hand's folder "
                         f"{tree.path.parent}; allow its folder with --mesh-root DIR (HandConfig(mesh_roots=...))")
    return fpath


def mesh_files(tree: KinematicTree, prefer: str = "collision", mesh_roots=()) -> list:
    """Every mesh file :func:`load_link_meshes` reads, in its order, as (link, filename as written, Path).

    Raises:
        ValueError: as :func:`load_link_meshes` for a mesh file that is missing or outside the allowed folders.
    """
    out = []
    for link in tree.urdf.robot.links:
        for e in _geometry_elements(link, prefer):
            g = e.geometry
            if g is not None and g.box is None and g.cylinder is None and g.sphere is None and g.mesh is not None:
                out.append((link.name, g.mesh.filename,
                            _checked_mesh_path(tree, link.name, g.mesh.filename, mesh_roots)))
    return out
