"""The closing stage's kernels (auto-grasp): every closing joint advances until a link it moves touches the
object, backing off and halving its step when one overshoots (gaps from ``kernels.contact``); coupled fingers
are centred by moving the wrist."""

import warp as wp

from .contact import CLOSE_LIMIT, CLOSE_MOVING, CLOSE_TOUCHING, NO_GAP, HandLinks, joint_gap
from .fk import MAX_DEPTH, HandData, joint_lever


@wp.struct
class CoupledFingers:
    """Fingertips that one closing joint moves towards each other (read-only;
    ``warpgrasp.stages.closing.coupled_fingers``)."""

    tip_body: wp.array[int]  # (T,) fingertip bodies
    tip_links: wp.array2d[int]  # (T, L) 1 for the links on the chain from the palm to fingertip t


@wp.kernel(enable_backward=False)
def closing_step_kernel(
    links: HandLinks,
    link_gap: wp.array2d[float],  # (B, L)
    lower: wp.array[float],  # (J,)
    upper: wp.array[float],  # (J,)
    contact_tol: float,  # a link this close to the object touches it [m]
    penetration_tol: float,  # a link this deep in the object overshot [m]
    active: wp.array[int],  # (B,)
    # state, updated in place
    q: wp.array2d[float],  # (B, J)
    step: wp.array2d[float],  # (B, J) current step of each joint [rad or m], halved on overshoot
    state: wp.array2d[int],  # (B, J) CLOSE_MOVING, CLOSE_TOUCHING or CLOSE_LIMIT
):
    """One step of the auto-grasp: every moving joint whose links are all clear of the object advances by
    its step; a joint whose links touch stops; one whose links overshot into the object backs off by half
    its last step and halves it. Proximal joints stop when any link below them touches, distal ones go on,
    so fingers wrap."""
    b, j = wp.tid()
    if active[b] == 0 or links.closes[j] == 0 or state[b, j] != CLOSE_MOVING:
        return
    g = joint_gap(links, link_gap, b, j)
    s = step[b, j]
    v = q[b, j]
    if g < -penetration_tol:
        s = 0.5 * s
        v = v - links.sign[j] * s
        step[b, j] = s
    elif g <= contact_tol:
        state[b, j] = CLOSE_TOUCHING
        return
    else:
        v = v + links.sign[j] * s
    if v >= upper[j] or v <= lower[j]:
        state[b, j] = CLOSE_LIMIT
    q[b, j] = wp.clamp(v, lower[j], upper[j])


@wp.kernel(enable_backward=False)
def closing_restore_kernel(
    links: HandLinks,
    link_gap: wp.array2d[float],  # (B, L)
    contact_tol: float,  # [m]
    q_before: wp.array2d[float],  # (B, J) joints before the closing stage
    active: wp.array[int],  # (B,)
    # outputs
    q: wp.array2d[float],  # (B, J) closing joints none of whose links touch go back to q_before
):
    b, j = wp.tid()
    if active[b] == 0 or links.closes[j] == 0:
        return
    if joint_gap(links, link_gap, b, j) > contact_tol:
        q[b, j] = q_before[b, j]


@wp.kernel(enable_backward=False)
def closing_moving_kernel(
    links: HandLinks,
    live: wp.array[int],  # (B,)
    state: wp.array2d[int],  # (B, J) closing state per joint
    # output
    moving: wp.array[int],  # (B,) 1: live and some closing joint still moving
):
    """The closing stage's active mask: live starts with a closing joint still moving."""
    b = wp.tid()
    m = int(0)
    if live[b] != 0:
        for j in range(state.shape[1]):
            if links.closes[j] != 0 and state[b, j] == CLOSE_MOVING:
                m = 1
    moving[b] = m


