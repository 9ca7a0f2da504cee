"""Batched forward kinematics of a hand: body poses per (start, body), surface points per (start, point).

Bodies are the root link plus the child of every moving joint (fixed joints are folded in on the host,
see ``warpgrasp.urdf``). Each body's pose is composed by walking its precomputed chain of moving
ancestors, unrolled ``MAX_DEPTH`` times, so the kernel is fully parallel and differentiable by ``wp.Tape``.
"""

import warp as wp

from .math import JOINT_PRISMATIC, JOINT_REVOLUTE, joint_transform, wrist_transform

MAX_DEPTH = 8  # must equal warpgrasp.urdf.MAX_DEPTH


@wp.struct
class HandData:
    """Read-only arrays describing one hand (filled by ``warpgrasp.hand.Hand.device_data``)."""

    body_X_p: wp.array[wp.transform]  # (NB,) joint frame in the parent body
    body_axis: wp.array[wp.vec3]  # (NB,) unit joint axis in the joint frame
    body_type: wp.array[int]  # (NB,) JOINT_*
    body_dof: wp.array[int]  # (NB,) actuated joint index, -1 for the root
    body_mult: wp.array[float]  # (NB,) joint value = mult * q[dof] + offset
    body_offset: wp.array[float]  # (NB,)
    body_chain: wp.array2d[int]  # (NB, MAX_DEPTH) moving ancestors from the body up, -1 padded
    point_local: wp.array[wp.vec3]  # (P,) surface samples in their body frame [m]
    normal_local: wp.array[wp.vec3]  # (P,) outward unit normals in the body frame
    point_body: wp.array[int]  # (P,) body of each sample
    point_link: wp.array[int]  # (P,) URDF link of each sample
    point_weight: wp.array[float]  # (P,) palmar weight (0 on the dorsal side)
    body_points: wp.array[int]  # (P,) sample indices grouped by body
    body_point_start: wp.array[int]  # (NB + 1,) body k's samples: body_points[start[k]:start[k + 1]]
    palmar_points: wp.array[int]  # (M,) indices of the samples with a palmar weight > 0, ascending


@wp.func
def body_pose(hand: HandData, X_wrist: wp.transform, q: wp.array2d[float], b: int, k: int):
    """World pose of body ``k`` of start ``b`` for joints ``q[b]`` and wrist pose ``X_wrist``."""
    X = wp.transform_identity()
    for d in range(wp.static(MAX_DEPTH)):
        j = hand.body_chain[k, d]
        if j > 0:
            value = hand.body_mult[j] * q[b, hand.body_dof[j]] + hand.body_offset[j]
            X = hand.body_X_p[j] * joint_transform(hand.body_type[j], hand.body_axis[j], value) * X
    return X_wrist * X


@wp.kernel
def fk_bodies_kernel(
    hand: HandData,
    wrist_pos: wp.array[wp.vec3],  # (B,) [m]
    wrist_quat: wp.array[wp.quat],  # (B,) (x, y, z, w), normalised here
    wrist_dw: wp.array[wp.vec3],  # (B,) rotation offset [rad], zero outside differentiation
    q: wp.array2d[float],  # (B, J) actuated joints [rad or m]
    # outputs
    out_body_X: wp.array2d[wp.transform],  # (B, NB) body poses in the object frame
):
    b, k = wp.tid()
    X_wrist = wrist_transform(wrist_pos[b], wrist_quat[b], wrist_dw[b])
    out_body_X[b, k] = body_pose(hand, X_wrist, q, b, k)


@wp.kernel
def hand_points_kernel(
    hand: HandData,
    body_X: wp.array2d[wp.transform],  # (B, NB)
    # outputs
    out_points: wp.array2d[wp.vec3],  # (B, P) surface samples in the object frame [m]
    out_normals: wp.array2d[wp.vec3],  # (B, P) outward unit normals
):
    b, p = wp.tid()
    X = body_X[b, hand.point_body[p]]
    out_points[b, p] = wp.transform_point(X, hand.point_local[p])
    out_normals[b, p] = wp.transform_vector(X, hand.normal_local[p])


@wp.func
def joint_lever(hand: HandData, body_X: wp.array2d[wp.transform], b: int, jb: int, p: wp.vec3):
    """J_j . f = dot(lever, f) for a force at ``p`` on a body below joint body ``jb``: the joint's
    mult x (a x (p - o)) (revolute) or mult x a (prismatic), world frame."""
    Xj = body_X[b, jb]
    a = wp.quat_rotate(wp.transform_get_rotation(Xj), hand.body_axis[jb])
    v = wp.vec3(0.0)
    if hand.body_type[jb] == JOINT_REVOLUTE:
        v = wp.cross(a, p - wp.transform_get_translation(Xj))
    elif hand.body_type[jb] == JOINT_PRISMATIC:
        v = a
    return hand.body_mult[jb] * v
