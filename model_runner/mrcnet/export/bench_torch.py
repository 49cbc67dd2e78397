#!/usr/bin/python3
"""PyTorch side of bench_mrcnet: CPU ms per call of stage 1 and stage 2 (the same graphs the
ONNX export holds, reference forward) for batch 1 and 4. Prints one JSON line."""
import argparse
import json
import os
import sys
import time

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mrcnet_net import MRCNet, Widths  # noqa

ap = argparse.ArgumentParser()
ap.add_argument('--widths', choices=['fixture', 'official'], default='fixture')
ap.add_argument('--n-rot', type=int, default=576)
ap.add_argument('--n-decoders', type=int, default=8)
ap.add_argument('--rounds', type=int, default=3)
ap.add_argument('--threads', type=int, default=0)
a = ap.parse_args()
if a.threads > 0:
    torch.set_num_threads(a.threads)
wd = (Widths.fixture if a.widths == 'fixture' else Widths.official)(a.n_decoders, a.n_rot)
net = MRCNet(wd).eval()
out = {}
with torch.no_grad():
    for n in (1, 4):
        img4, fov = torch.rand(n, 4, 256, 256), torch.rand(n, 3)
        best1 = best2 = 1e9
        net.stage2(*net.stage1(img4, fov, 0)[4:], img4, fov, 0)  # warm-up
        for _ in range(a.rounds):
            t0 = time.perf_counter()
            rot, z, xy, mask, r4, r8, r16 = net.stage1(img4, fov, 0)
            t1 = time.perf_counter()
            net.stage2(r4, r8, r16, img4, fov, 0)
            t2 = time.perf_counter()
            best1, best2 = min(best1, t1 - t0), min(best2, t2 - t1)
        out[f'stage1_b{n}_ms'] = best1 * 1e3
        out[f'stage2_b{n}_ms'] = best2 * 1e3
out['torch'] = torch.__version__
out['threads'] = torch.get_num_threads()
print(json.dumps(out))
