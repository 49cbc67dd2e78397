#!/usr/bin/env python3
"""Writes tests/data/coco/rle_pycocotools.json: pycocotools' mask.encode / area / toBbox / iou on
masks (needs pycocotools, see tests/data/SOURCES.md). Usage: make_rle_reference.py
tests/data/coco/synth_case/synth/test > tests/data/coco/rle_pycocotools.json"""
import json, sys, glob, os
import numpy as np
from PIL import Image
from pycocotools import mask as mu
root = sys.argv[1]  # tests/data/coco/synth_case/synth/test
out = []
for p in sorted(glob.glob(os.path.join(root, "*/mask_visib/*.png")))[:6]:
    m = (np.array(Image.open(p)) > 0).astype(np.uint8)
    r = mu.encode(np.asfortranarray(m))
    out.append({"file": os.path.relpath(p, os.path.dirname(os.path.dirname(root))), "counts": r["counts"].decode(),
                "size": r["size"], "area": int(mu.area(r)), "bbox": [float(v) for v in mu.toBbox(r)]})
rng = np.random.default_rng(3)
edge = {"zeros": np.zeros((13, 17), np.uint8), "ones": np.ones((13, 17), np.uint8),
        "first_pixel": np.zeros((13, 17), np.uint8), "last_pixel": np.zeros((13, 17), np.uint8),
        "noise": (rng.uniform(size=(13, 17)) > 0.5).astype(np.uint8),
        "long_runs": np.zeros((300, 400), np.uint8)}
edge["first_pixel"][0, 0] = 1
edge["last_pixel"][-1, -1] = 1
edge["long_runs"][100:, 200:] = 1
for name, m in edge.items():
    r = mu.encode(np.asfortranarray(m))
    e = {"name": name, "counts": r["counts"].decode(), "size": r["size"], "area": int(mu.area(r)),
         "bbox": [float(v) for v in mu.toBbox(r)]}
    if m.size < 1000:
        e["rows"] = ["".join(str(int(v)) for v in row) for row in m]
    out.append(e)
# rleIou of pairs (pycocotools mask.iou), crowd and not
rles = [mu.encode(np.asfortranarray(m)) for m in [edge["noise"], edge["ones"], edge["first_pixel"]]]
ious = mu.iou(rles, rles, [0, 1, 0]).tolist()
json.dump({"masks": out, "iou_dt_noise_ones_first_vs_gt_same_crowd_010": ious}, sys.stdout, indent=1)
