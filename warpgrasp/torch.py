"""PyTorch bridge: E* and the k-step refinement as ``torch.autograd.Function``s (optional extra ``[torch]``).

    import warpgrasp.torch as wgt
    e = wgt.energy(planner, obj, wrist_pose, joints)            # (G,), differentiable in both tensors
    out = wgt.refine(planner, obj, wrist_pose, joints, steps=3)  # out.wrist_pose, out.joints, out.energy

Tensors are wrapped zero-copy (``wp.from_torch``) on the planner's device, which they must be on; the wrist
position and quaternion are strided views of the (G, 7) tensor, and their gradients land in a (G, 7) tensor
the same way. Quaternions are (x, y, z, w), as in Warp. The Warp kernels are float32: float64 tensors are
computed in float32 and the results (and gradients) cast back. Nearest-neighbour matches are piecewise
constant and not differentiated (see ``warpgrasp.refine``).
"""

from __future__ import annotations

import contextlib
from typing import NamedTuple

import warp as wp

try:
    import torch as _torch
except ImportError as exc:  # pragma: no cover - exercised only without torch
    raise ImportError("warpgrasp.torch needs PyTorch: pip install 'warpgrasp[torch]' (or a CPU build of torch)") \
        from exc

__all__ = ["energy", "refine", "Refined"]


class Refined(NamedTuple):
    """Result of :func:`refine`: wrist_pose (G, 7), joints (G, J), energy (G,), in the inputs' dtype."""

    wrist_pose: _torch.Tensor
    joints: _torch.Tensor
    energy: _torch.Tensor


def energy(planner, obj, wrist_pose: _torch.Tensor, joints: _torch.Tensor) -> _torch.Tensor:
    """E* (G,) of grasps (G, 7) [m, (x, y, z, w)] and joints (G, J) [rad or m], differentiable in both.

    The gradient with respect to the quaternion is tangent to the unit sphere (E* normalises it).
    """
    _check(planner, wrist_pose, joints)
    return _Energy.apply((planner, obj), wrist_pose, joints)


def refine(planner, obj, wrist_pose: _torch.Tensor, joints: _torch.Tensor, steps: int = 10, **kwargs) -> Refined:
    """``Planner.refine_arrays`` on tensors: ``steps`` plain gradient steps of E* from (G, 7) / (G, J).

    Differentiable in ``wrist_pose`` and ``joints`` through all three outputs; ``kwargs`` go to
    ``warpgrasp.refine.refine_arrays`` (``rematch_every``, ``fd_step``).
    """
    _check(planner, wrist_pose, joints)
    return Refined(*_Refine.apply((planner, obj, int(steps), kwargs), wrist_pose, joints))


class _Energy(_torch.autograd.Function):
    @staticmethod
    def forward(ctx, problem, wrist_pose, joints):
        planner, obj = problem
        x, grads = _wrap(planner, wrist_pose, joints)
        with _stream(planner):
            tape = wp.Tape()
            with tape:
                e = planner.energy_arrays(obj, *x)
        ctx.tape, ctx.energy, ctx.grads, ctx.dtypes = tape, e, grads, (wrist_pose.dtype, joints.dtype)
        return wp.to_torch(e).to(wrist_pose.dtype).clone()

    @staticmethod
    def backward(ctx, grad_energy):
        with _stream_of(ctx.energy.device):
            ctx.tape.zero()  # backward may run more than once (retain_graph): start from zero gradients
            ctx.tape.backward(grads={ctx.energy: _as_warp(grad_energy, wp.float32)})
        return None, *_grads_out(ctx)


