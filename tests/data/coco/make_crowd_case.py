#!/usr/bin/env python3
"""Writes the hand-made COCO case of tests/data/coco/crowd/ (numpy only): a BOP dataset folder
synth/ with test_targets_bop19.json and per-scene scene_gt_coco.json (crowd and ignored GT,
a GT id 0, images without GT, images without results), and the results file
results/hand_synth-test.json (ties, > 100 results in one image, results outside the targets).
Usage: make_crowd_case.py OUT_DIR"""
import json, os, sys
import numpy as np

H, W = 120, 160
rng = np.random.default_rng(7)


def rle_counts(m):
    """Uncompressed COCO RLE of a (H, W) mask, column-major, starting with a run of zeros."""
    v = m.ravel(order="F").astype(np.uint8)
    counts, last, run = [], 0, 0
    for x in v:
        if x != last:
            counts.append(run)
            run, last = 0, x
        run += 1
    counts.append(run)
    return counts


def rle_string(counts):
    """maskApi.c rleToString."""
    s = []
    for i, c in enumerate(counts):
        x = c - counts[i - 2] if i > 2 else c
        more = True
        while more:
            ch = x & 0x1F
            x >>= 5
            more = (x != -1) if (ch & 0x10) else (x != 0)
            if more:
                ch |= 0x20
            s.append(chr(ch + 48))
    return "".join(s)


def rect(x, y, w, h):
    m = np.zeros((H, W), np.uint8)
    m[y:y + h, x:x + w] = 1
    return m


def blob(cx, cy, rx, ry):
    yy, xx = np.mgrid[0:H, 0:W]
    return (((xx - cx) / rx) ** 2 + ((yy - cy) / ry) ** 2 <= 1).astype(np.uint8)


def bbox_of(m):
    ys, xs = np.nonzero(m)
    return [int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1)]


def jitter(m, dx, dy):
    return np.roll(np.roll(m, dy, axis=0), dx, axis=1)


out = sys.argv[1]
ds = os.path.join(out, "synth")
# scene -> image -> list of (obj_id, mask, iscrowd, ignore)
scenes = {
    1: {
        0: [(1, blob(40, 40, 20, 15), 0, False), (2, rect(90, 20, 50, 60), 0, False),
            (1, rect(5, 80, 12, 10), 0, False), (3, rect(100, 90, 20, 20), 0, True)],
        1: [(1, rect(0, 0, 150, 110), 1, False), (1, blob(60, 60, 10, 8), 0, False),
            (2, blob(120, 30, 25, 20), 0, False)],
        2: [],  # an image without GT (results there are false positives)
        3: [(2, blob(80, 60, 30, 25), 0, False), (3, rect(10, 10, 25, 30), 0, False)],  # no results
    },
    2: {
        5: [(3, blob(50, 50, 35, 30), 0, False), (3, blob(110, 70, 30, 35), 0, False),
            (1, rect(20, 90, 8, 8), 0, True), (2, rect(60, 5, 90, 20), 1, False)],
        6: [(1, blob(80, 60, 60, 45), 0, False), (2, rect(10, 10, 30, 30), 0, False)],
        7: [],
    },
    3: {0: [], 1: [(4, rect(30, 30, 40, 40), 0, False)]},
}
targets = []
for scene_id in [2, 1, 3]:  # the merge follows the targets' scene order
    for im_id in scenes[scene_id]:
        targets.append({"im_id": im_id, "inst_count": 1, "obj_id": 1, "scene_id": scene_id})
os.makedirs(ds, exist_ok=True)
with open(os.path.join(ds, "test_targets_bop19.json"), "w") as f:
    json.dump(targets, f, indent=1)

results = []
for scene_id, ims in scenes.items():
    sd = os.path.join(ds, "test", f"{scene_id:06d}")
    os.makedirs(sd, exist_ok=True)
    images, anns = [], []
    ann_id = 0 if scene_id == 1 else 1  # scene 1 has a GT id 0 (counted as unmatched)
    for im_id, gts in ims.items():
        images.append({"id": im_id, "file_name": f"rgb/{im_id:06d}.png", "width": W, "height": H})
        t = round(float(rng.uniform(0.05, 0.2)), 4)
        for obj_id, m, crowd, ign in gts:
            anns.append({"id": ann_id, "image_id": im_id, "category_id": obj_id, "iscrowd": crowd,
                         "area": int(m.sum()), "bbox": bbox_of(m), "ignore": ign,
                         "segmentation": {"counts": rle_counts(m), "size": [H, W]},
                         "width": W, "height": H})
            ann_id += 1
            if scene_id == 1 and im_id == 3:
                continue
            for k in range(int(rng.integers(1, 4))):  # 1-3 results per GT: duplicates
                d = jitter(m, int(rng.integers(-4, 5)), int(rng.integers(-4, 5)))
                if d.sum() == 0:
                    continue
                cat = obj_id if rng.uniform() > 0.1 else int(rng.integers(1, 5))
                results.append({"scene_id": scene_id, "image_id": im_id, "category_id": cat,
                                "score": round(float(rng.uniform(0.1, 1.0)), 1),  # ties
                                "bbox": [float(v) + round(float(rng.normal(0, 1.5)), 2)
                                         for v in bbox_of(d)],
                                "segmentation": {"counts": rle_string(rle_counts(d)), "size": [H, W]},
                                "time": t})
        if scene_id == 1 and im_id == 2:  # false positives only
            for k in range(3):
                d = rect(int(rng.integers(0, 100)), int(rng.integers(0, 80)), 30, 20)
                results.append({"scene_id": 1, "image_id": 2, "category_id": int(rng.integers(1, 4)),
                                "score": round(float(rng.uniform(0.1, 1.0)), 1),
                                "bbox": [float(v) for v in bbox_of(d)],
                                "segmentation": {"counts": rle_string(rle_counts(d)), "size": [H, W]},
                                "time": t})
        if scene_id == 2 and im_id == 6:  # 110 small results: maxDets 100 cuts them
            for k in range(110):
                x, y = int(rng.integers(0, 150)), int(rng.integers(0, 110))
                d = rect(x, y, int(rng.integers(3, 10)), int(rng.integers(3, 10)))
                results.append({"scene_id": 2, "image_id": 6, "category_id": int(rng.integers(1, 3)),
                                "score": round(float(rng.uniform(0.0, 0.5)), 2),
                                "bbox": [float(v) for v in bbox_of(d)],
                                "segmentation": {"counts": rle_string(rle_counts(d)), "size": [H, W]},
                                "time": t})
    coco = {"info": {"description": "synth_test"}, "licenses": [],
            "categories": [{"id": i, "name": str(i), "supercategory": "synth"} for i in range(1, 5)],
            "images": images, "annotations": anns}
    with open(os.path.join(sd, "scene_gt_coco.json"), "w") as f:
        json.dump(coco, f)
# Results outside the targets (scene 4, scene 1 image 9): dropped, their times still count.
d = rect(10, 10, 20, 20)
for s, i in [(4, 0), (1, 9)]:
    results.append({"scene_id": s, "image_id": i, "category_id": 1, "score": 0.9,
                    "bbox": [10.0, 10.0, 20.0, 20.0],
                    "segmentation": {"counts": rle_string(rle_counts(d)), "size": [H, W]},
                    "time": 0.5})
order = rng.permutation(len(results))  # file order is not image order
os.makedirs(os.path.join(out, "results"), exist_ok=True)
with open(os.path.join(out, "results", "hand_synth-test.json"), "w") as f:
    f.write("[\n" + ",\n".join(json.dumps(results[i]) for i in order) + "\n]\n")
