"""Many-world Newton models without Newton's per-world ``finalize`` cost (used by :mod:`warpgrasp.sim`).

``ModelBuilder.replicate(builder, W).finalize()`` runs Python loops over every shape, joint and body of all
W worlds: on a 2-core CPU about 2 ms per world for the bundled Barrett hand (68 shapes), which dominated
the model build of a validation batch. But ``replicate`` makes W copies of one world, so every array of
the finalized model is one world's block repeated with index offsets. :class:`ModelTiler` finalizes 1 and
2 copies, reads off each value's rule (the one-world block, the per-world offset, any fixed head or tail
element such as the end of a prefix sum), and builds the W-world model from those rules in numpy.

The rules are checked, not assumed: the tiler also finalizes 3 copies and compares the tiled 3-world model
with it, value by value (every array bit for bit, every count, list and nested container; pointer
arrays by the pattern of which entries share a resource). Only when all agree is the tiler ``ok``; else
:class:`~warpgrasp.sim.worlds.WorldBatch` finalizes as before and ``reason`` names the value that did not
fit (for example a new Newton release adding a structure the rules cannot express). Device resources
(``wp.Mesh`` geometry, SDFs) are shared with the one-world model, which the tiled model keeps alive; the
shape BVH is rebuilt on the tiled model exactly as ``finalize`` builds it.

Upstream hook that would make this module unnecessary: ``ModelBuilder.finalize`` tiling replicated worlds
itself (finalize one world, tile on the device).
"""

from __future__ import annotations

import copy
import enum

import numpy as np
import warp as wp

__all__ = ["ModelTiler", "finalized_model"]

_SKIP = ("bvh_", "_bvh_")  # rebuilt by Model.bvh_build_shapes on the tiled model, as finalize does
# deprecated attribute aliases are closures over the model they were made for: the tiled model has none
_DROPPED = ("_deprecated_aliases",)
_SHARED = ("_mesh_keep_alive", "_generated_sdf_edge_meshes", "heightfield_meshes", "device")  # M1's objects


class _Mismatch(Exception):
    pass


def _diff(x, y):
    """y - x, exactly 0 where the two agree (inf and NaN entries included)."""
    if x.dtype.kind != "f":
        return y - x
    with np.errstate(invalid="ignore", over="ignore"):
        return np.where((x == y) | (np.isnan(x) & np.isnan(y)), 0, y - x).astype(x.dtype)


def _equal(x, y) -> bool:
    return x.shape == y.shape and np.array_equal(x, y, equal_nan=x.dtype.kind == "f")


def _array_rule(a1: np.ndarray, a2: np.ndarray, pointer: bool):
    """Candidate rules for a (L1, ...) and (L2, ...) array: (layout, block, offset, fixed, fixed_step)."""
    n1, n2 = len(a1), len(a2)
    a, c = n2 - n1, 2 * n1 - n2  # block length per world, fixed elements
    if a < 0 or c < 0 or a1.shape[1:] != a2.shape[1:]:
        return []
    wide = np.int64 if a1.dtype.kind in "iub" and not pointer else a1.dtype
    x1, x2 = a1.astype(wide), a2.astype(wide)
    zero = lambda x: np.zeros_like(x)  # noqa: E731
    rules = []
    # blocks, then the fixed tail (e.g. the end of a prefix sum)
    b, t1, t2 = x1[:a], x1[a:], x2[2 * a:]
    d = zero(b) if pointer else _diff(b, x2[a:2 * a])
    e = zero(t1) if pointer else _diff(t1, t2)
    rules.append(("tail", b, d, t1 - e, e))
    if c:  # the fixed head first (e.g. a leading zero of per-world counts)
        h1, h2, b = x1[:c], x2[:c], x1[c:]
        d = zero(b) if pointer else _diff(b, x2[c + a:])
        e = zero(h1) if pointer else _diff(h1, h2)
        rules.append(("head", b, d, h1 - e, e))
    return rules


def _apply_array(rule, w: int, dtype) -> np.ndarray:
    layout, b, d, f, e = rule
    k = np.arange(w).reshape((w,) + (1,) * b.ndim)
    blocks = [(b[None] + k * d[None]).reshape((w * len(b),) + b.shape[1:])] if len(b) else []
    fixed = [f + w * e] if len(f) else []
    parts = blocks + fixed if layout == "tail" else fixed + blocks
    return (np.concatenate(parts) if parts else b[:0]).astype(dtype, copy=False)


