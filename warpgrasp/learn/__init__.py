"""A small grasp network with the planner in the loop (DiPGrasp Sec. V-C, "SimpleGrasp"; optional extra ``[torch]``).

    from warpgrasp.learn import GraspNet, TrainConfig, samples_from_dataset, train, predict
    samples = samples_from_dataset("ds/")                      # valid grasps of a warpgrasp dataset folder
    net = GraspNet(hand)                                       # PointNet-style, ~0.15 M parameters
    history = train(net, samples, TrainConfig(epochs=60, joint_epochs=20), planner=planner)
    wrist_pose, joints = predict(net, obj, start_points, start_normals)   # coarse grasps, (G, 7) / (G, J)
    refined = planner.refine(obj, wrist_pose, joints, steps=10)

Modules: ``model`` (the network and its rotation helpers), ``training`` (training samples, the supervised loss,
the joint loss supervised + lambda E* through ``warpgrasp.torch.energy``, prediction). PyTorch is imported only
when one of these names is used, so ``import warpgrasp.learn`` works without it.
"""

from __future__ import annotations

import importlib

__all__ = ["GraspNet", "GraspSamples", "TrainConfig", "matrix_to_quat", "predict", "rotation_6d_to_matrix",
           "samples_from_dataset", "supervised_loss", "train"]

_WHERE = {"GraspNet": "model", "matrix_to_quat": "model", "rotation_6d_to_matrix": "model",
          "GraspSamples": "training", "TrainConfig": "training", "predict": "training",
          "samples_from_dataset": "training", "supervised_loss": "training", "train": "training"}


def __getattr__(name: str):
    if name not in _WHERE:
        raise AttributeError(f"module 'warpgrasp.learn' has no attribute {name!r}")
    return getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)


def __dir__():
    return sorted(set(globals()) | set(__all__))
