"""The approach stage's kernels: the wrist moves along its approach axis until the hand touches the object
(a bracketing search on the nearest link's gap, ``kernels.contact``), with pre-shaping among obstacles."""

import warp as wp

from .contact import CLOSE_MOVING, CLOSE_TOUCHING, NO_GAP, HandLinks, joint_gap


@wp.kernel(enable_backward=False)
def approach_step_kernel(
    link_gap: wp.array2d[float],  # (B, L)
    approach: wp.vec3,  # approach direction in the hand's root frame (unit)
    contact_tol: float,  # the hand touches when its nearest link is this close [m]
    penetration_tol: float,  # and overshot when a link is this deep [m]
    active: wp.array[int],  # (B,)
    hold: wp.array[int],  # (B,) 1: the fingers were just pre-shaped, skip this step
    # state, updated in place
    wrist_pos: wp.array[wp.vec3],  # (B,) [m]
    wrist_quat: wp.array[wp.quat],  # (B,)
    step: wp.array[float],  # (B,) current step along the approach [m], > 0
    state: wp.array[int],  # (B,) CLOSE_MOVING until the hand touches (CLOSE_TOUCHING)
    last: wp.array[int],  # (B,) last move: +1 forward, -1 back, 0 none yet
):
    """One step of the approach: the wrist moves along its approach axis until its nearest link touches the
    object. An overlap moves it back; each reversal of direction halves the step (a bracketing search), so
    a hand that starts overlapping backs out by whole steps first."""
    b = wp.tid()
    if active[b] == 0 or state[b] != CLOSE_MOVING or hold[b] != 0:
        return
    g = float(NO_GAP)
    for l in range(link_gap.shape[1]):
        g = wp.min(g, link_gap[b, l])
    s = step[b]
    d = wp.quat_rotate(wp.normalize(wrist_quat[b]), approach)
    if g < -penetration_tol:
        if last[b] == 1:
            s = 0.5 * s
        wrist_pos[b] = wrist_pos[b] - d * s
        last[b] = -1
    elif g <= contact_tol:
        state[b] = CLOSE_TOUCHING
    else:
        if last[b] == -1:
            s = 0.5 * s
        wrist_pos[b] = wrist_pos[b] + d * s
        last[b] = 1
    step[b] = s


@wp.kernel(enable_backward=False)
def approach_moving_kernel(
    live: wp.array[int],  # (B,)
    state: wp.array[int],  # (B,) approach state
    # output
    moving: wp.array[int],  # (B,) 1: live and still approaching
):
    """The approach's active mask: live starts that have not touched yet."""
    b = wp.tid()
    moving[b] = wp.where(live[b] != 0 and state[b] == CLOSE_MOVING, 1, 0)


@wp.kernel(enable_backward=False)
def preshape_step_kernel(
    links: HandLinks,
    object_gap: wp.array2d[float],  # (B, L) gaps to the object [m]
    obstacle_gap: wp.array2d[float],  # (B, L) gaps to the obstacles [m]
    lower: wp.array[float],  # (J,)
    upper: wp.array[float],  # (J,)
    contact_tol: float,  # [m]
    step: wp.array[float],  # (J,) joint step of one pre-shaping move [rad or m]
    active: wp.array[int],  # (B,)
    # state, updated in place
    q: wp.array2d[float],  # (B, J)
    approach_state: wp.array[int],  # (B,) set back to CLOSE_MOVING when a joint curled
    curled: wp.array[int],  # (B,) 1 when this call curled a joint (the approach holds still this step)
):
    """Pre-shaping during the approach among obstacles: while the hand does not touch the object, every
    closing joint whose links touch an obstacle (a table under a small object) closes by one step, so the
    fingers curl over the obstacle instead of stopping the approach there."""
    b = wp.tid()
    curled[b] = 0
    if active[b] == 0:
        return
    g_obj = float(NO_GAP)
    for l in range(object_gap.shape[1]):
        g_obj = wp.min(g_obj, object_gap[b, l])
    if g_obj <= contact_tol:
        return
    moved = int(0)
    for j in range(q.shape[1]):
        if links.closes[j] == 0 or joint_gap(links, obstacle_gap, b, j) > contact_tol:
            continue
        v = wp.clamp(q[b, j] + links.sign[j] * step[j], lower[j], upper[j])
        if v != q[b, j]:
            q[b, j] = v
            moved = 1
    if moved == 1:
        curled[b] = 1
        approach_state[b] = CLOSE_MOVING


@wp.kernel(enable_backward=False)
def reopen_sweep_kernel(
    links: HandLinks,
    obstacle_gap: wp.array2d[float],  # (B, L) gaps to the obstacles at the current joints [m]
    start_gap: wp.array2d[float],  # (B, L) gaps to the obstacles at q_from [m]
    q_from: wp.array2d[float],  # (B, J) where the opening starts (the descent's or the grasp's joints) [rad or m]
    q_to: wp.array2d[float],  # (B, J) where it would end (the open hand, the pregrasp) [rad or m]
    clearance: float,  # a link nearer than this to an obstacle (and nearer than at q_from) [m]
    share_now: float,  # share of the way to q_to the current joints were set to
    share_next: float,  # share the joints still clear try next
    active: wp.array[int],  # (B,)
    # state, updated in place
    blocked: wp.array2d[int],  # (B, J) 1 once a joint's opening met an obstacle
    opening: wp.array2d[float],  # (B, J) share of the way from q_from to q_to found clear
    q: wp.array2d[float],  # (B, J)
):
    """One round of an opening among obstacles: the closing joints open from ``q_from`` towards ``q_to`` in
    shares, and a joint stops at the last share at which its links stayed at least ``clearance`` (or as far as
    at ``q_from``) from every obstacle, so the path back to ``q_from`` is clear as well; a finger beside the
    table keeps part of its curl, the others open all the way."""
    b = wp.tid()
    if active[b] == 0:
        return
    for j in range(q.shape[1]):
        if links.closes[j] == 0 or blocked[b, j] != 0:
            continue
        t = share_next
        if joint_gap(links, obstacle_gap, b, j) < wp.min(clearance, joint_gap(links, start_gap, b, j)):
            blocked[b, j] = 1
            t = opening[b, j]
        else:
            opening[b, j] = share_now
        q[b, j] = q_from[b, j] + t * (q_to[b, j] - q_from[b, j])