def _pick_rule(n1: np.ndarray, n2: np.ndarray, n3: np.ndarray, pointer: bool, path: str):
    """The candidate rule of ``_array_rule`` that rebuilds the 2- and 3-world arrays (pointer arrays: the
    3-world one's sharing pattern)."""
    for rule in _array_rule(n1, n2, pointer):
        if pointer:
            if _same_pattern(_apply_array(rule, 3, n1.dtype), n3):
                return rule
        elif _equal(_apply_array(rule, 2, n1.dtype), n2) and _equal(_apply_array(rule, 3, n1.dtype), n3):
            return rule
    raise _Mismatch(f"{path}: array is not one world's block tiled with offsets")


def _repeat_list(v1, layout: str, a: int, c: int, w: int) -> list:
    """A one-world list's ``w``-world version: its ``a`` per-world items repeated, its ``c`` fixed ones kept
    after (``layout`` "tail") or before ("head") them."""
    return list(v1[:a]) * w + list(v1[a:]) if layout == "tail" else list(v1[:c]) + list(v1[c:]) * w


def _same_pattern(x: np.ndarray, y: np.ndarray) -> bool:
    """Equal shapes and the same entries equal to each other (pointer arrays of distinct models)."""
    if x.shape != y.shape:
        return False
    _, ix = np.unique(x.reshape(len(x), -1), axis=0, return_inverse=True)
    _, iy = np.unique(y.reshape(len(y), -1), axis=0, return_inverse=True)
    return np.array_equal(ix.ravel(), iy.ravel()) if len(x) else True


def finalized_model(builder, world_count: int, device, prepare=None):
    """``world_count`` copies of the one-world ``builder`` replicated into a zero-gravity scene (``prepare``
    called on it first) and finalized by Newton on ``device``."""
    import newton  # heavy (seconds to import), needed by the simulation only

    scene = newton.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    if prepare is not None:
        prepare(scene)
    scene.replicate(builder, int(world_count))
    return scene.finalize(device=device)


