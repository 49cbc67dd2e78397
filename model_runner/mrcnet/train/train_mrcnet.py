#!/usr/bin/python3
"""Train MRC-Net on samples of a BOP training split.

    train_mrcnet.py (--samples DIR | --dataset-dir DIR [--split train_pbr] [--obj-ids 1,5]
                     [--rotation-bins K] [--input-size S] [--depth-bins N] [--depth-range A B]
                     [--mesh-folder models] [--workers N])
        --out CKPT.pth [--preset reduced|official] [--widths JSON] [--labels soft|hard]
        [--persp-correction on|off] [--rot-loss focal|ce] [--seed N] [--steps N] [--batch N]
        [--lr X] [--warmup N] [--threads N] [--device cpu|cuda] [--resume CKPT.pth]
        [--holdout DIR] [--holdout-every N] [--save-every N] [--quiet]

Data: --samples reads the files of `bopeval mrcnet-samples` (a cache, memory-mapped);
--dataset-dir cuts the same samples on the fly from the split in place (bop_samples.py: the
runner's own crop, label and render code through the bopeval Python module, in --workers
DataLoader processes), e.g. the train_pbr split of lm/lmo, ycbv or tless. Both give the same
instance i the same bytes (the --samples files of `mrcnet-samples --seed N` are the on-the-fly
samples of --sample-seed N).

The network is the official MRC-Net architecture (../export/mrcnet_net.py) at the widths of
--preset (reduced: ResNet base 8, one block per stage, 16 embedding / r8 / trunk channels,
hidden 64, 4 GroupNorm groups; official: the paper's network) and --widths (JSON object of
Widths fields, applied on top), with the samples' input size, bins and objects. One step
takes --batch GT instances drawn uniformly from the split (any objects; each object's rows
go through its own decoder), each as its four in-plane rotated crops, and trains both stages:

* stage 1 on the crops: rotation logits against the symmetry-aware soft labels
  exp(-d_k / (0.03 diameter)) (or, --labels hard, the one-hot of their argmax) with the sigmoid
  focal loss (exponent 2, positive weight 10, negative weight 0.1; --rot-loss ce: softmax
  cross-entropy against the labels normalised to sum 1); depth and xy logits against
  Gaussian soft labels (depth: softmax of -(tau_z - centre)^2 / (0.5 bin)^2; xy: softmax of
  -4 cells^2 |tau_xy + 0.5 - cell centre|^2) or the one-hot of the nearest bin / the cell
  holding tau, with the softmax focal loss (exponent 2); the visible mask with BCE;
* stage 2 on the samples' renders of a classified pose near the GT: the 6D residual (as a
  matrix, L1 against R_gt R_s R0^T), the xy residual (L1, in cells) and the depth residual
  (L1, in bins) against the symmetric GT closest to the render's rotation.
Loss weights as the official config: xy clf 2, depth clf 2, rotation clf 0.5, mask 1 (10 in the
official code, whose mask loss is not a mean), rotation reg 1, xy reg 1, depth reg 0.2.
BatchNorm normalises each instance's four crops together (Flags.bn_group = 4), exactly as
inference with TTA does. --persp-correction off feeds zeros instead of the fov and fov2
vectors (the runner's persp_correction=off). AdamW, linear warm-up then cosine decay.

--holdout DIR (samples of other images, `mrcnet-samples` files) is scored every
--holdout-every steps: the share of held-out crops whose argmax rotation bin is the nearest bin
(and whose argmax bin's soft label is at least half the peak), logged against crops seen.

Deterministic on the CPU for the same samples, options and --threads: the instances of step s
are a function of (--seed, s) alone, so --resume from a checkpoint of step s continues exactly
as the uninterrupted run. --device cuda runs the same code on a GPU (written for a CUDA build
of torch; Debian's python3-torch is CPU-only, so only the CPU path is tested here).

Writes CKPT.pth atomically (also every --save-every steps): {'network': state_dict (the
official checkpoint key, loaded by export_mrcnet.py with strict=True), 'bopeval': widths,
input size, bins, depth range, objects, fov mode, persp_correction and the training options,
'train_state': optimizer, step and the curve so far}, and CKPT.log.json with the loss curve
and times. Progress on stderr: one line per 50 steps, rewritten in place only on a terminal.

Needs Debian's python3-torch and python3-numpy. Use /usr/bin/python3.
"""

import argparse
import json
import math
import os
import sys
import time
from dataclasses import asdict

