"""model_runner/mrcnet/train/train_mrcnet.py and the export of its checkpoints (Debian's
python3-torch and python3-onnx): the training forward against the inference forward, the
correlation's hand-written backward, determinism and exact resume, the on-the-fly loader
against the samples cache, and bad input.

Environment (set by ctest): BOPEVAL_BINARY (the bopeval CLI), BOPEVAL_TEST_OUT (a folder of
the build tree for the outputs), PYTHONPATH holding the bopeval module.
"""

import json
import os
import shutil
import subprocess
import sys
import unittest

import numpy as np

try:
    import torch
except ImportError:  # the test fails: CI installs python3-torch (.ci/setup)
    torch = None

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..', '..'))
TRAIN_DIR = os.path.join(ROOT, 'model_runner', 'mrcnet', 'train')
EXPORT_DIR = os.path.join(ROOT, 'model_runner', 'mrcnet', 'export')
TRAIN = os.path.join(TRAIN_DIR, 'train_mrcnet.py')
EXPORT = os.path.join(EXPORT_DIR, 'export_mrcnet.py')
BIN = os.environ.get('BOPEVAL_BINARY', '')
OUT = os.environ.get('BOPEVAL_TEST_OUT', '')
sys.path.insert(0, TRAIN_DIR)
sys.path.insert(0, EXPORT_DIR)


def run(args, **kw):
    return subprocess.run(args, capture_output=True, text=True, **kw)


def state_equal(a, b):
    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