class ModelTiler:
    """Builds ``W``-world models of one one-world builder by tiling (see the module docstring).

    Args:
        builder: the one-world ``newton.ModelBuilder`` (the validation template).
        device: Warp device of the models.
        prepare: called with every fresh empty scene ``ModelBuilder`` before replication (e.g. to register
            MuJoCo's custom attributes), as the finalized path does.

    Attributes:
        ok: the tiled 3-world model equals the finalized one; :meth:`model` may be used.
        reason: why not, when not ``ok``.
    """

    def __init__(self, builder, device, prepare=None):
        self.builder, self.device, self.prepare = builder, device, prepare
        self.m1 = self.finalized(1)
        m2, m3 = self.finalized(2), self.finalized(3)
        self.ok, self.reason = True, ""
        try:
            self._rules = self._infer(self.m1, m2, m3, "model")
            self._compare(self.model(3), m3, "model")
        except _Mismatch as exc:
            self.ok, self.reason = False, str(exc)
        except Exception as exc:  # a structure these rules never met (e.g. a new Newton release): finalize instead
            self.ok, self.reason = False, f"model values could not be tiled ({type(exc).__name__}: {exc})"

    def verify(self, w: int) -> None:
        """Compare the tiled ``w``-world model with Newton's finalized one, value by value.

        Raises:
            ValueError: naming the first value that differs.
        """
        try:
            self._compare(self.model(w), self.finalized(w), "model")
        except _Mismatch as exc:
            raise ValueError(str(exc)) from None

    def finalized(self, w: int):
        """``w`` replicated worlds finalized by Newton (the reference path)."""
        return finalized_model(self.builder, w, self.device, self.prepare)

    # ------------------------------------------------------------------------------------------ rules
    def _infer(self, v1, v2, v3, path):
        """A rule for one value from its 1-, 2- and 3-world versions (3 picks between candidate layouts)."""
        if isinstance(v1, wp.array):
            if not isinstance(v2, wp.array) or v1.dtype != v2.dtype or v1.ndim != v2.ndim:
                raise _Mismatch(f"{path}: array type changes with the world count")
            pointer = v1.dtype == wp.uint64
            n1, n2, n3 = v1.numpy(), v2.numpy(), v3.numpy()
            if n1.dtype.names is not None:  # arrays of structs (e.g. Gaussians): only world-independent ones
                if n1.tobytes() == n2.tobytes() == n3.tobytes():
                    return ("shared", v1)
                raise _Mismatch(f"{path}: array of structs changes with the world count")
            return ("array", _pick_rule(n1, n2, n3, pointer, path), v1.dtype, n1.dtype, v1.requires_grad)
        if isinstance(v1, (bool, float, str, type(None), enum.Enum)) or type(v1).__name__ in ("Device",):
            if not (v1 == v2 == v3 or v1 is v2 is v3):
                raise _Mismatch(f"{path}: {type(v1).__name__} value changes with the world count")
            return ("same", v1)
        if isinstance(v1, (int, np.integer)):
            d = v2 - v1
            if v3 != v1 + 2 * d:
                raise _Mismatch(f"{path}: count is not affine in the world count")
            return ("int", int(v1) - int(d), int(d), type(v1))
        if isinstance(v1, np.ndarray):
            return ("ndarray", _pick_rule(v1, v2, v3, False, path), v1.dtype)
        if isinstance(v1, (list, tuple)):
            n1, n2 = len(v1), len(v2)
            a, c = n2 - n1, 2 * n1 - n2
            if a < 0 or c < 0:
                raise _Mismatch(f"{path}: list length is not affine in the world count")
            for layout in ("tail", "head"):
                cand = _repeat_list(v1, layout, a, c, 3)
                if len(cand) == len(v3) and all(_plain_equal(x, y) for x, y in zip(cand, v3, strict=True)):
                    return ("list", layout, a, c, type(v1))
            raise _Mismatch(f"{path}: list is not one world's items repeated")
        if isinstance(v1, dict):
            if path.endswith(".body_shapes"):
                return ("body_shapes",)
            if not (v1.keys() == v2.keys() == v3.keys()):
                raise _Mismatch(f"{path}: dict keys change with the world count")
            return ("dict", {k: self._infer(v1[k], v2[k], v3[k], f"{path}[{k!r}]") for k in v1})
        if isinstance(v1, set):
            if not (v1 == v2 == v3):
                raise _Mismatch(f"{path}: set changes with the world count")
            return ("same", v1)
        if _is_struct(v1):  # a Warp struct of device views: only world-independent ones are supported
            if all(_struct_field_equal(v1, v, k) for k in v1._cls.vars for v in (v2, v3)):
                return ("same", v1)
            raise _Mismatch(f"{path}: Warp struct changes with the world count")
        if hasattr(v1, "__dict__") and type(v1).__module__.startswith(("newton", "warp")):
            if type(v1).__name__ in ("Mesh", "Bvh", "Volume", "Runtime"):
                return ("shared", v1)
            if type(v1).__eq__ is not object.__eq__ and _plain_equal(v1, v2) and _plain_equal(v1, v3):
                return ("same", v1)  # e.g. Newton's frozen attribute specs
            rules = {}
            for k, x in vars(v1).items():
                if any(k.startswith(p) for p in _SKIP) or k in _SHARED or k in _DROPPED:
                    rules[k] = ("shared", x) if k in _SHARED else ("empty",) if k in _DROPPED else ("skip",)
                    continue
                rules[k] = self._infer(x, getattr(v2, k), getattr(v3, k), f"{path}.{k}")
            return ("object", rules)
        slots = getattr(type(v1), "__slots__", None)
        if slots is not None and not hasattr(v1, "__dict__") and type(v1) is type(v2) is type(v3):
            # small slotted markers (e.g. Newton's UnavailableAttribute): world-independent when equal
            if all(_plain_equal(getattr(v1, k, None), getattr(v, k, None)) for k in slots for v in (v2, v3)):
                return ("same", v1)
        raise _Mismatch(f"{path}: no tiling rule for a {type(v1).__name__}")

    def _build(self, rule, v1, w, memo):
        kind = rule[0]
        if kind in ("same", "shared"):
            return v1
        if kind == "body_shapes":
            return {}  # rebuilt from the tiled shape_body in model()
        if kind == "empty":
            return type(v1)()
        if kind == "int":
            return rule[3](rule[1] + w * rule[2])
        if kind == "array":
            key = id(v1)  # arrays the model shares between attributes stay shared
            if key not in memo:
                memo[key] = wp.array(_apply_array(rule[1], w, rule[3]), dtype=rule[2], device=self.device,
                                     requires_grad=rule[4])
            return memo[key]
        if kind == "ndarray":
            return _apply_array(rule[1], w, rule[2])
        if kind == "list":
            _, layout, a, c, typ = rule
            return typ(_repeat_list(v1, layout, a, c, w))
        if kind == "dict":
            return {k: self._build(r, v1[k], w, memo) for k, r in rule[1].items()}
        if kind == "object":
            out = copy.copy(v1)
            for k, r in rule[1].items():
                if r[0] != "skip":
                    object.__setattr__(out, k, self._build(r, getattr(v1, k), w, memo))
            return out
        raise AssertionError(kind)

    def model(self, w: int):
        """The ``w``-world model (valid only when :attr:`ok`; the 3-world check uses it before that)."""
        m = self._build(self._rules, self.m1, int(w), {})
        m.body_shapes = {b: [] for b in range(-1, m.body_count)}
        for s, b in enumerate(m.shape_body.numpy().tolist()):
            m.body_shapes[b].append(s)
        m._one_world_model = self.m1  # owns the device geometry the tiled shapes point at
        m.bvh_build_shapes(m, bvh_constructor=self.builder.default_bvh_cfg.shape_constructor,
                           shape_flags=self.builder.default_bvh_cfg.shape_flags)
        m.bvh_build_particles(m)
        return m

    # ------------------------------------------------------------------------------------------ check
    def _compare(self, x, y, path):
        if isinstance(x, wp.array) or isinstance(y, wp.array):
            if not (isinstance(x, wp.array) and isinstance(y, wp.array)) or x.dtype != y.dtype or x.shape != y.shape:
                raise _Mismatch(f"{path}: tiled array differs in type or shape")
            nx, ny = x.numpy(), y.numpy()
            if nx.dtype.names is not None:
                if nx.tobytes() != ny.tobytes():
                    raise _Mismatch(f"{path}: tiled array of structs differs")
                return
            if not (_same_pattern(nx, ny) if x.dtype == wp.uint64 else _equal(nx, ny)):
                raise _Mismatch(f"{path}: tiled array differs from the finalized one")
            return
        if isinstance(x, dict):
            if x.keys() != y.keys():
                raise _Mismatch(f"{path}: tiled dict keys differ")
            for k in x:
                self._compare(x[k], y[k], f"{path}[{k!r}]")
            return
        if isinstance(x, (list, tuple)) and not isinstance(x, str):
            if len(x) != len(y):
                raise _Mismatch(f"{path}: tiled list length differs")
            for i, (a, b) in enumerate(zip(x, y, strict=True)):
                if not _plain_equal(a, b):
                    self._compare(a, b, f"{path}[{i}]")
            return
        if isinstance(x, np.ndarray):
            if not _equal(x, y):
                raise _Mismatch(f"{path}: tiled numpy array differs")
            return
        if _is_struct(x):
            if not all(_struct_field_equal(x, y, k) for k in x._cls.vars):
                raise _Mismatch(f"{path}: tiled Warp struct differs")
            return
        if hasattr(x, "__dict__") and type(x).__module__.startswith(("newton", "warp")):
            if type(x) is not type(y):
                raise _Mismatch(f"{path}: tiled object type differs")
            if type(x).__name__ in ("Mesh", "Volume", "Runtime", "Device"):
                return  # device resources: equal by construction (shared with the one-world model)
            for k in set(vars(x)) | set(vars(y)):
                if k in _SHARED or k in _DROPPED or k in ("_one_world_model", "id"):
                    continue
                if any(k.startswith(p) for p in _SKIP):  # Newton's shape BVH, built alike on both models
                    _compare_bvh_value(getattr(x, k, None), getattr(y, k, None), f"{path}.{k}")
                    continue
                self._compare(getattr(x, k, None), getattr(y, k, None), f"{path}.{k}")
            return
        slots = getattr(type(x), "__slots__", None)
        if slots is not None and not hasattr(x, "__dict__") and type(x) is type(y):
            if all(_plain_equal(getattr(x, k, None), getattr(y, k, None)) for k in slots):
                return
        if not _plain_equal(x, y):
            raise _Mismatch(f"{path}: tiled value {x!r} differs from {y!r}")