import numpy as np
import torch
import torch.nn.functional as F

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, '..', 'export'))
sys.path.insert(0, HERE)
from mrcnet_net import MRCNet, Widths, Flags  # noqa: E402

LOSS_WEIGHTS = dict(xy_clf=2.0, z_clf=2.0, rot_clf=0.5, mask=1.0, rot_reg=1.0, xy_reg=1.0,
                    z_reg=0.2)
ARRAYS = ['img4', 'render4', 'mask', 'rot_label', 'rot_nearest', 'fov', 'fov2', 'tau', 'tau0',
          'tau_reg', 'delta_R']
PRESETS = {
    'reduced': dict(base=8, blocks=[1, 1, 1, 1], emb=16, down=16, reg=16, hidden=64, groups=4),
    'official': dict(base=64, blocks=[3, 4, 6, 3], emb=64, down=128, reg=256, hidden=256,
                     groups=32),
}
VALID_K = (576, 1944, 4608)


class UsageError(Exception):
    """Bad options or input files: printed as one line, exit 2, nothing written."""


class CachedSamples:
    """The files of `bopeval mrcnet-samples`, memory-mapped."""

    def __init__(self, d):
        path = os.path.join(d, 'samples.json')
        if not os.path.isfile(path):
            raise UsageError(f'{path}: not found (write it with bopeval mrcnet-samples)')
        with open(path) as f:
            self.meta = json.load(f)
        self.arrays = {}
        for n in ARRAYS + ['obj_index']:
            p = os.path.join(d, n + '.npy')
            if not os.path.isfile(p):
                raise UsageError(f'{p}: not found (an incomplete samples folder)')
            self.arrays[n] = np.load(p, mmap_mode='r')
        self.obj_index = np.asarray(self.arrays['obj_index'])

    def __len__(self):
        return len(self.obj_index)

    def batch(self, idx):
        return {n: np.ascontiguousarray(self.arrays[n][idx]) for n in ARRAYS}


def stack_samples(items):
    return {n: np.stack([it[n] for it in items]) for n in ARRAYS}


def step_instances(seed, step, obj_index, batch):
    """The instances of one step, a function of (seed, step) only (exact resume), ordered by
    object, then by index (each object's rows contiguous for its decoder)."""
    n = len(obj_index)
    rs = np.random.RandomState([seed & 0xffffffff, step & 0xffffffff, 0x6d72636e])
    idx = rs.choice(n, size=batch, replace=n < batch)
    return idx[np.lexsort((idx, obj_index[idx]))]


class StepBatches(torch.utils.data.Sampler):
    """Index lists of steps first..steps-1 (for a DataLoader's batch_sampler)."""

    def __init__(self, seed, first, steps, obj_index, batch):
        self.seed, self.first, self.steps, self.batch = seed, first, steps, batch
        self.obj_index = obj_index

    def __iter__(self):
        for s in range(self.first, self.steps):
            yield step_instances(self.seed, s, self.obj_index, self.batch).tolist()

    def __len__(self):
        return self.steps - self.first


def sigmoid_focal(logits, target, gamma=2.0, pos_w=10.0, neg_w=0.1):
    # p^g BCE(x, 0) and (1-p)^g BCE(x, 1) with BCE(x, 1) = softplus(-x), BCE(x, 0) = softplus(x):
    # the official loss in fewer passes over the (N, K) logits.
    p = torch.sigmoid(logits)
    pos = target * (1 - p) ** gamma * F.softplus(-logits)
    neg = (1 - target) * p ** gamma * F.softplus(logits)
    return (pos_w * pos + neg_w * neg).sum(1).mean()


def softmax_focal(logits, target, gamma=2.0):
    logp = F.log_softmax(logits, 1)
    return -(target * (1 - logp.exp()) ** gamma * logp).sum(1).mean()


def rot6d_to_matrix(v):
    a, b = v[:, 0:3], v[:, 3:6]
    x = F.normalize(a, dim=1)
    z = F.normalize(torch.cross(x, b, dim=1), dim=1)
    y = torch.cross(z, x, dim=1)
    return torch.stack([x, y, z], dim=2)  # columns


def object_groups(obj_of_instance):
    """(object index, first crop, end crop) runs of a batch sorted by object, 4 crops each."""
    groups, start = [], 0
    for i in range(1, len(obj_of_instance) + 1):
        if i == len(obj_of_instance) or obj_of_instance[i] != obj_of_instance[start]:
            groups.append((int(obj_of_instance[start]), 4 * start, 4 * i))
            start = i
    return groups