class _Refine(_torch.autograd.Function):
    @staticmethod
    def forward(ctx, problem, wrist_pose, joints):
        planner, obj, steps, kwargs = problem
        x, grads = _wrap(planner, wrist_pose, joints)
        with _stream(planner):
            tape = wp.Tape()
            with tape:
                out = planner.refine_arrays(obj, *x, steps=steps, **kwargs)
        ctx.tape, ctx.out, ctx.grads, ctx.dtypes = tape, out, grads, (wrist_pose.dtype, joints.dtype)
        pose = _torch.cat([wp.to_torch(out.wrist_pos), wp.to_torch(out.wrist_quat)], 1)
        return pose.to(wrist_pose.dtype), wp.to_torch(out.joint_q).to(joints.dtype).clone(), \
            wp.to_torch(out.energy).to(wrist_pose.dtype).clone()

    @staticmethod
    def backward(ctx, grad_pose, grad_joints, grad_energy):
        out, d = ctx.out, ctx.out.energy.device
        seeds = {out.wrist_pos: _as_warp(grad_pose[:, :3], wp.vec3),
                 out.wrist_quat: _as_warp(grad_pose[:, 3:], wp.quat),
                 out.joint_q: _as_warp(grad_joints, wp.float32), out.energy: _as_warp(grad_energy, wp.float32)}
        with _stream_of(d):
            ctx.tape.zero()
            ctx.tape.backward(grads=seeds)
        return None, *_grads_out(ctx)


# ---------------------------------------------------------------------------------------------- helpers
def _check(planner, wrist_pose, joints):
    """ValueError on non-tensors, wrong shapes, other devices, non-float dtypes or NaN/inf."""
    J = len(planner.hand.joint_names)
    for name, t in (("wrist_pose", wrist_pose), ("joints", joints)):
        if not isinstance(t, _torch.Tensor) or not t.is_floating_point():
            raise ValueError(f"{name} must be a floating-point torch.Tensor, got {type(t).__name__}"
                             f"{' of ' + str(t.dtype) if isinstance(t, _torch.Tensor) else ''}")
        device = wp.device_from_torch(t.device)
        if device != planner.device:
            raise ValueError(f"{name} is on {t.device} (Warp {device}), the planner on {planner.device}")
        if not bool(_torch.isfinite(t).all()):
            raise ValueError(f"{name} contains NaN or inf")
    G = wrist_pose.shape[0] if wrist_pose.ndim else 0
    if wrist_pose.ndim != 2 or wrist_pose.shape[1] != 7 or joints.shape != (G, J) or G == 0:
        raise ValueError(f"expected wrist_pose (G, 7) and joints (G, {J}) with G >= 1, got {tuple(wrist_pose.shape)} "
                         f"and {tuple(joints.shape)}")


def _wrap(planner, wrist_pose, joints):
    """Warp views (pos, quat, q) of float32 copies-or-aliases of the inputs, with (G, 7) / (G, J) gradient tensors."""
    pose = wrist_pose.detach().to(_torch.float32).contiguous()
    q = joints.detach().to(_torch.float32).contiguous()
    g_pose, g_q = _torch.zeros_like(pose), _torch.zeros_like(q)
    x = (wp.from_torch(pose[:, :3], dtype=wp.vec3, grad=g_pose[:, :3], requires_grad=True),
         wp.from_torch(pose[:, 3:], dtype=wp.quat, grad=g_pose[:, 3:], requires_grad=True),
         wp.from_torch(q, dtype=wp.float32, grad=g_q, requires_grad=True))
    return x, (pose, q, g_pose, g_q)  # the tensors are kept alive with the views


def _grads_out(ctx):
    _, _, g_pose, g_q = ctx.grads
    return g_pose.to(ctx.dtypes[0]).clone(), g_q.to(ctx.dtypes[1]).clone()  # the buffers are reused


def _as_warp(t, dtype):
    """A float32 contiguous Warp copy-or-alias of an incoming gradient tensor."""
    return wp.from_torch(t.detach().to(_torch.float32).contiguous(), dtype=dtype, requires_grad=False)


@contextlib.contextmanager
def _stream(planner):
    with _stream_of(planner.device):
        yield


@contextlib.contextmanager
def _stream_of(device):
    """Warp work on torch's current stream of ``device`` (CUDA), or nothing to do (CPU)."""
    device = wp.get_device(device)
    if device.is_cuda:
        with wp.ScopedStream(wp.stream_from_torch(wp.device_to_torch(device))):
            yield
    else:
        yield

