#!/usr/bin/python3
"""Train MRC-Net (reduced size) on samples written by `bopeval mrcnet-samples`.

    train_mrcnet.py --samples DIR --out CKPT.pth [--labels soft|hard] [--persp-correction on|off]
        [--seed N] [--steps N] [--batch N] [--lr X] [--threads N] [--widths JSON]
        [--rot-loss focal|ce] [--quiet]

The network is the official MRC-Net architecture (../export/mrcnet_net.py) at the sizes of
--widths (default: ResNet base 8, one block per stage, 16 embedding / r8 / trunk channels,
hidden 64, 4 GroupNorm groups) and the samples' input size, bins and objects. One training
step takes --batch GT instances of one object (objects in turn), each as its four in-plane
rotated crops, and trains both stages at once:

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

Deterministic on the CPU for the same samples, options and --threads (torch's
deterministic algorithms, seeded torch and numpy generators). Writes CKPT.pth atomically:
{'network': state_dict (the official checkpoint key, loaded by export_mrcnet.py with
strict=True), 'bopeval': widths, input size, bins, depth range, objects, fov mode,
persp_correction and the training options}, and CKPT.log.json with the loss curve and times.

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
from mrcnet_net import MRCNet, Widths, Flags  # noqa: E402

LOSS_WEIGHTS = dict(xy_clf=2.0, z_clf=2.0, rot_clf=0.5, mask=1.0, rot_reg=1.0, xy_reg=1.0,
                    z_reg=0.2)


def load_samples(d):
    with open(os.path.join(d, 'samples.json')) as f:
        meta = json.load(f)
    names = ['img4', 'render4', 'mask', 'rot_label', 'rot_nearest', 'fov', 'fov2', 'tau',
             'tau0', 'tau_reg', 'delta_R', 'obj_index']
    arrays = {n: np.load(os.path.join(d, n + '.npy')) for n in names}
    return meta, arrays


def sigmoid_focal(logits, target, gamma=2.0, pos_w=10.0, neg_w=0.1):
    p = torch.sigmoid(logits)
    pos = target * (1 - p) ** gamma * F.binary_cross_entropy_with_logits(
        logits, torch.ones_like(logits), reduction='none')
    neg = (1 - target) * p ** gamma * F.binary_cross_entropy_with_logits(
        logits, torch.zeros_like(logits), reduction='none')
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


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--samples', required=True)
    ap.add_argument('--out', required=True)
    ap.add_argument('--labels', choices=['soft', 'hard'], default='soft')
    ap.add_argument('--persp-correction', choices=['on', 'off'], default='on')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--steps', type=int, default=1500)
    ap.add_argument('--batch', type=int, default=8, help='GT instances per step (x 4 crops)')
    ap.add_argument('--lr', type=float, default=2e-3)
    ap.add_argument('--warmup', type=int, default=100)
    ap.add_argument('--threads', type=int, default=2)
    ap.add_argument('--widths', default='', help='JSON object of Widths fields')
    ap.add_argument('--rot-loss', choices=['focal', 'ce'], default='focal',
                    help='rotation classification loss: the official sigmoid focal loss '
                         '(default) or softmax cross-entropy against the normalised labels')
    ap.add_argument('--quiet', action='store_true')
    a = ap.parse_args()

    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    torch.use_deterministic_algorithms(True)
    rng = np.random.RandomState(a.seed)

    meta, arr = load_samples(a.samples)
    S, cells, zbins = meta['input_size'], meta['xy_cells'], meta['depth_bins']
    near, far = meta['depth_range']
    K = meta['num_rotation_bins']
    obj_ids = meta['obj_ids']
    widths = dict(base=8, blocks=[1, 1, 1, 1], emb=16, down=16, reg=16, hidden=64, groups=4)
    if a.widths:
        widths.update(json.loads(a.widths))
    widths.update(n_decoders=len(obj_ids), n_rot=K, n_depth=zbins, n_xy=cells * cells,
                  input_size=S)
    wd = Widths(**{k: tuple(v) if k == 'blocks' else v for k, v in widths.items()})
    net = MRCNet(wd)
    net.train()
    Flags.bn_group = 4
    opt = torch.optim.AdamW(net.parameters(), lr=a.lr, weight_decay=1e-4)

    dz = (far - near) / zbins
    z_centres = torch.tensor(near + (np.arange(zbins) + 0.5) * dz, dtype=torch.float32)
    g = (np.arange(cells) + 0.5) / cells
    gy, gx = np.meshgrid(g, g, indexing='ij')
    cell_xy = torch.tensor(np.stack([gx.ravel(), gy.ravel()], 1), dtype=torch.float32)
    persp = 1.0 if a.persp_correction == 'on' else 0.0

    by_obj = [np.nonzero(arr['obj_index'] == i)[0] for i in range(len(obj_ids))]
    order = [i for i in range(len(obj_ids)) if len(by_obj[i])]
    curve, t0 = [], time.time()
    for step in range(a.steps):
        obj = order[step % len(order)]
        idx = np.sort(rng.choice(by_obj[obj], size=a.batch, replace=len(by_obj[obj]) < a.batch))
        lr = a.lr * (step + 1) / a.warmup if step < a.warmup else \
            5e-6 + 0.5 * (a.lr - 5e-6) * (1 + math.cos(math.pi * (step - a.warmup) /
                                                       max(1, a.steps - a.warmup)))
        for pg in opt.param_groups:
            pg['lr'] = lr

        def t(name, dtype=torch.float32):
            v = torch.from_numpy(arr[name][idx])
            return v.reshape((-1,) + v.shape[2:]).to(dtype)
        img4 = t('img4') / 255.0
        render4 = t('render4') / 255.0
        fov, fov2 = t('fov') * persp, t('fov2') * persp
        tau, tau0, tau_reg = t('tau'), t('tau0'), t('tau_reg')
        n = img4.shape[0]

        rot, z, xy, mask, r4, r8, r16 = net.stage1(img4, fov, obj)
        # Labels.
        if a.labels == 'soft':
            rot_t = t('rot_label') / 255.0
            z_t = torch.softmax(-(tau[:, 2:3] - z_centres[None]) ** 2 / (0.5 * dz) ** 2, 1)
            xy_t = torch.softmax(-4 * cells ** 2 * ((tau[:, None, :2] + 0.5 - cell_xy[None]) ** 2)
                                 .sum(2), 1)
        else:
            rot_t = F.one_hot(t('rot_nearest', torch.long), K).float()
            zi = ((tau[:, 2] - near) / dz).floor().clamp(0, zbins - 1).long()
            col = ((tau[:, 0] + 0.5) * cells).floor().clamp(0, cells - 1).long()
            row = ((tau[:, 1] + 0.5) * cells).floor().clamp(0, cells - 1).long()
            z_t = F.one_hot(zi, zbins).float()
            xy_t = F.one_hot(row * cells + col, cells * cells).float()
        losses = dict(
            rot_clf=(sigmoid_focal(rot, rot_t) if a.rot_loss == 'focal' else
                     -(rot_t / rot_t.sum(1, keepdim=True).clamp_min(1e-6) *
                       F.log_softmax(rot, 1)).sum(1).mean()),
            z_clf=softmax_focal(z, z_t),
            xy_clf=softmax_focal(xy, xy_t),
            mask=F.binary_cross_entropy_with_logits(mask[:, 0], t('mask')))
        # Stage 2 on the renders of the classified poses.
        rot6d, z_res, xy_res = net.stage2(r4, r8, r16, render4, fov2, obj)
        dR = rot6d_to_matrix(rot6d)
        losses['rot_reg'] = (dR - t('delta_R')).abs().sum((1, 2)).mean()
        losses['xy_reg'] = ((xy_res - (tau_reg[:, :2] - tau0[:, :2])) * cells).abs().sum(1).mean()
        losses['z_reg'] = ((z_res[:, 0] - (tau_reg[:, 2] - tau0[:, 2])) / dz).abs().mean()
        loss = sum(LOSS_WEIGHTS[k] * v for k, v in losses.items())
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), 10.0)
        opt.step()
        if step % 50 == 0 or step == a.steps - 1:
            curve.append(dict(step=step, loss=float(loss), lr=lr,
                              **{k: float(v) for k, v in losses.items()}))
            if not a.quiet:
                el = time.time() - t0
                print(f'\rtrain_mrcnet: step {step + 1}/{a.steps} loss {float(loss):.3f} '
                      f'({el:.0f} s)', end='', file=sys.stderr, flush=True)
    if not a.quiet:
        print(file=sys.stderr)
    Flags.bn_group = 0
    train_s = time.time() - t0
    info = dict(widths=asdict(wd), obj_ids=obj_ids, depth_range=[near, far],
                fov_mode=meta['fov_mode'], persp_correction=a.persp_correction == 'on',
                training=dict(labels=a.labels, rot_loss=a.rot_loss, seed=a.seed, steps=a.steps, batch=a.batch,
                              lr=a.lr, warmup=a.warmup, threads=a.threads,
                              samples=meta))
    info['widths']['blocks'] = list(info['widths']['blocks'])
    tmp = a.out + '.tmp'
    torch.save({'network': net.state_dict(), 'bopeval': info}, tmp)
    os.replace(tmp, a.out)
    log = dict(train_s=train_s, steps=a.steps, curve=curve, options=info['training'])
    with open(a.out + '.log.json.tmp', 'w') as f:
        json.dump(log, f, indent=1)
    os.replace(a.out + '.log.json.tmp', os.path.splitext(a.out)[0] + '.log.json')


if __name__ == '__main__':
    main()