def features_x4(net, img, groups):
    """Backbone encoder over the whole batch, each object's decoder over its rows."""
    l2, l3, p4 = net.backbone.encode(img)
    embs, masks = [], []
    for obj, a, b in groups:
        emb, mask = net.backbone.decode(l2[a:b], l3[a:b], p4[a:b], obj)
        embs.append(emb)
        masks.append(mask)
    emb = embs[0] if len(embs) == 1 else torch.cat(embs, 0)
    mask = masks[0] if len(masks) == 1 else torch.cat(masks, 0)
    return torch.cat([emb, torch.sigmoid(mask)], 1), mask


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument('--samples', help='a bopeval mrcnet-samples folder (cache)')
    src.add_argument('--dataset-dir', help='a BOP dataset folder: samples cut on the fly')
    ap.add_argument('--split', default='train_pbr')
    ap.add_argument('--obj-ids', default='', help='comma-separated object ids (default: all)')
    ap.add_argument('--rotation-bins', type=int, default=4608, help='K (on the fly)')
    ap.add_argument('--input-size', type=int, default=64, help='S (on the fly)')
    ap.add_argument('--depth-bins', type=int, default=200, help='(on the fly)')
    ap.add_argument('--depth-range', type=float, nargs=2, default=[0.2, 5.0],
                    help='tau_z range of the depth bins (on the fly)')
    ap.add_argument('--mesh-folder', default='models', help='(on the fly; tless: models_cad)')
    ap.add_argument('--sample-seed', type=int, default=1, help='box jitter and renders')
    ap.add_argument('--workers', type=int, default=2, help='DataLoader processes (on the fly)')
    ap.add_argument('--out', required=True)
    ap.add_argument('--preset', choices=sorted(PRESETS), default='reduced')
    ap.add_argument('--widths', default='', help='JSON object of Widths fields')
    ap.add_argument('--labels', choices=['soft', 'hard'], default='soft')
    ap.add_argument('--persp-correction', choices=['on', 'off'], default='on')
    ap.add_argument('--rot-loss', choices=['focal', 'ce'], default='focal',
                    help='rotation classification loss: the official sigmoid focal loss '
                         '(default) or softmax cross-entropy against the normalised labels')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--steps', type=int, default=1500)
    ap.add_argument('--batch', type=int, default=32, help='GT instances per step (x 4 crops)')
    ap.add_argument('--lr', type=float, default=2e-3)
    ap.add_argument('--warmup', type=int, default=100)
    ap.add_argument('--threads', type=int, default=2)
    ap.add_argument('--device', default='cpu', help='cpu or cuda (cuda:N)')
    ap.add_argument('--resume', default='', help='a checkpoint of this script to continue')
    ap.add_argument('--holdout', default='', help='held-out mrcnet-samples folder')
    ap.add_argument('--holdout-every', type=int, default=0, help='steps (0: at the end only)')
    ap.add_argument('--save-every', type=int, default=0, help='checkpoint every N steps')
    ap.add_argument('--stop-after', type=int, default=0,
                    help='stop (and save) after N steps of the --steps schedule, to --resume')
    ap.add_argument('--quiet', action='store_true')
    a = ap.parse_args(argv)
    if a.steps < 1 or a.batch < 1 or a.threads < 1 or a.warmup < 0 or a.workers < 0:
        raise UsageError('--steps, --batch and --threads must be >= 1, --warmup and --workers '
                         '>= 0')
    if not (a.device == 'cpu' or a.device == 'cuda' or a.device.startswith('cuda:')):
        raise UsageError(f"--device: cpu or cuda, got '{a.device}'")
    if a.device.startswith('cuda') and not torch.cuda.is_available():
        raise UsageError(f'--device {a.device}: this torch build has no CUDA device '
                         f'(torch {torch.__version__})')
    if a.dataset_dir and a.rotation_bins not in VALID_K:
        raise UsageError(f'--rotation-bins: K must be one of 576, 1944, 4608, got '
                         f'{a.rotation_bins}')
    return a


