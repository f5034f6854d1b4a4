"""Learning datasets (DESIGN §5 manifests) as PyTorch datasets for LNet and RNet.

LNet's target is the row's ``offset_m``. RNet's is a roll: in training a random φ ∈ [−90°, 90°]
applied by the paper's rotation protocol to any image (its own ``roll_deg``, where recorded, added);
in evaluation either the same protocol with φ drawn from a seed per row (reproducible), or, where the
manifest has ``roll_deg``, the images as they are.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from PIL import Image, UnidentifiedImageError
from torch.utils.data import Dataset

from curveguard.datasets.manifest import Manifest
from curveguard.errors import ManifestError
from curveguard.perception.augment import lnet_augment, photometric, rnet_augment, roll_image, to_input
from curveguard.perception.models import ModelSpec

MAX_ROLL_RAD = math.pi / 2


def open_image(manifest: Manifest, i: int) -> Image.Image:
    path = manifest.image_path(i)
    try:
        with Image.open(path) as img:
            return img.convert("RGB")
    except FileNotFoundError:
        raise ManifestError(f"{path}: image listed in the manifest is missing") from None
    except (UnidentifiedImageError, OSError) as exc:
        raise ManifestError(f"{path}: not a readable image ({exc})") from None


class FrameDataset(Dataset[tuple[torch.Tensor, torch.Tensor]]):
    """Rows ``indices`` of a manifest for the task of ``spec``.

    ``train`` turns on augmentation; ``seed`` makes augmentation and RNet's evaluation rolls
    reproducible (each row draws from a generator seeded by (seed, epoch, row)). ``as_recorded``
    evaluates RNet on the images as they are, against their ``roll_deg``: ``True`` for every row
    (all must have it), ``"auto"`` for the rows that have it (the others by the rotation protocol),
    ``False`` never.
    """

    def __init__(
        self,
        manifest: Manifest,
        indices: np.ndarray,
        spec: ModelSpec,
        *,
        train: bool,
        seed: int = 0,
        as_recorded: bool | str = False,
    ) -> None:
        if indices.size == 0:
            raise ManifestError(f"{manifest.root}: no images in the requested split")
        if as_recorded is True and not np.isfinite(manifest.roll_deg[indices]).all():
            raise ManifestError(f"{manifest.root}: roll_deg is missing on some rows")
        self.manifest, self.indices, self.spec = manifest, indices, spec
        self.train, self.seed, self.as_recorded = train, seed, as_recorded
        self.epoch = 0

    def __len__(self) -> int:
        return int(self.indices.size)

    def target(self, k: int) -> float:
        """The label of item ``k`` without loading its image (RNet's drawn roll included)."""
        return self._item_target(k)[0]

    def _recorded(self, row: int) -> bool:
        if self.as_recorded == "auto":
            return bool(np.isfinite(self.manifest.roll_deg[row]))
        return bool(self.as_recorded)

    def _item_target(self, k: int) -> tuple[float, np.random.Generator]:
        row = int(self.indices[k])
        rng = np.random.default_rng([self.seed, self.epoch if self.train else 0, row])
        if self.spec.task == "lnet":
            return float(self.manifest.offset_m[row]), rng
        recorded = self.manifest.roll_deg[row]
        base = math.radians(recorded) if np.isfinite(recorded) else 0.0
        if self._recorded(row):
            return base, rng
        phi = rng.uniform(-MAX_ROLL_RAD, MAX_ROLL_RAD) - base
        return base + phi, rng

    def __getitem__(self, k: int) -> tuple[torch.Tensor, torch.Tensor]:
        target, rng = self._item_target(k)
        img = open_image(self.manifest, int(self.indices[k]))
        if self.spec.task == "lnet":
            if self.train:
                img = lnet_augment(img, rng)
        elif not self._recorded(int(self.indices[k])):
            recorded = self.manifest.roll_deg[int(self.indices[k])]
            phi = target - (math.radians(recorded) if np.isfinite(recorded) else 0.0)
            img = (
                rnet_augment(img, phi, rng)
                if self.train
                else roll_image(img, phi, rng.uniform(0, 2 * math.pi))
            )
        elif self.train:
            img = photometric(img, rng)
        return to_input(img, self.spec.preprocess), torch.tensor([target], dtype=torch.float32)