@unittest.skipIf(torch is None, 'needs python3-torch')
class TrainMrcNetTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not BIN or not OUT:
            raise unittest.SkipTest('run through ctest (BOPEVAL_BINARY, BOPEVAL_TEST_OUT)')
        cls.out = os.path.join(OUT, 'train_mrcnet')
        shutil.rmtree(cls.out, ignore_errors=True)
        os.makedirs(cls.out)
        r = run([BIN, 'synth', '--out', os.path.join(cls.out, 'data'), '--split', 'train_pbr',
                 '--random-appearance', '--poses', 'resting', '--seed', '3', '--scenes', '2',
                 '--images', '3', '--objects', '3', '-q'])
        assert r.returncode == 0, r.stderr
        cls.dataset = os.path.join(cls.out, 'data', 'synth')
        cls.samples = os.path.join(cls.out, 'samples')
        r = run([BIN, 'mrcnet-samples', '--dataset-dir', cls.dataset, '--out', cls.samples,
                 '--rotation-bins', '576', '--input-size', '64', '--xy-cells', '16',
                 '--depth-bins', '200', '--depth-range', '0.2', '5.0', '--seed', '1', '-q'])
        assert r.returncode == 0, r.stderr

    def train(self, name, *extra):
        out = os.path.join(self.out, name + '.pth')
        r = run([sys.executable, TRAIN, '--samples', self.samples, '--out', out, '--seed', '1',
                 '--batch', '3', '--threads', '1', '--warmup', '2', '--quiet'] + list(extra))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stderr, '')
        return torch.load(out)

    def test_training_forward_is_the_inference_forward(self):
        # Training normalises each instance's 4 crops together in one batch of many instances
        # (instance-norm view, ASPP centre taps, the hand-written correlation); inference with
        # TTA runs one instance's 4 crops at a time through the reference forward.
        from mrcnet_net import MRCNet, Widths, Flags
        torch.manual_seed(0)
        wd = Widths(base=8, blocks=(1, 1, 1, 1), emb=16, down=16, reg=16, hidden=64, groups=4,
                    n_decoders=2, n_rot=576, n_depth=200, n_xy=256, input_size=64)
        net = MRCNet(wd)
        x, r, fov = torch.rand(12, 4, 64, 64), torch.rand(12, 4, 64, 64), torch.rand(12, 3)

        def forward(sl):
            o = net.stage1(x[sl], fov[sl], 1)
            return list(o[:4]) + list(net.stage2(o[4], o[5], o[6], r[sl], fov[sl], 1))
        try:
            Flags.bn_group = 4
            train_out = forward(slice(0, 12))
        finally:
            Flags.bn_group = 0
        parts = [forward(slice(4 * i, 4 * i + 4)) for i in range(3)]
        for k, t in enumerate(train_out):
            ref = torch.cat([p[k] for p in parts])
            # Measured 2.4e-7 (float32 sums in another order).
            self.assertLess(float((t - ref).abs().max()), 1e-6, f'output {k}')

    def test_correlation_backward(self):
        from mrcnet_net import _CorrelationFn, PATCH
        torch.manual_seed(1)
        a = torch.randn(2, 3, 4, 5, dtype=torch.float64, requires_grad=True)
        b = torch.randn(2, 3, 4 + PATCH - 1, 5 + PATCH - 1, dtype=torch.float64,
                        requires_grad=True)
        self.assertTrue(torch.autograd.gradcheck(_CorrelationFn.apply, (a, b)))
        # The forward is the export path's loop, value for value.
        h, w = 4, 5
        loop = torch.cat([(a * b[:, :, dy:dy + h, dx:dx + w]).sum(1, keepdim=True)
                          for dy in range(PATCH) for dx in range(PATCH)], 1)
        self.assertTrue(torch.equal(_CorrelationFn.apply(a, b), loop))

    def test_deterministic_and_resume_is_exact(self):
        full = self.train('full', '--steps', '4')
        again = self.train('again', '--steps', '4')
        self.assertTrue(state_equal(full['network'], again['network']))
        # A run stopped after step 2 and resumed gives the uninterrupted run's weights.
        two = os.path.join(self.out, 'two.pth')
        r = run([sys.executable, TRAIN, '--samples', self.samples, '--out', two, '--seed', '1',
                 '--batch', '3', '--threads', '1', '--warmup', '2', '--quiet', '--steps', '4',
                 '--save-every', '2', '--stop-after', '2'])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(torch.load(two)['train_state']['step'], 2)
        resumed = self.train('resumed', '--steps', '4', '--resume', two)
        self.assertTrue(state_equal(full['network'], resumed['network']))
        self.assertFalse(state_equal(full['network'], torch.load(two)['network']))
        other = self.train('other', '--steps', '4', '--seed', '2')
        self.assertFalse(state_equal(full['network'], other['network']))

    def test_on_the_fly_training_equals_the_cache(self):
        # The split read in place (bop_samples.py, 2 DataLoader workers) gives the samples cache's
        # items, so the same steps give the same weights, bit for bit.
        cached = self.train('cached', '--steps', '3')
        out = os.path.join(self.out, 'fly.pth')
        r = run([sys.executable, TRAIN, '--dataset-dir', self.dataset, '--rotation-bins', '576',
                 '--out', out, '--seed', '1', '--batch', '3', '--threads', '1', '--warmup', '2',
                 '--workers', '2', '--steps', '3', '--quiet'])
        self.assertEqual(r.returncode, 0, r.stderr)
        fly = torch.load(out)
        self.assertTrue(state_equal(cached['network'], fly['network']))
        self.assertEqual(fly['bopeval']['obj_ids'], [1, 2, 3])
        # An object subset: its own decoders only.
        sub = os.path.join(self.out, 'sub.pth')
        r = run([sys.executable, TRAIN, '--dataset-dir', self.dataset, '--rotation-bins', '576',
                 '--obj-ids', '1,3', '--out', sub, '--batch', '2', '--threads', '1',
                 '--workers', '0', '--steps', '2', '--quiet'])
        self.assertEqual(r.returncode, 0, r.stderr)
        ck = torch.load(sub)
        self.assertEqual(ck['bopeval']['obj_ids'], [1, 3])
        self.assertEqual(ck['network']['backbone.decoder.conv_last.weights'].shape[0], 2)
        # An object the split does not have, a split without scene_gt_info.json: one line.
        r = run([sys.executable, TRAIN, '--dataset-dir', self.dataset, '--obj-ids', '7',
                 '--out', sub + '.x', '--steps', '1'])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertIn('7', r.stderr)
        self.assertFalse(os.path.exists(sub + '.x'))
        broken = os.path.join(self.out, 'broken')
        shutil.rmtree(broken, ignore_errors=True)
        shutil.copytree(self.dataset, broken)
        os.remove(os.path.join(broken, 'train_pbr', '000001', 'scene_gt_info.json'))
        r = run([sys.executable, TRAIN, '--dataset-dir', broken, '--out', sub + '.x',
                 '--steps', '1'])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn('scene_gt_info.json', r.stderr)
        self.assertFalse(os.path.exists(sub + '.x'))

    def test_export_is_quiet_and_checks_the_network(self):
        self.train('exp', '--steps', '2')
        ck = os.path.join(self.out, 'exp.pth')
        out = os.path.join(self.out, 'exp_export')
        r = run([sys.executable, EXPORT, '--checkpoint', ck, '--dataset', 'synth', '--out', out,
                 '--compact', '--quiet', '--batch-sizes', '4'])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout, '')
        self.assertEqual(r.stderr, '')  # no TracerWarning lines
        with open(os.path.join(out, 'model.json')) as f:
            self.assertEqual(json.load(f)['num_rotation_bins'], 576)
        # Another K or input size than the checkpoint's: one line naming it, nothing written.
        for opt, val, msg in (('--num-rotation-bins', '4608', 'num-rotation-bins 576'),
                              ('--input-size', '256', 'input-size 64'),
                              ('--num-rotation-bins', '1000', 'K must be 576, 1944 or 4608')):
            bad = os.path.join(self.out, 'bad_export')
            r = run([sys.executable, EXPORT, '--checkpoint', ck, '--dataset', 'synth', '--out',
                     bad, opt, val])
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn(msg, r.stderr)
            self.assertFalse(os.path.exists(bad))
        # An official-layout state_dict of another K: the tensor is named, nothing written.
        sd = os.path.join(self.out, 'sd.pth')
        torch.save({'network': torch.load(ck)['network']}, sd)
        r = run([sys.executable, EXPORT, '--checkpoint', sd, '--dataset', 'lmo', '--out', bad])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn(sd + ': tensor ', r.stderr)
        self.assertFalse(os.path.exists(bad))

    def test_bad_options_are_one_line(self):
        out = os.path.join(self.out, 'never.pth')
        cases = [
            (['--samples', os.path.join(self.out, 'nothing')], 'samples.json: not found'),
            (['--dataset-dir', self.dataset, '--rotation-bins', '1000'],
             '--rotation-bins: K must be one of 576, 1944, 4608'),
            (['--samples', self.samples, '--device', 'cuda'], 'has no CUDA device'),
            (['--samples', self.samples, '--widths', '{"nope": 1}'], '--widths'),
            (['--samples', self.samples, '--resume', os.path.join(self.out, 'nothing.pth')],
             'not found'),
        ]
        for args, msg in cases:
            if args[-1] == 'cuda' and torch.cuda.is_available():
                continue
            r = run([sys.executable, TRAIN, '--out', out, '--steps', '1'] + args)
            self.assertEqual(r.returncode, 2, (args, r.stderr))
            self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
            self.assertIn(msg, r.stderr)
            self.assertFalse(os.path.exists(out))


if __name__ == '__main__':
    unittest.main()