def open_samples(a):
    if a.samples:
        src = CachedSamples(a.samples)
        if src.meta['num_rotation_bins'] not in VALID_K:
            raise UsageError(f"{a.samples}/samples.json: num_rotation_bins must be one of 576, "
                             f"1944, 4608, got {src.meta['num_rotation_bins']}")
        return src
    from bop_samples import BopSplitSamples  # needs the bopeval module on the path
    obj_ids = [int(x) for x in a.obj_ids.split(',') if x.strip()] if a.obj_ids else None
    try:
        return BopSplitSamples(a.dataset_dir, a.split, obj_ids=obj_ids,
                               rotation_bins=a.rotation_bins, input_size=a.input_size,
                               depth_bins=a.depth_bins, depth_range=tuple(a.depth_range),
                               mesh_folder=a.mesh_folder, seed=a.sample_seed)
    except ValueError as e:  # bopeval.InputError and option errors
        raise UsageError(str(e)) from None


class Trainer:
    def __init__(self, a, meta):
        self.a = a
        self.dev = torch.device(a.device)
        S, self.cells, self.zbins = meta['input_size'], meta['xy_cells'], meta['depth_bins']
        self.near, self.far = meta['depth_range']
        self.K = meta['num_rotation_bins']
        self.obj_ids = meta['obj_ids']
        widths = dict(PRESETS[a.preset])
        if a.widths:
            try:
                extra = json.loads(a.widths)
            except json.JSONDecodeError as e:
                raise UsageError(f'--widths: not a JSON object ({e})') from None
            if not isinstance(extra, dict):
                raise UsageError('--widths: not a JSON object')
            widths.update(extra)
        widths.update(n_decoders=len(self.obj_ids), n_rot=self.K, n_depth=self.zbins,
                      n_xy=self.cells * self.cells, input_size=S)
        try:
            self.wd = Widths(**{k: tuple(v) if k == 'blocks' else v for k, v in widths.items()})
        except TypeError as e:
            raise UsageError(f'--widths: {e}') from None
        self.net = MRCNet(self.wd).to(self.dev)
        self.net.train()
        self.opt = torch.optim.AdamW(self.net.parameters(), lr=a.lr, weight_decay=1e-4)
        self.dz = (self.far - self.near) / self.zbins
        self.z_centres = torch.tensor(self.near + (np.arange(self.zbins) + 0.5) * self.dz,
                                      dtype=torch.float32, device=self.dev)
        g = (np.arange(self.cells) + 0.5) / self.cells
        gy, gx = np.meshgrid(g, g, indexing='ij')
        self.cell_xy = torch.tensor(np.stack([gx.ravel(), gy.ravel()], 1), dtype=torch.float32,
                                    device=self.dev)
        self.persp = 1.0 if a.persp_correction == 'on' else 0.0

    def lr_at(self, step):
        a = self.a
        if step < a.warmup:
            return a.lr * (step + 1) / a.warmup
        return 5e-6 + 0.5 * (a.lr - 5e-6) * (
            1 + math.cos(math.pi * (step - a.warmup) / max(1, a.steps - a.warmup)))

    def tensors(self, b):
        def t(name, dtype=torch.float32):
            v = torch.from_numpy(b[name])
            return v.reshape((-1,) + v.shape[2:]).to(self.dev, dtype, non_blocking=True)
        out = {n: t(n) for n in ['fov', 'fov2', 'tau', 'tau0', 'tau_reg', 'delta_R', 'mask']}
        out['img4'] = t('img4').mul_(1.0 / 255.0)
        out['render4'] = t('render4').mul_(1.0 / 255.0)
        out['rot_label'] = t('rot_label').mul_(1.0 / 255.0)
        out['rot_nearest'] = t('rot_nearest', torch.long)
        return out

    def losses(self, b, obj_of_instance):
        a, net, cells = self.a, self.net, self.cells
        groups = object_groups(obj_of_instance)
        x = self.tensors(b)
        fov, fov2 = x['fov'] * self.persp, x['fov2'] * self.persp
        tau, tau0, tau_reg = x['tau'], x['tau0'], x['tau_reg']
        # The crops and the renders through the backbone in one pass (one call per layer and
        # per object decoder instead of two; the same values: BatchNorm normalises runs of 4).
        nc = x['img4'].shape[0]
        both_groups = groups + [(obj, nc + a0, nc + b0) for obj, a0, b0 in groups]
        feats, masks = features_x4(net, torch.cat([x['img4'], x['render4']], 0), both_groups)
        r4, s4, mask = feats[:nc], feats[nc:], masks[:nc]
        rot, z, xy, r8, r16 = net.stage1_heads(r4, fov)
        if a.labels == 'soft':
            rot_t = x['rot_label']
            z_t = torch.softmax(-(tau[:, 2:3] - self.z_centres[None]) ** 2 / (0.5 * self.dz) ** 2,
                                1)
            xy_t = torch.softmax(-4 * cells ** 2 * ((tau[:, None, :2] + 0.5 - self.cell_xy[None])
                                                    ** 2).sum(2), 1)
        else:
            rot_t = F.one_hot(x['rot_nearest'], self.K).float()
            zi = ((tau[:, 2] - self.near) / self.dz).floor().clamp(0, self.zbins - 1).long()
            col = ((tau[:, 0] + 0.5) * cells).floor().clamp(0, cells - 1).long()
            row = ((tau[:, 1] + 0.5) * cells).floor().clamp(0, cells - 1).long()
            z_t = F.one_hot(zi, self.zbins).float()
            xy_t = F.one_hot(row * cells + col, cells * cells).float()
        out = dict(
            rot_clf=(sigmoid_focal(rot, rot_t) if a.rot_loss == 'focal' else
                     -(rot_t / rot_t.sum(1, keepdim=True).clamp_min(1e-6) *
                       F.log_softmax(rot, 1)).sum(1).mean()),
            z_clf=softmax_focal(z, z_t),
            xy_clf=softmax_focal(xy, xy_t),
            mask=F.binary_cross_entropy_with_logits(mask[:, 0], x['mask']))
        rot6d, z_res, xy_res = net.stage2_trunk(r4, r8, r16, s4, fov2)
        dR = rot6d_to_matrix(rot6d)
        out['rot_reg'] = (dR - x['delta_R']).abs().sum((1, 2)).mean()
        out['xy_reg'] = ((xy_res - (tau_reg[:, :2] - tau0[:, :2])) * cells).abs().sum(1).mean()
        out['z_reg'] = ((z_res[:, 0] - (tau_reg[:, 2] - tau0[:, 2])) / self.dz).abs().mean()
        return out

    def holdout_accuracy(self, ho, batch=64):
        """Shares of held-out crops whose argmax bin is the nearest bin, has a soft label of at
        least half the crop's peak, and has a non-zero label byte (d_k < 0.03 diameter ln 510,
        about 0.19 diameter: a pose MSSD could count)."""
        net = self.net
        hit = half = near = total = 0
        with torch.no_grad():
            for start in range(0, len(ho), batch):
                idx = np.arange(start, min(len(ho), start + batch))
                b = ho.batch(idx)
                x = self.tensors(b)
                r4, _ = features_x4(net, x['img4'], object_groups(ho.obj_index[idx]))
                rot = net.stage1_heads(r4, x['fov'] * self.persp)[0]
                arg = rot.argmax(1)
                hit += int((arg == x['rot_nearest']).sum())
                lab = x['rot_label'].gather(1, arg[:, None])[:, 0]
                half += int((lab >= 0.5 * x['rot_label'].max(1).values).sum())
                near += int((lab > 0).sum())
                total += len(arg)
        return hit / total, half / total, near / total


