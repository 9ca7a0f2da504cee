"""Object pose from a grasp: E* as one term of a differentiable Newton/Warp program.

A Barrett hand holds the bundled can in a planned grasp (descended to E*'s minimum by ``Planner.refine``).
The can is the one free body of a Newton model, and its pose estimate is off by 10 mm and 10 degrees. One
``wp.Tape`` records the whole computation: Newton's ``eval_fk`` (free-joint coordinates -> ``State.body_q``),
a kernel that expresses the hand in the body's frame, the planner's E* there (``Planner.energy_arrays``),
and a loss kernel adding a weak prior towards the estimate. Gradient descent on the joint coordinates with
dloss/djoint_q from that tape seats the can in the hand: E* is one term of the program, and its gradient
reaches ``body_q`` like any other's.

The hand is expressed in the object's frame (rather than the object's points moved into the world): the same
E* exactly, with the object's hash grid fixed and the gradient reaching every part of the pose (the force
closure torque's centre included). E* does not pin the pose down, though: its minimum over the can's pose
is broad (poses 8 mm and 7 degrees from the planned one fit as well), so the descent seats the can where the
grasp fits, not necessarily back at the planned pose.

    python -m warpgrasp.examples.object_pose [--device cpu] [--iterations 40]

Success criteria (``Example.check``, asserted by tests/test_examples.py): E* closes more than 60 % of the gap
between its start value and E* at the planned pose, and ends no higher than 1.05 times the latter.
"""

from __future__ import annotations

import argparse

import newton
import numpy as np
import warp as wp

from warpgrasp import Hand, ObjectCloud, Planner, PlannerConfig
from warpgrasp import transforms as tf
from warpgrasp.assets import ASSETS_DIR

# error of the pose estimate: 10 mm and 10 degrees, both across the can's axis (turning a can about its own
# axis, or sliding it along, barely changes what the hand touches: E* cannot see those)
OFFSET_M = np.array([0.008, -0.006, 0.0])
OFFSET_AXIS, OFFSET_DEG = np.array([1.0, 2.0, 0.0]), 10.0
LR_POS, MAX_POS = 0.05, 0.003  # position step [m per unit gradient] and its bound [m]
LR_ROT, MAX_ROT = 1.0, 0.02  # quaternion step [per unit gradient] and its bound (a 0.04 rad turn)
DECAY = 0.93  # both shrink by this every iteration
W_PRIOR = 0.5  # weight of the prior ||p - p_estimate||^2 [1/m^2]; E* is ~3e-3 here


@wp.kernel
def hand_in_body_kernel(
    body_q: wp.array[wp.transform],  # (bodies,) Newton body poses, world frame
    body: int,
    hand_world: wp.array[wp.transform],  # (G,) wrist poses, world frame
    # outputs
    out_pos: wp.array[wp.vec3],  # (G,) wrist positions in the body frame [m]
    out_quat: wp.array[wp.quat],  # (G,) wrist orientations in the body frame (x, y, z, w)
):
    i = wp.tid()
    X = wp.transform_inverse(body_q[body]) * hand_world[i]
    out_pos[i] = wp.transform_get_translation(X)
    out_quat[i] = wp.transform_get_rotation(X)


@wp.kernel
def loss_kernel(
    energy: wp.array[float],  # (G,) E* of each grasp
    body_q: wp.array[wp.transform],  # (bodies,)
    body: int,
    estimate: wp.vec3,  # estimated body position [m]
    w_prior: float,
    # outputs
    loss: wp.array[float],  # (1,) sum of E* + w_prior |p - estimate|^2
):
    i = wp.tid()
    wp.atomic_add(loss, 0, energy[i])
    if i == 0:
        d = wp.transform_get_translation(body_q[body]) - estimate
        wp.atomic_add(loss, 0, w_prior * wp.dot(d, d))


@wp.kernel(enable_backward=False)
def descend_kernel(
    joint_q: wp.array[float],  # (7,) free joint: position, quaternion (x, y, z, w); updated in place
    grad: wp.array[float],  # (7,) dloss/djoint_q
    lr_pos: float,
    max_pos: float,
    lr_rot: float,
    max_rot: float,
):
    """One bounded gradient step: the position step is at most ``max_pos`` long, the quaternion's (tangent
    to the unit sphere) at most ``max_rot``."""
    dp = -lr_pos * wp.vec3(grad[0], grad[1], grad[2])
    if wp.length(dp) > max_pos:
        dp = dp * (max_pos / wp.length(dp))
    for k in range(3):
        joint_q[k] = joint_q[k] + dp[k]
    r = wp.normalize(wp.quat(joint_q[3], joint_q[4], joint_q[5], joint_q[6]))
    g = wp.quat(grad[3], grad[4], grad[5], grad[6])
    dr = -lr_rot * (g - wp.dot(g, r) * r)
    if wp.length(dr) > max_rot:
        dr = dr * (max_rot / wp.length(dr))
    r = wp.normalize(r + dr)
    for k in range(4):
        joint_q[3 + k] = r[k]


