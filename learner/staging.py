"""Fixed tensors each sampled batch is copied into, so an update allocates no input tensors."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import torch
from numpy.typing import NDArray

from learner.batch import SampleBatch


@dataclass(frozen=True)
class BatchTensors:
    """A :class:`SampleBatch` as float32 tensors: ``reward`` is ``(B, heads)``, ``terminated`` is 0/1."""

    obs: torch.Tensor
    action: torch.Tensor
    reward: torch.Tensor
    next_obs: torch.Tensor
    terminated: torch.Tensor
    discount: torch.Tensor
    weights: torch.Tensor


FIELDS = fields(BatchTensors)


class StagingBuffer:
    """One set of :class:`BatchTensors` per batch size, overwritten by every :meth:`load`.

    A loaded batch is valid until the next :meth:`load` of the same size: the learner finishes an update
    (backward passes included) before it loads the next batch.
    """

    def __init__(self, device: torch.device) -> None:
        self.device = device
        self._staged: dict[int, BatchTensors] = {}

    def load(self, batch: SampleBatch) -> BatchTensors:
        """Copy ``batch`` into the staged tensors of its size (allocated at the first batch of that size)."""
        n = len(batch)
        arrays: dict[str, NDArray[np.generic]] = {f.name: getattr(batch, f.name) for f in FIELDS}
        arrays["reward"] = np.asarray(arrays["reward"]).reshape(n, -1)
        staged = self._staged.get(n)
        if staged is None:
            staged = BatchTensors(
                **{
                    k: torch.empty(np.shape(v), dtype=torch.float32, device=self.device)
                    for k, v in arrays.items()
                }
            )
            self._staged[n] = staged
        for name, value in arrays.items():
            getattr(staged, name).copy_(torch.as_tensor(value))
        return staged
