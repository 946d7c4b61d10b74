"""The learned predictor's network in numpy, and its checkpoint read without torch.

``TrajectoryModel`` (``model.py``) is trained with torch; running it needs only its
weights and a few matrix products, so at run time the predictor evaluates the same network
here, in float32 (torch is then never imported: importing it costs seconds, a third of a
whole simulated trial). The two agree to float32 rounding (matrix products summed in
another order), not bit for bit.

``read_checkpoint`` reads the file ``torch.save`` writes (a zip archive holding a pickle
whose tensors point at raw little-endian storages), admitting only what a checkpoint of
``save_checkpoint`` contains: dicts, lists, numbers, strings and float tensors.
"""

from __future__ import annotations

import collections
import math
import pickle
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from navcore.prediction.model_config import ModelConfig
from navcore.types import FloatArray

_DTYPES = {
    "FloatStorage": np.float32,
    "DoubleStorage": np.float64,
    "HalfStorage": np.float16,
    "LongStorage": np.int64,
    "IntStorage": np.int32,
    "BoolStorage": np.bool_,
}


class _Storage:
    def __init__(self, name: str) -> None:
        self.dtype = np.dtype(_DTYPES[name]).newbyteorder("<")


def _rebuild_tensor(
    storage: FloatArray,
    offset: int,
    size: tuple[int, ...],
    stride: tuple[int, ...],
    requires_grad: bool = False,
    backward_hooks: Any = None,
    metadata: Any = None,
) -> FloatArray:
    del requires_grad, backward_hooks, metadata
    item = storage.itemsize
    view = np.lib.stride_tricks.as_strided(
        storage[offset:], shape=tuple(size), strides=tuple(s * item for s in stride)
    )
    return np.array(view, dtype=storage.dtype.newbyteorder("="))


class _Unpickler(pickle.Unpickler):
    def __init__(self, data: bytes, archive: zipfile.ZipFile, prefix: str) -> None:
        import io

        super().__init__(io.BytesIO(data))
        self._archive = archive
        self._prefix = prefix

    def find_class(self, module: str, name: str) -> Any:
        if module == "collections" and name == "OrderedDict":
            return collections.OrderedDict
        if module == "torch._utils" and name == "_rebuild_tensor_v2":
            return _rebuild_tensor
        if module == "torch" and name in _DTYPES:
            return _Storage(name)
        raise pickle.UnpicklingError(f"a checkpoint holds no {module}.{name}")

    def persistent_load(self, pid: Any) -> FloatArray:
        kind, storage, key, _location, numel = pid
        if kind != "storage" or not isinstance(storage, _Storage):
            raise pickle.UnpicklingError(f"unexpected persistent id {pid!r}")
        raw = self._archive.read(f"{self._prefix}/data/{key}")
        return np.frombuffer(raw, dtype=storage.dtype, count=int(numel))


def read_checkpoint(path: str | Path) -> Any:
    """The object ``torch.save`` stored at ``path``, its tensors as numpy arrays.

    Raises ValueError (also for a file that is not such an archive) or pickle's
    UnpicklingError for anything else."""
    try:
        archive = zipfile.ZipFile(path)
    except zipfile.BadZipFile as exc:
        raise ValueError(f"not a torch checkpoint archive: {exc}") from exc
    with archive:
        pkl = [n for n in archive.namelist() if n.endswith("/data.pkl")]
        if len(pkl) != 1:
            raise ValueError("not a torch checkpoint archive (no single data.pkl)")
        prefix = pkl[0][: -len("/data.pkl")]
        order = f"{prefix}/byteorder"
        if order in archive.namelist() and archive.read(order).strip() != b"little":
            raise ValueError("big-endian checkpoints are not supported")
        return _Unpickler(archive.read(pkl[0]), archive, prefix).load()


# Linear layers of each Linear/ReLU stack, and whether a ReLU follows the last one.
_STACKS = {"ego_encoder": True, "neighbour_encoder": True, "fuse": True, "decoder": False}


