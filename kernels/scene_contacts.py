"""Hand-obstacle contacts of validation worlds simulated by MuJoCo Warp (host code in
``warpgrasp.sim.surroundings``).

One thread per MuJoCo Warp contact slot. A contact between a hand geom and an obstacle geom (the table, a
neighbour) raises its world's largest normal force and penetration seen so far, and, when either passes its
limit, records the first step that did. The C MuJoCo backend does the same on the host.
"""

import warp as wp

wp.set_module_options({"enable_backward": False})


@wp.kernel
def hand_obstacle_contacts_kernel(
    step: wp.array[wp.int32],  # (1,) current step index
    nacon: wp.array[wp.int32],  # (1,) contacts detected this step, all worlds together
    contact_geom: wp.array[wp.vec2i],  # (naconmax,) the two geom ids of each contact
    contact_dist: wp.array[wp.float32],  # (naconmax,) signed distance, negative: penetration [m]
    contact_dim: wp.array[wp.int32],  # (naconmax,) contact space dimension (1, 3, 4 or 6)
    contact_efc: wp.array2d[wp.int32],  # (naconmax, nmaxpyramid) constraint rows, -1: none
    contact_world: wp.array[wp.int32],  # (naconmax,) world of each contact
    efc_force: wp.array2d[wp.float32],  # (nworld, njmax) constraint forces [N]
    geom_role: wp.array[wp.int32],  # (ngeom,) 1 hand, 2 obstacle, 0 anything else
    elliptic: int,  # 1: elliptic cones (row 0 is the normal force), 0: pyramidal (normal = sum of the rows)
    max_force: float,  # [N]
    max_depth: float,  # [m]
    # outputs
    out_force: wp.array[wp.float32],  # (W,) largest hand-obstacle normal force so far [N]
    out_depth: wp.array[wp.float32],  # (W,) largest hand-obstacle penetration so far [m]
    out_first: wp.array[wp.int32],  # (W,) first step a limit was passed (large: none yet)
):
    c = wp.tid()
    if c >= nacon[0]:
        return
    g = contact_geom[c]
    if g[0] < 0 or g[1] < 0:
        return
    r0 = geom_role[g[0]]
    r1 = geom_role[g[1]]
    if r0 * r1 != 2:  # not one hand geom and one obstacle geom
        return
    w = contact_world[c]
    force = float(0.0)
    row = contact_efc[c, 0]
    if row >= 0:
        if elliptic != 0:
            force = efc_force[w, row]
        else:
            for k in range(wp.max(2 * (contact_dim[c] - 1), 1)):
                r = contact_efc[c, k]
                if r >= 0:
                    force += efc_force[w, r]
    depth = -contact_dist[c]
    wp.atomic_max(out_force, w, force)
    wp.atomic_max(out_depth, w, depth)
    if force > max_force or depth > max_depth:
        wp.atomic_min(out_first, w, step[0])
