"""bopeval.MrcNetSampler and the torch Dataset BopSplitSamples
(model_runner/mrcnet/train/bop_samples.py) against the npy cache of `bopeval mrcnet-samples`.

A small `bopeval synth --split train_pbr --random-appearance` split (2 scenes x 3 images) is
sampled in place (PNG: every array equal to the cache's row, byte for byte), and after a
conversion into the LM-O layout (folder lmo/, rgb/*.jpg as BOP's train_pbr: the arrays that do
not come from the rgb pixels equal, the crops close), through a torch DataLoader with two
worker processes. Then the bad inputs: no scene_gt_info.json, a missing mask_visib image,
objects of obj_ids not in models_info or without an instance, a K no grid has, a missing mesh
folder.

Run by ctest (test `python_module`, with PYTHONPATH, BOPEVAL_BINARY and BOPEVAL_TEST_OUT as for
bopeval_module_test.py). The torch part skips without Debian's python3-torch, the LM-O (JPEG)
part without python3-pil.
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import bopeval

try:
    import torch
    import torch.utils.data
except ImportError:
    torch = None
try:
    from PIL import Image
except ImportError:
    Image = None

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "model_runner", "mrcnet", "train"))

NAMES = ["img4", "render4", "mask", "rot_label", "rot_nearest", "fov", "fov2", "tau", "tau0",
         "tau_reg", "delta_R", "obj_index"]
K = 576
SEED = 3
OPTIONS = dict(rotation_bins=K, input_size=64, depth_bins=200, depth_range=(0.2, 5.0))


def run_cli(*args):
    subprocess.run([os.environ["BOPEVAL_BINARY"], *args], check=True, stdout=subprocess.DEVNULL)


def load_json(path):
    with open(path) as f:
        return json.load(f)


def to_lmo_layout(src, dst):
    """A copy of the synth dataset folder with rgb/*.png as rgb/*.jpg (quality 95)."""
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("*.png"))
    for root, _, files in os.walk(src):
        for name in files:
            if not name.endswith(".png"):
                continue
            path = os.path.join(root, name)
            out = os.path.join(dst, os.path.relpath(path, src))
            if os.path.basename(root) == "rgb":
                Image.open(path).convert("RGB").save(out[:-4] + ".jpg", quality=95)
            else:
                shutil.copyfile(path, out)


def split_and_cache(cls):
    """A test class's folder (cls.out) with a small synth train_pbr split (cls.png) and its
    mrcnet-samples cache (cls.cache_dir; arrays cls.cache, samples.json cls.cache_meta)."""
    out_root = os.environ["BOPEVAL_TEST_OUT"]
    os.makedirs(out_root, exist_ok=True)
    cls.out = tempfile.mkdtemp(dir=out_root)
    run_cli("synth", "--out", os.path.join(cls.out, "synth"), "--split", "train_pbr",
            "--random-appearance", "--scenes", "2", "--images", "3", "-q")
    cls.png = os.path.join(cls.out, "synth", "synth")
    cls.cache_dir = os.path.join(cls.out, "cache")
    run_cli("mrcnet-samples", "--dataset-dir", cls.png, "--out", cls.cache_dir,
            "--rotation-bins", str(K), "--seed", str(SEED), "-q")
    cls.cache = {n: np.load(os.path.join(cls.cache_dir, n + ".npy")) for n in NAMES}
    cls.cache_meta = load_json(os.path.join(cls.cache_dir, "samples.json"))


class SamplerTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        split_and_cache(cls)
        cls.sampler = bopeval.MrcNetSampler(cls.png, "train_pbr", **OPTIONS)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.out)

    def broken_copy(self, name):
        dst = os.path.join(self.out, name)
        shutil.copytree(self.png, dst)
        return dst

    def test_sample_equals_the_cache_rows(self):
        s = self.sampler
        n = self.cache_meta["num_instances"]
        self.assertGreater(n, 5)
        self.assertEqual(len(s), n)
        meta = dict(self.cache_meta)
        del meta["seed"]
        self.assertEqual(s.meta, meta)
        self.assertEqual(s.obj_ids, self.cache_meta["obj_ids"])
        self.assertEqual(s.instances.dtype, np.int32)
        self.assertEqual(s.instances.shape, (n, 4))
        np.testing.assert_array_equal(s.instances[:, 3], self.cache["obj_index"])
        for i in range(n):
            d = s.sample(i, seed=SEED)
            self.assertEqual(sorted(d), sorted(NAMES))
            for name in NAMES:
                want = self.cache[name][i]
                got = np.asarray(d[name])
                self.assertEqual(got.dtype, want.dtype if name != "obj_index" else got.dtype)
                self.assertEqual(got.shape, want.shape, name)
                np.testing.assert_array_equal(got, want, err_msg="%s row %d" % (name, i))
        self.assertIsInstance(s.sample(0)["obj_index"], int)
        # Another seed: other boxes; the default seed is 1.
        self.assertFalse(np.array_equal(s.sample(0, seed=SEED + 1)["img4"], self.cache["img4"][0]))
        np.testing.assert_array_equal(s.sample(1)["img4"], s.sample(1, seed=1)["img4"])
        with self.assertRaises(IndexError):
            s.sample(n)

    def test_threads_give_the_same_samples(self):
        from concurrent.futures import ThreadPoolExecutor
        n = len(self.sampler)
        with ThreadPoolExecutor(2) as pool:
            got = list(pool.map(lambda i: self.sampler.sample(i, seed=SEED)["rot_label"],
                                range(n)))
        np.testing.assert_array_equal(np.stack(got), self.cache["rot_label"])

    def test_bad_options(self):
        with self.assertRaisesRegex(ValueError, "rotation_bins.*1000"):
            bopeval.MrcNetSampler(self.png, rotation_bins=1000)
        with self.assertRaisesRegex(ValueError, "input_size"):
            bopeval.MrcNetSampler(self.png, input_size=48)
        with self.assertRaisesRegex(ValueError, "fov_mode"):
            bopeval.MrcNetSampler(self.png, fov_mode="wide")
        with self.assertRaisesRegex(bopeval.InputError, "split folder"):
            bopeval.MrcNetSampler(self.png, "train_nope")

    def test_bad_objects(self):
        with self.assertRaisesRegex(bopeval.InputError, "object 99 of obj_ids") as cm:
            bopeval.MrcNetSampler(self.png, obj_ids=[1, 99], **OPTIONS)
        self.assertTrue(cm.exception.file.endswith("models_info.json"), cm.exception.file)
        # An object of models_info (with a mesh) that has no instance in the split: refused
        # when obj_ids names it, skipped when obj_ids is None (every object of models_info).
        d = self.broken_copy("extra_object")
        for folder in ("models", "models_eval"):
            path = os.path.join(d, folder, "models_info.json")
            info = load_json(path)
            info["77"] = info["1"]
            with open(path, "w") as f:
                json.dump(info, f)
            shutil.copyfile(os.path.join(d, folder, "obj_000001.ply"),
                            os.path.join(d, folder, "obj_000077.ply"))
        with self.assertRaisesRegex(bopeval.InputError,
                                    "object 77 of obj_ids has no GT instance") as cm:
            bopeval.MrcNetSampler(d, obj_ids=[1, 77], **OPTIONS)
        self.assertEqual(cm.exception.field, "obj_ids")
        s = bopeval.MrcNetSampler(d, **OPTIONS)
        self.assertEqual(s.obj_ids, self.sampler.obj_ids + [77])
        np.testing.assert_array_equal(s.instances, self.sampler.instances)
        shutil.rmtree(d)

    def test_bad_files(self):
        d = self.broken_copy("broken")
        scene = os.path.join(d, "train_pbr", sorted(os.listdir(os.path.join(d, "train_pbr")))[0])
        # A missing mask: the sample that needs it fails, naming the file.
        s = bopeval.MrcNetSampler(d, **OPTIONS)
        scene_id, im_id, gt_id, _ = s.instances[0]
        mask = os.path.join(d, "train_pbr", "%06d" % scene_id, "mask_visib",
                            "%06d_%06d.png" % (im_id, gt_id))
        os.remove(mask)
        with self.assertRaisesRegex(bopeval.InputError, "mask_visib image missing") as cm:
            s.sample(0)
        self.assertEqual(cm.exception.file, mask)
        s.sample(len(s) - 1)  # the others still work
        # No mesh folder of that name.
        with self.assertRaisesRegex(bopeval.InputError, "mesh_folder") as cm:
            bopeval.MrcNetSampler(d, mesh_folder="models_cad", **OPTIONS)
        self.assertEqual(cm.exception.field, "mesh_folder")
        # No scene_gt_info.json: says how to make it.
        os.remove(os.path.join(scene, "scene_gt_info.json"))
        with self.assertRaisesRegex(bopeval.InputError, "bopeval gt-info") as cm:
            bopeval.MrcNetSampler(d, **OPTIONS)
        self.assertEqual(cm.exception.file, os.path.join(scene, "scene_gt_info.json"))
        # The CLI: the same error, exit code 2, nothing written.
        r = subprocess.run([os.environ["BOPEVAL_BINARY"], "mrcnet-samples", "--dataset-dir", d,
                            "--out", os.path.join(self.out, "none"), "-q"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("scene_gt_info.json", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.out, "none")))

    @unittest.skipIf(Image is None, "python3-pil is not installed (apt-get install python3-pil)")
    def test_lmo_layout_with_jpeg_and_models_cad(self):
        lmo = os.path.join(self.out, "lmo")
        to_lmo_layout(self.png, lmo)
        rgb = os.path.join(lmo, "train_pbr", "000001", "rgb")
        self.assertTrue(os.listdir(rgb))
        self.assertTrue(all(f.endswith(".jpg") for f in os.listdir(rgb)))
        shutil.copytree(os.path.join(lmo, "models"), os.path.join(lmo, "models_cad"))
        shutil.rmtree(os.path.join(lmo, "models"))  # T-LESS-like: only models_cad + models_eval
        s = bopeval.MrcNetSampler(lmo, "train_pbr", mesh_folder="models_cad", **OPTIONS)
        self.assertEqual(len(s), self.cache_meta["num_instances"])
        for i in range(len(s)):
            d = s.sample(i, seed=SEED)
            for name in NAMES:
                if name == "img4":
                    continue
                np.testing.assert_array_equal(np.asarray(d[name]), self.cache[name][i], name)
            want = self.cache["img4"][i].astype(np.int32)
            got = d["img4"].astype(np.int32)
            np.testing.assert_array_equal(got[:, 3], want[:, 3])  # the box channel
            self.assertLess(np.abs(got[:, :3] - want[:, :3]).mean(), 4.0)  # JPEG at 95
            self.assertGreater(np.abs(got[:, :3] - want[:, :3]).max(), 0)  # not the PNG


@unittest.skipIf(torch is None, "python3-torch is not installed (apt-get install python3-torch)")
class BopSplitSamplesTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        split_and_cache(cls)
        if Image is not None:
            cls.lmo = os.path.join(cls.out, "lmo")
            to_lmo_layout(cls.png, cls.lmo)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.out)

    def batches(self, ds, batch_size=4):
        import bop_samples
        loader = torch.utils.data.DataLoader(ds, batch_size=batch_size, shuffle=False,
                                             num_workers=2,
                                             worker_init_fn=bop_samples.worker_init_fn)
        return list(loader)

    def check_batches(self, batches, n, exact_images=True):
        rows = 0
        for b in batches:
            self.assertEqual(sorted(b), sorted(NAMES))
            m = len(b["obj_index"])
            for name in NAMES:
                want = self.cache[name][rows:rows + m]
                got = b[name].numpy()
                self.assertEqual(got.dtype, want.dtype if name != "obj_index" else np.int64)
                self.assertEqual(got.shape, want.shape, name)
                if name == "img4" and not exact_images:
                    diff = np.abs(got[:, :, :3].astype(np.int32) - want[:, :, :3])
                    self.assertLess(diff.mean(), 4.0)
                    np.testing.assert_array_equal(got[:, :, 3], want[:, :, 3])
                else:
                    np.testing.assert_array_equal(got, want, err_msg=name)
            rows += m
        self.assertEqual(rows, n)

    def test_loader_equals_the_cache(self):
        import bop_samples
        ds = bop_samples.BopSplitSamples(self.png, "train_pbr", seed=SEED, **OPTIONS)
        n = self.cache_meta["num_instances"]
        self.assertEqual(len(ds), n)
        for key in ("input_size", "xy_cells", "depth_bins", "depth_range", "num_rotation_bins",
                    "fov_mode", "obj_ids", "num_instances"):
            self.assertEqual(ds.meta[key], self.cache_meta[key], key)
        np.testing.assert_array_equal(ds.obj_index, self.cache["obj_index"])
        self.assertIsNone(ds._sampler)  # the parent keeps none for the workers to inherit
        a = self.batches(ds)
        self.assertIsNone(ds._sampler)  # the workers built their own
        self.check_batches(a, n)
        # Determinism: a second loader gives the same batches.
        b = self.batches(ds)
        for x, y in zip(a, b):
            for name in NAMES:
                self.assertTrue(torch.equal(x[name], y[name]), name)
        # Epoch 1: other boxes and renders, the same labels' shapes; back to 0: the cache.
        ds.set_epoch(1)
        self.assertNotEqual(ds.seed_for(0), SEED)
        e1 = self.batches(ds)
        self.assertFalse(torch.equal(e1[0]["img4"], a[0]["img4"]))
        np.testing.assert_array_equal(
            e1[0]["img4"][0].numpy(),
            bopeval.MrcNetSampler(self.png, **OPTIONS).sample(0, seed=ds.seed_for(0))["img4"])
        ds.set_epoch(0)
        self.check_batches(self.batches(ds, batch_size=3), n)
        # In this process (no workers): built once, then reused.
        self.assertEqual(ds[2]["obj_index"], self.cache["obj_index"][2])
        sampler = ds._sampler
        ds[3]
        self.assertIs(ds._sampler, sampler)
        with self.assertRaises(IndexError):
            ds[n]

    @unittest.skipIf(Image is None, "python3-pil is not installed (apt-get install python3-pil)")
    def test_loader_on_the_lmo_layout(self):
        import bop_samples
        ds = bop_samples.BopSplitSamples(self.lmo, "train_pbr", seed=SEED, **OPTIONS)
        self.check_batches(self.batches(ds), self.cache_meta["num_instances"],
                           exact_images=False)

    def test_bad_input_in_the_constructor(self):
        import bop_samples
        with self.assertRaisesRegex(bopeval.InputError, "object 99 of obj_ids"):
            bop_samples.BopSplitSamples(self.png, obj_ids=[99], **OPTIONS)
        with self.assertRaisesRegex(ValueError, "rotation_bins"):
            bop_samples.BopSplitSamples(self.png, rotation_bins=1000)


if __name__ == "__main__":
    unittest.main()