class NumpyTrajectoryModel:
    """``TrajectoryModel.forward`` in numpy float32, from its state dict."""

    def __init__(self, config: ModelConfig, state: dict[str, FloatArray]) -> None:
        self.config = c = config
        if c.hidden % c.heads:
            raise ValueError(f"hidden {c.hidden} is not divisible by heads {c.heads}")
        f32 = {k: np.ascontiguousarray(v, dtype=np.float32) for k, v in state.items()}
        used: set[str] = set()

        def take(name: str) -> FloatArray:
            if name not in f32:
                raise KeyError(f"missing weight {name!r}")
            used.add(name)
            return f32[name]

        def linear(prefix: str, n_in: int, n_out: int) -> tuple[FloatArray, FloatArray]:
            w, b = take(f"{prefix}.weight"), take(f"{prefix}.bias")
            if w.shape != (n_out, n_in) or b.shape != (n_out,):
                raise ValueError(
                    f"{prefix}: weight {w.shape}, bias {b.shape}; expected ({n_out}, {n_in})"
                )
            return np.ascontiguousarray(w.T), b

        sizes = {
            "ego_encoder": [c.ego_dim, c.hidden, c.hidden],
            "neighbour_encoder": [c.neighbour_dim, c.hidden, c.hidden],
            "fuse": [2 * c.hidden, c.hidden],
            "decoder": [c.hidden + c.latent, c.decoder_hidden, c.decoder_hidden, 2 * c.pred_len],
        }
        self.stacks: dict[str, list[tuple[FloatArray, FloatArray, bool]]] = {}
        for name, last_relu in _STACKS.items():
            dims = sizes[name]
            layers = []
            for i in range(len(dims) - 1):
                wt, b = linear(f"{name}.{2 * i}", dims[i], dims[i + 1])
                layers.append((wt, b, last_relu or i < len(dims) - 2))
            self.stacks[name] = layers
        self.query = linear("query", c.hidden, c.hidden)
        self.key = linear("key", c.hidden, c.hidden)
        self.value = linear("value", c.hidden, c.hidden)
        self.null_key = take("null_key").reshape(c.hidden)
        self.null_value = take("null_value").reshape(c.hidden)
        extra = set(f32) - used
        if extra:
            raise KeyError(f"unexpected weights {sorted(extra)}")
        self.times = np.arange(1, c.pred_len + 1, dtype=np.float32) * np.float32(c.step)

    def _run(self, name: str, x: FloatArray) -> FloatArray:
        for wt, b, relu in self.stacks[name]:
            x = x @ wt
            x += b
            if relu:
                np.maximum(x, 0.0, out=x)
        return x

    def context(self, ego: FloatArray, neighbours: FloatArray, mask: FloatArray) -> FloatArray:
        """(B, E), (B, M, F), (B, M) bool -> (B, hidden)."""
        c = self.config
        b, m = mask.shape
        dh = c.hidden // c.heads
        h = self._run("ego_encoder", np.asarray(ego, dtype=np.float32))
        nb = self._run("neighbour_encoder", np.asarray(neighbours, dtype=np.float32))
        q = (h @ self.query[0] + self.query[1]).reshape(b, c.heads, 1, dh)
        k = np.concatenate(
            [np.broadcast_to(self.null_key, (b, 1, c.hidden)), nb @ self.key[0] + self.key[1]],
            axis=1,
        )
        v = np.concatenate(
            [
                np.broadcast_to(self.null_value, (b, 1, c.hidden)),
                nb @ self.value[0] + self.value[1],
            ],
            axis=1,
        )
        k = k.reshape(b, m + 1, c.heads, dh).transpose(0, 2, 3, 1)  # (B, H, dh, M + 1)
        v = v.reshape(b, m + 1, c.heads, dh).transpose(0, 2, 1, 3)  # (B, H, M + 1, dh)
        scores = (q @ k) / np.float32(math.sqrt(dh))  # (B, H, 1, M + 1)
        keep = np.concatenate([np.ones((b, 1), dtype=bool), np.asarray(mask, bool)], axis=1)
        scores = np.where(keep[:, None, None, :], scores, np.float32(-np.inf))
        scores = np.exp(scores - scores.max(axis=-1, keepdims=True))
        scores /= scores.sum(axis=-1, keepdims=True)
        pooled = (scores @ v).reshape(b, c.hidden)
        return self._run("fuse", np.concatenate([h, pooled], axis=-1))

    def decode(self, context: FloatArray, speed: FloatArray, z: FloatArray) -> FloatArray:
        """(B, hidden), (B,), (B, K, latent) -> (B, K, T, 2), own frame."""
        c = self.config
        b, k = z.shape[:2]
        x = np.concatenate(
            [np.broadcast_to(context[:, None, :], (b, k, c.hidden)), z.astype(np.float32)],
            axis=-1,
        )
        steps = self._run("decoder", x).reshape(b, k, c.pred_len, 2)
        out = np.cumsum(steps, axis=2)
        out[..., 0] += np.asarray(speed, dtype=np.float32)[:, None, None] * self.times
        return out

    def __call__(
        self,
        ego: FloatArray,
        neighbours: FloatArray,
        mask: FloatArray,
        speed: FloatArray,
        z: FloatArray,
    ) -> FloatArray:
        return self.decode(self.context(ego, neighbours, mask), speed, z)