def _compare_bvh_value(x, y, path) -> None:
    """The shape BVH's values (``bvh_*``) of the tiled and the finalized model: both are built by Newton's
    ``bvh_build_shapes`` from the shape arrays compared elsewhere, but on CUDA the enabled shapes are listed in
    the order atomic adds hand out their slots, so index lists compare as sets and the tree itself not at all."""
    if isinstance(x, wp.array) and isinstance(y, wp.array):
        if x.dtype != y.dtype or x.shape != y.shape:
            raise _Mismatch(f"{path}: tiled array differs in type or shape")
        if x.ndim == 1 and x.dtype in (wp.int32, wp.uint32) and not np.array_equal(np.sort(x.numpy()),
                                                                                  np.sort(y.numpy())):
            raise _Mismatch(f"{path}: tiled index list differs from the finalized one")
    elif isinstance(x, (int, np.integer)) and x != y:
        raise _Mismatch(f"{path}: tiled value {x!r} differs from {y!r}")


def _plain_equal(a, b) -> bool:
    try:
        eq = a is b or a == b
        return bool(eq) if not isinstance(eq, np.ndarray) else bool(eq.all())
    except Exception:
        return False


def _is_struct(v) -> bool:
    return hasattr(v, "_cls") and hasattr(v, "_ctype") and hasattr(v._cls, "vars")


def _struct_field_equal(x, y, name) -> bool:
    a, b = getattr(x, name), getattr(y, name)
    if isinstance(a, wp.array) or isinstance(b, wp.array):
        if not (isinstance(a, wp.array) and isinstance(b, wp.array)) or a.shape != b.shape:
            return False
        return a.numpy().tobytes() == b.numpy().tobytes()
    return _plain_equal(a, b)
