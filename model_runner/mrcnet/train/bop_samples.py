"""MRC-Net training samples made on the fly from a BOP training split (a torch Dataset).

    from bop_samples import BopSplitSamples, worker_init_fn
    ds = BopSplitSamples("/data/bop/lmo", "train_pbr", obj_ids=[1, 5, 6, 8, 9, 10, 11, 12],
                         rotation_bins=4608)
    loader = torch.utils.data.DataLoader(ds, batch_size=8, shuffle=True, num_workers=4,
                                         worker_init_fn=worker_init_fn)
    for epoch in range(E):
        ds.set_epoch(epoch)          # before iterating (non-persistent workers)
        for batch in loader: ...     # dict of tensors: img4 (B, 4, 4, S, S), rot_label, ...

Each item is the dict of numpy arrays of bopeval.MrcNetSampler.sample (one GT instance, its
four in-plane-rotated crops): the same C++ code as `bopeval mrcnet-samples`
(model_runner/mrcnet/training_samples.h), so at epoch 0 item i equals row i of the npy files
that command writes with `--seed seed` (data_specs/mrcnet_samples.md). Later epochs draw other
box jitters and stage-2 render poses (a seed per (seed, epoch)).

Needs numpy, torch and the bopeval module (python/): on PYTHONPATH, or in the folder named by
the environment variable BOPEVAL_PYTHONPATH (e.g. build/python), which is put on sys.path.

The C++ sampler (meshes, renderer, label tables) is built lazily in each process that reads
items, so DataLoader worker processes build their own; the parent builds one for the instance
list and metadata and drops it. A sampler inherited through fork is never used (nor
destroyed) in the child.
"""

import os
import sys

_extra = os.environ.get("BOPEVAL_PYTHONPATH")
if _extra and _extra not in sys.path:
    sys.path.insert(0, _extra)

import numpy as np  # noqa: E402
import torch  # noqa: E402
import torch.utils.data  # noqa: E402

import bopeval  # noqa: E402

_MASK64 = (1 << 64) - 1

# Samplers a forked child inherited from its parent: kept alive (their C++ state, Embree's
# included, belongs to the parent's threads), never used.
_inherited = []


def _splitmix64(x):
    x = (x + 0x9E3779B97F4A7C15) & _MASK64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & _MASK64
    return x ^ (x >> 31)


def epoch_seed(seed, epoch):
    """The sample seed of an epoch: `seed` itself at epoch 0 (the mrcnet-samples cache of
    --seed seed), else a hash of (seed, epoch), a 64-bit unsigned integer."""
    seed, epoch = int(seed), int(epoch)
    if seed < 0 or seed > _MASK64 or epoch < 0:
        raise ValueError("seed must be in [0, 2^64) and epoch >= 0")
    if epoch == 0:
        return seed
    return _splitmix64(_splitmix64(seed) ^ _splitmix64(epoch + 0x6D72636E))


class BopSplitSamples(torch.utils.data.Dataset):
    """Every GT instance of DATASET_DIR/SPLIT with visib_fract >= min_visib_fract, as MRC-Net
    training samples made on the fly.

    Arguments as bopeval.MrcNetSampler (python/README.md) plus `seed`, the base seed (epoch 0).
    Items: dict with img4 uint8 (4, 4, S, S), render4 uint8 (4, 4, S, S), mask uint8 (4, C, C),
    rot_label uint8 (4, K), rot_nearest int32 (4,), fov, fov2, tau, tau0, tau_reg float32 (4, 3),
    delta_R float32 (4, 3, 3), obj_index int.
    """

    def __init__(self, dataset_dir, split="train_pbr", obj_ids=None, rotation_bins=4608,
                 input_size=64, depth_bins=200, depth_range=(0.2, 5.0), fov_mode="training",
                 seed=1, mesh_folder="models", min_visib_fract=0.2, box_jitter=0.04):
        self._args = (os.fspath(dataset_dir), split)
        self._kwargs = dict(obj_ids=None if obj_ids is None else [int(o) for o in obj_ids],
                            rotation_bins=int(rotation_bins), input_size=int(input_size),
                            depth_bins=int(depth_bins),
                            depth_range=(float(depth_range[0]), float(depth_range[1])),
                            fov_mode=fov_mode, min_visib_fract=float(min_visib_fract),
                            box_jitter=float(box_jitter), mesh_folder=mesh_folder)
        self.seed = int(seed)
        epoch_seed(self.seed, 0)  # range check
        self.epoch = 0
        sampler = self._build()  # bad input fails here, in the caller's process
        m = sampler.meta
        self.meta = {k: m[k] for k in ("input_size", "xy_cells", "depth_bins", "depth_range",
                                       "num_rotation_bins", "fov_mode", "obj_ids",
                                       "num_instances")}
        self.meta.update({k: m[k] for k in m if k not in self.meta})
        self.meta["seed"] = self.seed
        self.instances = sampler.instances          # int32 (N, 4): scene, image, gt, obj index
        self.obj_index = self.instances[:, 3].copy()  # int32 (N,)
        del sampler  # not kept: workers forked from here build their own
        self._sampler = None
        self._pid = None

    def _build(self):
        return bopeval.MrcNetSampler(*self._args, **self._kwargs)

    def _get_sampler(self):
        pid = os.getpid()
        if self._sampler is None or self._pid != pid:
            if self._sampler is not None:
                _inherited.append(self._sampler)  # from the parent: keep, never use
            self._sampler = self._build()
            self._pid = pid
        return self._sampler

    def __getstate__(self):  # spawn / forkserver workers: no C++ object in the pickle
        state = dict(self.__dict__)
        state["_sampler"] = None
        state["_pid"] = None
        return state

    def __len__(self):
        return len(self.instances)

    def set_epoch(self, epoch):
        """Items of epoch `epoch` (0: the mrcnet-samples cache of the base seed). Call it in
        the process that creates the DataLoader iterator, before iterating."""
        epoch_seed(self.seed, epoch)
        self.epoch = int(epoch)

    def seed_for(self, i):
        """The sample seed of item i in the current epoch (the same for every item: the
        per-instance streams mix in scene, image and gt ids)."""
        del i
        return epoch_seed(self.seed, self.epoch)

    def __getitem__(self, i):
        i = int(i)
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError("BopSplitSamples: index %d out of range [0, %d)" % (i, len(self)))
        return self._get_sampler().sample(i, seed=self.seed_for(i))


def worker_init_fn(worker_id):
    """DataLoader worker_init_fn: one torch thread per worker (the samples are made in C++)."""
    del worker_id
    torch.set_num_threads(1)