def save(path, trainer, info, step, curve, train_s):
    tmp = path + '.tmp'
    torch.save({'network': trainer.net.state_dict(), 'bopeval': info,
                'train_state': dict(step=step, optimizer=trainer.opt.state_dict(), curve=curve,
                                    train_s=train_s)}, tmp)
    os.replace(tmp, path)


def main(argv=None):
    a = parse_args(argv)
    if a.device.startswith('cuda'):
        os.environ.setdefault('CUBLAS_WORKSPACE_CONFIG', ':4096:8')  # deterministic cuBLAS
    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    torch.use_deterministic_algorithms(True)
    src = open_samples(a)
    meta = src.meta
    ho = CachedSamples(a.holdout) if a.holdout else None
    if ho is not None and (ho.meta['num_rotation_bins'] != meta['num_rotation_bins'] or
                           ho.meta['obj_ids'] != meta['obj_ids'] or
                           ho.meta['input_size'] != meta['input_size']):
        raise UsageError(f'{a.holdout}: held-out samples of other objects, K or input size')
    tr = Trainer(a, meta)
    info = dict(widths=asdict(tr.wd), obj_ids=tr.obj_ids, depth_range=[tr.near, tr.far],
                fov_mode=meta['fov_mode'], persp_correction=a.persp_correction == 'on',
                training=dict(labels=a.labels, rot_loss=a.rot_loss, seed=a.seed, steps=a.steps,
                              batch=a.batch, lr=a.lr, warmup=a.warmup, threads=a.threads,
                              preset=a.preset, samples=meta))
    info['widths']['blocks'] = list(info['widths']['blocks'])

    first, curve, prior_s = 0, [], 0.0
    if a.resume:
        if not os.path.isfile(a.resume):
            raise UsageError(f'--resume {a.resume}: not found')
        ck = torch.load(a.resume, map_location=tr.dev)
        if not isinstance(ck, dict) or 'train_state' not in ck:
            raise UsageError(f'--resume {a.resume}: not a checkpoint of train_mrcnet.py')
        if ck['bopeval']['widths'] != info['widths']:
            raise UsageError(f'--resume {a.resume}: a network of other widths, bins or objects')
        tr.net.load_state_dict(ck['network'], strict=True)
        tr.opt.load_state_dict(ck['train_state']['optimizer'])
        first = ck['train_state']['step']
        curve = ck['train_state']['curve']
        prior_s = ck['train_state'].get('train_s', 0.0)

    end = min(a.steps, a.stop_after) if a.stop_after > 0 else a.steps
    obj_index = src.obj_index
    on_the_fly = not isinstance(src, CachedSamples)
    if on_the_fly:
        from bop_samples import worker_init_fn
        extra = dict(worker_init_fn=worker_init_fn, persistent_workers=True,
                     prefetch_factor=2) if a.workers > 0 else {}
        loader = torch.utils.data.DataLoader(
            src, batch_sampler=StepBatches(a.seed, first, end, obj_index, a.batch),
            num_workers=a.workers, collate_fn=stack_samples, **extra)
        batches = iter(loader)
    tty = sys.stderr.isatty()
    Flags.bn_group = 4
    t0 = time.time()
    crops = 0
    for step in range(first, end):
        idx = step_instances(a.seed, step, obj_index, a.batch)
        b = next(batches) if on_the_fly else src.batch(idx)
        lr = tr.lr_at(step)
        for pg in tr.opt.param_groups:
            pg['lr'] = lr
        losses = tr.losses(b, obj_index[idx])
        loss = sum(LOSS_WEIGHTS[k] * v for k, v in losses.items())
        tr.opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(tr.net.parameters(), 10.0)
        tr.opt.step()
        crops += 4 * a.batch
        last = step == end - 1
        if step % 50 == 0 or last or (a.holdout_every and (step + 1) % a.holdout_every == 0):
            entry = dict(step=step, crops=4 * a.batch * (step + 1), loss=float(loss), lr=lr,
                         **{k: float(v) for k, v in losses.items()})
            if ho is not None and ((a.holdout_every and (step + 1) % a.holdout_every == 0) or
                                   last):
                # bn_group 4: each instance's crops normalised together, as inference with TTA.
                (entry['holdout_nearest'], entry['holdout_half'],
                 entry['holdout_near']) = tr.holdout_accuracy(ho)
            curve.append(entry)
            if not a.quiet:
                el = time.time() - t0
                msg = (f'train_mrcnet: step {step + 1}/{a.steps} loss {float(loss):.3f} '
                       f'({el:.0f} s, {crops / max(el, 1e-9):.0f} crops/s)')
                if 'holdout_nearest' in entry:
                    msg += (f' held-out nearest {100 * entry["holdout_nearest"]:.1f} % '
                            f'half {100 * entry["holdout_half"]:.1f} % '
                            f'near {100 * entry["holdout_near"]:.1f} %')
                if tty:
                    print('\r' + msg, end='', file=sys.stderr, flush=True)
                else:
                    print(msg, file=sys.stderr, flush=True)
        if a.save_every and (step + 1) % a.save_every == 0 and not last:
            save(a.out, tr, info, step + 1, curve, prior_s + time.time() - t0)
    if not a.quiet and tty:
        print(file=sys.stderr)
    Flags.bn_group = 0
    train_s = prior_s + time.time() - t0
    save(a.out, tr, info, end, curve, train_s)
    log = dict(train_s=train_s, steps=a.steps, crops_per_s=crops / max(time.time() - t0, 1e-9),
               curve=curve, options=info['training'])
    log_path = os.path.splitext(a.out)[0] + '.log.json'
    with open(log_path + '.tmp', 'w') as f:
        json.dump(log, f, indent=1)
    os.replace(log_path + '.tmp', log_path)


if __name__ == '__main__':
    try:
        main()
    except UsageError as e:
        print(f'train_mrcnet: {e}', file=sys.stderr)
        sys.exit(2)