class Example:
    """The can, a planned Barrett grasp holding it, and a Newton model of the can with a wrong pose."""

    def __init__(self, device=None, num_starts: int = 8):
        self.device = wp.get_device(device)
        self.obj = ObjectCloud.from_file(ASSETS_DIR / "objects" / "can.obj", num_points=2048, seed=0)
        self.planner = Planner(Hand.load("barrett"), PlannerConfig(device=self.device))
        grasps = self.planner.plan(self.obj, num_starts=num_starts, seed=0)
        g = int(np.argmax(grasps.valid * (1.0 + grasps.extra["eps"]) - 1e-3 * grasps.energy))  # best, valid first
        # the closing stage leaves the grasp off E*'s minimum: descend to it, so the can's true pose is the
        # minimum the pose descent below should find again
        grasps = self.planner.refine(self.obj, grasps.wrist_pose[g : g + 1], grasps.joint_positions[g : g + 1],
                                     steps=200, closing=False)
        g = 0
        self.q = wp.array(grasps.joint_positions[g : g + 1], dtype=float, device=self.device)

        true = np.array([0.4, 0.1, 0.2, *tf.quat_from_axis_angle(np.array([0.0, 0.0, 1.0]), 0.3)])  # world pose
        hand = tf.pose_to_matrix(true[None])[0] @ tf.pose_to_matrix(grasps.wrist_pose[g : g + 1].astype(np.float64))[0]
        self.hand_world = wp.array([_transform7(tf.matrix_to_pose(hand[None])[0])], dtype=wp.transform,
                                   device=self.device)
        rot = tf.quat_from_axis_angle(OFFSET_AXIS / np.linalg.norm(OFFSET_AXIS), np.radians(OFFSET_DEG))
        start = np.concatenate([true[:3] + OFFSET_M, tf.quat_multiply(rot, true[3:])])
        self.true, self.estimate = true, start

        builder = newton.ModelBuilder()
        self.body = builder.add_body(xform=_transform7(start), label="can")
        lo, hi = self.obj.points.min(0), self.obj.points.max(0)
        builder.add_shape_box(self.body, xform=wp.transform(wp.vec3(*(0.5 * (lo + hi))), wp.quat_identity()),
                              hx=float(0.5 * (hi - lo)[0]), hy=float(0.5 * (hi - lo)[1]), hz=float(0.5 * (hi - lo)[2]))
        self.model = builder.finalize(device=self.device, requires_grad=True)
        self.state = self.model.state(requires_grad=True)
        self.pos = wp.zeros(1, dtype=wp.vec3, device=self.device, requires_grad=True)
        self.quat = wp.zeros(1, dtype=wp.quat, device=self.device, requires_grad=True)
        self.loss = wp.zeros(1, dtype=float, device=self.device, requires_grad=True)
        self.energy = None
        self.log = []
        self.energy_planned = self.loss_at(true) - W_PRIOR * float(np.sum((true[:3] - start[:3]) ** 2))
        """E* of the grasp with the can at the planned pose (the reference of ``check``)."""

    def forward(self):
        """The taped program: joint_q -> body_q -> hand in the body frame -> E* -> loss."""
        self.loss.zero_()
        newton.eval_fk(self.model, self.model.joint_q, self.model.joint_qd, self.state)
        wp.launch(hand_in_body_kernel, 1, inputs=[self.state.body_q, self.body, self.hand_world],
                  outputs=[self.pos, self.quat], device=self.device)
        self.energy = self.planner.energy_arrays(self.obj, self.pos, self.quat, self.q)
        wp.launch(loss_kernel, 1,
                  inputs=[self.energy, self.state.body_q, self.body, wp.vec3(*self.estimate[:3]), W_PRIOR],
                  outputs=[self.loss], device=self.device)

    def loss_at(self, pose: np.ndarray) -> float:
        """The loss with the free joint at ``pose`` (7,) [m, (x, y, z, w)], leaving the joint where it was."""
        before = self.model.joint_q.numpy().copy()
        self.model.joint_q.assign(np.asarray(pose, np.float32))
        self.forward()
        self.model.joint_q.assign(before)
        return float(self.loss.numpy()[0])

    def step(self):
        tape = wp.Tape()
        with tape:
            self.forward()
        tape.backward(loss=self.loss)
        self.log.append((float(self.energy.numpy()[0]), *self.errors()))
        a = DECAY ** (len(self.log) - 1)
        wp.launch(descend_kernel, 1, inputs=[self.model.joint_q, self.model.joint_q.grad, a * LR_POS, a * MAX_POS,
                                             a * LR_ROT, a * MAX_ROT], device=self.device)
        tape.zero()

    def errors(self) -> tuple[float, float]:
        """Position [mm] and angle [deg] of the body pose away from the planned pose."""
        q = self.model.joint_q.numpy().astype(np.float64)
        dot = abs(float(np.dot(q[3:] / np.linalg.norm(q[3:]), self.true[3:])))
        return 1000 * float(np.linalg.norm(q[:3] - self.true[:3])), float(np.degrees(2 * np.arccos(min(dot, 1.0))))

    def check(self):
        """The success criteria of the module docstring (AssertionError otherwise)."""
        e0, e1, ep = self.log[0][0], self.log[-1][0], self.energy_planned
        assert e1 - ep < 0.4 * (e0 - ep), f"E* fell only from {e0:.4g} to {e1:.4g} (planned pose {ep:.4g})"
        assert e1 <= 1.05 * self.energy_planned, f"E* {e1:.4g} above the planned pose's {self.energy_planned:.4g}"


def _transform7(pose) -> wp.transform:
    pose = np.asarray(pose, np.float32)
    return wp.transform(wp.vec3(*pose[:3]), wp.quat(*pose[3:]))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--device", default=None, help="Warp device (default: Warp's default device)")
    parser.add_argument("--iterations", type=int, default=40)
    args = parser.parse_args(argv)
    with wp.ScopedDevice(args.device):
        example = Example(args.device)
        print(f"E* with the can at the planned pose: {example.energy_planned:.5f}")
        for it in range(args.iterations):
            example.step()
            if it % 5 == 0 or it == args.iterations - 1:
                e, p, a = example.log[-1]
                print(f"iteration {it:3d}   E* {e:.5f}   off the planned pose by {p:5.1f} mm, {a:5.2f} deg")
        example.check()
    return example


if __name__ == "__main__":
    main()