@wp.kernel(enable_backward=False)
def closing_moved_kernel(
    links: HandLinks,
    q: wp.array2d[float],  # (B, J) joints now [rad or m]
    active: wp.array[int],  # (B,) hypotheses about to be measured
    # outputs
    q_measured: wp.array2d[float],  # (B, J) joints at each hypothesis' last measurement; becomes q where active
    point_mask: wp.array2d[int],  # (B, P) 1 for the samples of links a joint moved since then
    shape_mask: wp.array2d[int],  # (B, K) 1 for the shapes of those links
):
    """Which samples and shapes of hypothesis b moved since its last measurement: those of the links below a
    joint whose value changed (the closing stage re-measures only these; the rest keep their gaps exactly)."""
    b = wp.tid()
    if active[b] == 0:
        return
    for l in range(links.link_point_start.shape[0] - 1):
        m = int(0)
        for j in range(q.shape[1]):
            if links.joint_links[j, l] != 0 and q[b, j] != q_measured[b, j]:
                m = 1
        for p in range(links.link_point_start[l], links.link_point_start[l + 1]):
            point_mask[b, p] = m
        for k in range(links.link_shape_start[l], links.link_shape_start[l + 1]):
            shape_mask[b, k] = m
    for j in range(q.shape[1]):
        q_measured[b, j] = q[b, j]


@wp.kernel(enable_backward=False)
def center_step_kernel(
    hand: HandData,
    links: HandLinks,
    fingers: CoupledFingers,
    link_gap: wp.array2d[float],  # (B, L) [m]
    body_X: wp.array2d[wp.transform],  # (B, NB) body poses of the gaps
    contact_tol: float,  # [m]
    max_shift: float,  # largest wrist shift of one step [m]
    step0: wp.array[float],  # (J,) first closing step of each joint [rad or m]
    active: wp.array[int],  # (B,)
    # state, updated in place
    wrist_pos: wp.array[wp.vec3],  # (B,) [m]
    state: wp.array2d[int],  # (B, J) closing state; a centred joint moves again
    step: wp.array2d[float],  # (B, J) closing steps; a centred joint's starts over
):
    """Centring of coupled fingers: a closing joint that moves several fingertips whose closing motions oppose
    (a parallel jaw, a mimic-coupled gripper) stops as soon as one of them touches. Then the wrist shifts along
    the far finger's closing motion by half the difference of the two fingers' gaps, so both reach the object
    together, and the joint closes on."""
    b = wp.tid()
    if active[b] == 0:
        return
    for j in range(state.shape[1]):
        if links.closes[j] == 0 or state[b, j] != CLOSE_TOUCHING:
            continue
        near = float(NO_GAP)
        far = float(-1.0)
        v_near = wp.vec3(0.0)
        v_far = wp.vec3(0.0)
        for t in range(fingers.tip_body.shape[0]):
            k = fingers.tip_body[t]
            g = float(NO_GAP)
            moved = int(0)
            for l in range(link_gap.shape[1]):
                if fingers.tip_links[t, l] != 0 and links.joint_links[j, l] != 0:
                    g = wp.min(g, link_gap[b, l])
                    moved = 1
            if moved == 0:
                continue
            v = wp.vec3(0.0)  # closing velocity of the fingertip's origin per unit joint motion
            for d in range(wp.static(MAX_DEPTH)):
                jb = hand.body_chain[k, d]
                if jb > 0 and hand.body_dof[jb] == j:
                    v += links.sign[j] * joint_lever(hand, body_X, b, jb, wp.transform_get_translation(body_X[b, k]))
            if g < near:
                near = g
                v_near = v
            if g > far:
                far = g
                v_far = v
        if near <= contact_tol and far > contact_tol and wp.dot(v_near, v_far) < 0.0 and wp.length(v_far) > 0.0:
            shift = wp.min(0.5 * (wp.min(far, 1.0) - near), max_shift)
            wrist_pos[b] = wrist_pos[b] + shift * wp.normalize(v_far)
            state[b, j] = CLOSE_MOVING
            step[b, j] = wp.min(step0[j], shift / wp.length(v_far))  # no farther than the gap that is left
