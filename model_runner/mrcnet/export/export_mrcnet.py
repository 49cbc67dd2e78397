#!/usr/bin/python3
"""Export MRC-Net to ONNX for bopeval's `mrcnet` runner (OpenCV 4.6 dnn).

Official checkpoint:
  export_mrcnet.py --checkpoint chkpt_lmo/NAME.pth --dataset lmo --out models/mrcnet_lmo \
      [--layout split|monolithic|both] [--batch-sizes 1,4] [--objects 1,5] [--opset 11]
  The state_dict checkpoint['network'] (or the file itself when it is a state_dict) is loaded
  with strict=True. Writes the ONNX files and model.json (see README of model_runner).
  --torchscript (split layout): also writes TorchScript traces (torch.jit.trace, frozen) of
  the same split modules, encoder_b{N}.pt, decoder_obj{obj}_b{N}.pt, heads1_b{N}.pt,
  stage2_b{N}.pt, listed in model.json under "torchscript" (the runner's backend=torch).

TorchScript traces of the test fixture network (rebuilt from the seed in expected.json):
  export_mrcnet.py --fixture-torchscript tests/data/mrcnet_fixture_torchscript \
      [--fixture-from tests/data/mrcnet_fixture]

Test fixture (reduced widths, random weights, a few MB):
  export_mrcnet.py --fixture tests/data/mrcnet_fixture

Synthetic-demo fixture (dataset synth of `bopeval synth`, objects 1..6, split layout, batch 1
and 4, even smaller widths, random weights, compacted tensor names; < 3 MB):
  export_mrcnet.py --fixture-synth tests/data/mrcnet_synth_fixture

Needs Debian's python3-torch (1.13) and python3-onnx (1.12). Use /usr/bin/python3.
"""

import argparse
import json
import math
import os
import struct
import sys
import warnings
import zlib

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mrcnet_net import (MRCNet, Widths, Flags, Stage1, Stage2, Encoder, Decoder, Heads1,  # noqa
                        Trunk2, CondConv)
import reference as ref  # noqa

STAGE1_IN = ['img4', 'fov']
STAGE1_OUT = ['rot_logits', 'z_logits', 'xy_logits', 'mask_logits', 'feat_x4', 'feat_x8',
              'feat_x16']
STAGE2_IN = ['feat_x4', 'feat_x8', 'feat_x16', 'render4', 'fov2']
STAGE2_OUT = ['rot6d_res', 'z_res', 'xy_res']
ENC_OUT = ['enc_x4', 'enc_x8', 'enc_x16']
DEC_OUT = ['feat_x4', 'mask_logits']
HEADS1_OUT = ['rot_logits', 'z_logits', 'xy_logits', 'feat_x8', 'feat_x16']
TRUNK2_IN = ['feat_x4', 'feat_x8', 'feat_x16', 'synt_x4', 'fov2']


def export(module, inputs, names_in, names_out, path, opset):
    Flags.onnx_safe = True
    try:
        # Warnings that say what the graph is by design: the tracer's Python numbers from
        # tensor shapes (the ASPP size, the correlation's window) are constants (one graph per
        # batch size and input size); instance_norm runs with batch statistics (train=True:
        # the BatchStatNorm rewrite); strided Slices are not constant-folded.
        with torch.no_grad(), warnings.catch_warnings():
            warnings.simplefilter('ignore', torch.jit.TracerWarning)
            warnings.filterwarnings('ignore', message='Constant folding - Only steps=1')
            warnings.filterwarnings('ignore', message=".*operator 'instance_norm' is set to "
                                    'train=True')
            torch.onnx.export(module, tuple(inputs), path, input_names=names_in,
                              output_names=names_out, opset_version=opset,
                              do_constant_folding=True)
    finally:
        Flags.onnx_safe = False
    fold_identity_initializers(path)
    import onnx
    onnx.checker.check_model(onnx.load(path))


def trace(module, inputs, path):
    """TorchScript trace of module (the PyTorch forward, not the ONNX-safe one), frozen so
    that a decoder keeps only its object's CondConv weights. Returns the file name."""
    Flags.onnx_safe = False
    module = module.eval()
    with torch.no_grad(), warnings.catch_warnings():
        warnings.simplefilter('ignore', torch.jit.TracerWarning)
        tr = torch.jit.trace(module, tuple(inputs), check_trace=False)
        tr = torch.jit.freeze(tr.eval())
        ref_out = module(*inputs)
        got = tr(*inputs)
    for a, b in zip(ref_out if isinstance(ref_out, tuple) else (ref_out,),
                    got if isinstance(got, tuple) else (got,)):
        if not torch.allclose(a, b, rtol=1e-4, atol=1e-4):
            raise RuntimeError(f'{path}: the trace does not reproduce the module')
    torch.jit.save(tr, path)
    return os.path.basename(path)


def single_object_decoder(net, idx):
    """Decoder(net, idx) on a copy of the backbone whose CondConv layers keep only object idx's
    weights (a trace would otherwise hold every object's)."""
    import copy
    holder = torch.nn.Module()
    holder.backbone = copy.deepcopy(net.backbone)
    for m in holder.backbone.modules():
        if isinstance(m, CondConv):
            m.weights = torch.nn.Parameter(m.weights.data[idx:idx + 1].clone())
            m.bias = torch.nn.Parameter(m.bias.data[idx:idx + 1].clone())
    return Decoder(holder, 0)


def fold_identity_initializers(path):
    """torch.onnx deduplicates equal parameter tensors (e.g. untouched norm weights of 1 and
    biases of 0) into one initializer read through Identity nodes; OpenCV 4.6's importer
    rejects an Identity whose input is an initializer. Give each such output its own copy."""
    import copy
    import onnx
    m = onnx.load(path)
    inits = {i.name: i for i in m.graph.initializer}
    keep = []
    for n in m.graph.node:
        if n.op_type == 'Identity' and len(n.input) == 1 and n.input[0] in inits:
            t = copy.deepcopy(inits[n.input[0]])
            t.name = n.output[0]
            m.graph.initializer.append(t)
        else:
            keep.append(n)
    if len(keep) != len(m.graph.node):
        del m.graph.node[:]
        m.graph.node.extend(keep)
        onnx.save(m, path)


def shapes(wd, n):
    b, e, s = wd.base, wd.emb, wd.input_size
    return dict(img4=(n, 4, s, s), fov=(n, 3), feat_x4=(n, e + 1, s // 4, s // 4),
                feat_x8=(n, wd.down, s // 8, s // 8), feat_x16=(n, wd.down, s // 16, s // 16),
                enc_x4=(n, 2 * b, s // 4, s // 4), enc_x8=(n, 4 * b, s // 8, s // 8),
                enc_x16=(n, 8 * b, s // 16, s // 16))


def rand(shape, gen):
    return torch.rand(shape, generator=gen)


def export_all(net, dataset, objects, out_dir, layouts, batch_sizes, opset, extra=None,
               layout_objects=None, layout_batches=None, torchscript=False, onnx=True,
               obj_list=None, depth_range=None):
    """Writes <out>/<layout>/... ONNX files and model.json per layout (objects per layout:
    layout_objects[layout], default objects). torchscript: also the TorchScript traces of the
    split layout (model.json "torchscript"); onnx=False: the traces only."""
    all_objects = objects
    wd = net.widths
    obj_list = obj_list or ref.object_list(dataset)
    gen = torch.Generator().manual_seed(0)
    written = {}
    for layout in layouts:
        objects = (layout_objects or {}).get(layout, all_objects)
        batches = (layout_batches or {}).get(layout, batch_sizes)
        d = os.path.join(out_dir, layout) if len(layouts) > 1 else out_dir
        os.makedirs(d, exist_ok=True)
        ts = torchscript and layout == 'split'
        ts_files = []
        for n in batches:
            sh = shapes(wd, n)
            img4, fov = rand(sh['img4'], gen), rand(sh['fov'], gen)
            f4, f8, f16 = rand(sh['feat_x4'], gen), rand(sh['feat_x8'], gen), rand(
                sh['feat_x16'], gen)
            if layout == 'split':
                if onnx:
                    export(Encoder(net), [img4], ['img4'], ENC_OUT,
                           os.path.join(d, f'encoder_b{n}.onnx'), opset)
                    export(Heads1(net), [f4, fov], ['feat_x4', 'fov'], HEADS1_OUT,
                           os.path.join(d, f'heads1_b{n}.onnx'), opset)
                    export(Trunk2(net), [f4, f8, f16, f4.clone(), fov], TRUNK2_IN, STAGE2_OUT,
                           os.path.join(d, f'stage2_b{n}.onnx'), opset)
                if ts:
                    ts_files.append(trace(Encoder(net), [img4],
                                          os.path.join(d, f'encoder_b{n}.pt')))
                    ts_files.append(trace(Heads1(net), [f4, fov],
                                          os.path.join(d, f'heads1_b{n}.pt')))
                    ts_files.append(trace(Trunk2(net), [f4, f8, f16, f4.clone(), fov],
                                          os.path.join(d, f'stage2_b{n}.pt')))
            for obj in objects:
                idx = obj_list.index(obj)
                if layout == 'split':
                    e4, e8, e16 = (rand(sh['enc_x4'], gen), rand(sh['enc_x8'], gen),
                                   rand(sh['enc_x16'], gen))
                    if onnx:
                        export(Decoder(net, idx), [e4, e8, e16], ENC_OUT, DEC_OUT,
                               os.path.join(d, f'decoder_obj{obj:06d}_b{n}.onnx'), opset)
                    if ts:
                        ts_files.append(trace(single_object_decoder(net, idx), [e4, e8, e16],
                                              os.path.join(d, f'decoder_obj{obj:06d}_b{n}.pt')))
                else:
                    export(Stage1(net, idx), [img4, fov], STAGE1_IN, STAGE1_OUT,
                           os.path.join(d, f'stage1_obj{obj:06d}_b{n}.onnx'), opset)
                    export(Stage2(net, idx), [f4, f8, f16, img4, fov], STAGE2_IN, STAGE2_OUT,
                           os.path.join(d, f'stage2_obj{obj:06d}_b{n}.onnx'), opset)
        rng = depth_range or ref.DEPTH_RANGES[dataset]
        meta = dict(format='bopeval-mrcnet', version=1, dataset=dataset, layout=layout,
                    num_rotation_bins=wd.n_rot, input_size=wd.input_size, depth_bins=wd.n_depth,
                    xy_cells=int(math.isqrt(wd.n_xy)), depth_range=list(rng),
                    batch_sizes=list(batches), fov_mode='official',
                    mesh_folder='models_cad' if dataset == 'tless' else 'models',
                    objects=[dict(obj_id=o, decoder_index=obj_list.index(o)) for o in objects])
        if ts:
            meta['torchscript'] = ts_files
        if extra:
            meta.update(extra)
        with open(os.path.join(d, 'model.json'), 'w') as f:
            json.dump(meta, f, indent=1)
        written[layout] = d
    return written


def state_dict_of(ck):
    """The state_dict of a loaded checkpoint: its 'network' entry (or the object itself), with
    DataParallel's 'module.' prefixes dropped; None when it is not a dict of tensors."""
    sd = ck['network'] if isinstance(ck, dict) and 'network' in ck else ck
    if not isinstance(sd, dict):
        return None
    return {k[len('module.'):] if k.startswith('module.') else k: v for k, v in sd.items()}


def load_checkpoint(net, path):
    net.load_state_dict(state_dict_of(torch.load(path, map_location='cpu')), strict=True)


def checkpoint_mismatch(net, sd):
    """'' when the state_dict's tensors have the names and shapes of net, else the first
    difference in words (before anything is written)."""
    if sd is None:
        return 'not a state_dict or a checkpoint with a "network" entry'
    want = net.state_dict()
    for k, v in want.items():
        if k not in sd:
            return f'no tensor {k}'
        if tuple(sd[k].shape) != tuple(v.shape):
            return (f'tensor {k} has shape {list(sd[k].shape)}, the network expects '
                    f'{list(v.shape)}')
    extra = sorted(set(sd) - set(want))
    return f'unexpected tensor {extra[0]}' if extra else ''


def checkpoint_meta(ck):
    """The 'bopeval' entry of a loaded checkpoint written by train/train_mrcnet.py (widths,
    input size, bins, objects, fov mode, perspective correction); None for an official one."""
    return ck.get('bopeval') if isinstance(ck, dict) else None


# ---------------------------------------------------------------- fixture
def write_png(path, img):
    """8-bit RGB PNG writer (no PIL / cv2 in Debian's minimal python): img HxWx3 uint8 RGB."""
    h, w, _ = img.shape
    # Filter type 2 (Up) on every row: small differences, compresses well.
    prev = np.zeros_like(img[0])
    rows = []
    for r in range(h):
        rows.append(b'\x02' + ((img[r].astype(np.int16) - prev) % 256).astype(np.uint8).tobytes())
        prev = img[r].astype(np.int16)
    raw = b''.join(rows)

    def chunk(tag, data):
        c = struct.pack('>I', len(data)) + tag + data
        return c + struct.pack('>I', zlib.crc32(tag + data) & 0xffffffff)
    png = b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0))
    png += chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b'')
    with open(path, 'wb') as f:
        f.write(png)


def make_mesh(scale, seed):
    """Subdivided icosahedron, anisotropically scaled and dented (asymmetric), mm."""
    t = (1 + 5 ** 0.5) / 2
    V = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t],
         [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]
    F = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    V = [np.array(v, float) / np.linalg.norm(v) for v in V]
    mid = {}

    def m(a, b):
        key = (min(a, b), max(a, b))
        if key not in mid:
            p = V[a] + V[b]
            V.append(p / np.linalg.norm(p))
            mid[key] = len(V) - 1
        return mid[key]
    F2 = []
    for a, b, c in F:
        ab, bc, ca = m(a, b), m(b, c), m(c, a)
        F2 += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
    V = np.array(V)
    rs = np.random.RandomState(seed)
    V = V * (1 + 0.15 * rs.rand(len(V), 1))
    V = V * np.array(scale) + np.array([3.0, -2.0, 1.0])
    return V.astype(np.float32).astype(np.float64), np.array(F2)


def write_ply(path, V, F):
    with open(path, 'w') as f:
        f.write('ply\nformat ascii 1.0\n')
        f.write(f'element vertex {len(V)}\nproperty float x\nproperty float y\nproperty float z\n')
        f.write(f'element face {len(F)}\nproperty list uchar int vertex_indices\nend_header\n')
        for v in V:
            f.write('%r %r %r\n' % tuple(float(np.float32(x)) for x in v))
        for a, b, c in F:
            f.write(f'3 {a} {b} {c}\n')


def bias_window(linear, centre, width, height):
    """Adds a Gaussian bump to the output bias so that random networks predict plausible
    bins (the argmax still depends on the input)."""
    with torch.no_grad():
        idx = torch.arange(linear.bias.numel(), dtype=torch.float64)
        linear.bias += (height * torch.exp(-((idx - centre) / width) ** 2)).float()


def bias_window_2d(linear, row, col, width, height):
    with torch.no_grad():
        idx = torch.arange(4096)
        r, c = (idx // 64).double(), (idx % 64).double()
        linear.bias += (height * torch.exp(-((r - row) ** 2 + (c - col) ** 2) / width ** 2)).float()


def fixture_net(seed, n_decoders):
    """The fixture network of one seed (depends on nothing else)."""
    torch.manual_seed(seed)
    wd = Widths.fixture(n_decoders, n_rot=576)
    net = MRCNet(wd).eval()
    with torch.no_grad():
        for p in net.parameters():  # perturb norms away from identity
            if p.dim() == 1 and p.numel() > 1:
                p.add_(0.1 * torch.randn_like(p))
    bias_window(net.classifier.depth_clf.linear2, 300, 40, 3.0)
    bias_window_2d(net.classifier.trans_clf.linear2, 32, 32, 6, 3.0)
    return net


def fixture_torchscript(out, src):
    """TorchScript traces (split layout, objects and batch sizes of src/split/model.json) of
    the fixture network, rebuilt from the seed in src/expected.json; model.json only lists the
    traces (no ONNX files in out)."""
    with open(os.path.join(src, 'expected.json')) as f:
        seed = json.load(f)['seed']
    with open(os.path.join(src, 'split', 'model.json')) as f:
        meta = json.load(f)
    net = fixture_net(seed, len(ref.object_list(meta['dataset'])))
    objects = [o['obj_id'] for o in meta['objects']]
    export_all(net, meta['dataset'], objects, out, ['split'], meta['batch_sizes'], 11,
               extra=dict(fixture=True), torchscript=True, onnx=False)


def fixture(out):
    dataset = 'lmo'
    objects = [1, 5]
    obj_list = ref.object_list(dataset)
    data_root = os.path.join(out, 'datasets')
    ds = os.path.join(data_root, dataset)
    scene_dir = os.path.join(ds, 'test', '000002')
    os.makedirs(os.path.join(scene_dir, 'rgb'), exist_ok=True)
    os.makedirs(os.path.join(ds, 'models'), exist_ok=True)
    meshes = {1: make_mesh([40, 28, 18], 1), 5: make_mesh([30, 36, 24], 5)}
    for o, (V, F) in meshes.items():
        write_ply(os.path.join(ds, 'models', f'obj_{o:06d}.ply'), V, F)
    K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])
    with open(os.path.join(scene_dir, 'scene_camera.json'), 'w') as f:
        json.dump({'3': {'cam_K': K.reshape(-1).tolist(), 'depth_scale': 1.0}}, f)
    rs = np.random.RandomState(7)
    H, W = 480, 640
    yy, xx = np.mgrid[0:H, 0:W]
    rgb = np.stack([127 + 100 * np.sin(xx / 23.0 + c) * np.cos(yy / 17.0 - c) for c in range(3)],
                   -1)
    noise = rs.randint(-24, 25, size=(H // 4, W // 4, 3)).repeat(4, 0).repeat(4, 1)
    rgb = np.clip(np.round(rgb) + noise, 0, 255).astype(np.uint8)
    write_png(os.path.join(scene_dir, 'rgb', '000003.png'), rgb)
    bgr = rgb[..., ::-1].astype(np.float64)
    dets = [dict(scene_id=2, image_id=3, category_id=1, score=0.98,
                 bbox=[300.7, 200.2, 71.9, 52.4], segmentation={'counts': [], 'size': [H, W]},
                 time=0.05),
            dict(scene_id=2, image_id=3, category_id=5, score=0.75,
                 bbox=[560.3, 410.9, 90.5, 66.0], segmentation={'counts': [], 'size': [H, W]},
                 time=0.05)]
    with open(os.path.join(out, 'detections.json'), 'w') as f:
        json.dump(dets, f)

    # Network: reduced widths, random weights, plausible depth/xy bins.
    for seed in range(100):
        net = fixture_net(seed, len(obj_list))
        cases, logits_all, ok = [], [], True
        for di, det in enumerate(dets):
            V, F = meshes[det['category_id']]
            for tta in (True, False):
                res, logits, _ = ref.run_detection(net, obj_list.index(det['category_id']), bgr,
                                                   K, det, dataset, tta, mesh=(V, F))
                for c in res['crops']:
                    if min(c['rot_margin'], c['z_margin'], c['xy_margin']) < 2e-3:
                        ok = False
                maxes_r = sorted([c['rot_max'] for c in res['crops']])
                maxes_z = sorted([c['z_max'] for c in res['crops']])
                if tta and (maxes_r[-1] - maxes_r[-2] < 2e-3 or maxes_z[-1] - maxes_z[-2] < 2e-3):
                    ok = False
                if det['category_id'] == 1 and tta and any(
                        c['render_pixels'] < 200 for c in res['crops']):
                    ok = False
                res.update(det_index=di, tta=tta, logits_file=f'logits_d{di}_tta{int(tta)}.bin',
                           obj_id=det['category_id'])
                cases.append(res)
                logits_all.append((res['logits_file'], logits))
        if ok:
            break
        print(f'seed {seed}: near-tie or empty render, retrying', file=sys.stderr)
    print(f'fixture seed {seed}', file=sys.stderr)
    for name, lg in logits_all:
        lg.astype('<f4').tofile(os.path.join(out, name))
    # Size: the split layout for both objects and batch sizes, the monolithic one for object 1
    # and batch 4 (TTA) only.
    written = export_all(net, dataset, objects, out, ['monolithic', 'split'], [1, 4], 11,
                         extra=dict(fixture=True), layout_objects=dict(monolithic=[1]),
                         layout_batches=dict(monolithic=[4]))
    torch.save({'network': net.state_dict()}, os.path.join(out, 'fixture_checkpoint.pth'))
    # Strict reload round trip (the same path an official checkpoint takes).
    net2 = MRCNet(Widths.fixture(len(obj_list), n_rot=576))
    load_checkpoint(net2, os.path.join(out, 'fixture_checkpoint.pth'))
    os.remove(os.path.join(out, 'fixture_checkpoint.pth'))
    expected = dict(dataset=dataset, scene_id=2, im_id=3, K=K.reshape(-1).tolist(),
                    num_rotation_bins=576, seed=seed, cases=cases,
                    logits_layout='float32 [crop][rot K, z 1000, xy 4096]',
                    model_dirs={k: os.path.relpath(v, out) for k, v in written.items()})
    with open(os.path.join(out, 'expected.json'), 'w') as f:
        json.dump(expected, f, indent=1)
    # Grid check values for the C++ unit tests.
    grid = {str(n): ref.so3_grid(n)[[0, 1, 12 * n * n, 12 * n * n + 5, -1]].tolist()
            for n in (2, 3, 4)}
    with open(os.path.join(out, 'so3_grid_samples.json'), 'w') as f:
        json.dump(dict(bins_note='rows = bins 0, 1, Npix, Npix+5, K-1; (w, x, y, z)', **grid), f,
                  indent=1)


# ---------------------------------------------------------------- synth fixture
def synth_widths():
    """Smallest widths the structure allows with 4 GroupNorm groups (6 decoders, K = 576)."""
    return Widths(base=2, blocks=(1, 1, 1, 1), emb=4, down=4, reg=4, hidden=4, groups=4,
                  n_decoders=len(ref.object_list('synth')), n_rot=576)


def compact_onnx(path):
    """Renames every internal tensor to a short name and drops node names (the graph inputs
    and outputs keep theirs): the names of the exported graphs are most of their bytes."""
    import onnx
    m = onnx.load(path)
    g = m.graph
    keep = {v.name for v in g.input} | {v.name for v in g.output}
    names = {}

    def short(n):
        if not n or n in keep:
            return n
        if n not in names:
            names[n] = f'{len(names):x}'
        return names[n]
    for t in g.initializer:
        t.name = short(t.name)
    for node in g.node:
        node.name = ''
        for i, n in enumerate(node.input):
            node.input[i] = short(n)
        for i, n in enumerate(node.output):
            node.output[i] = short(n)
    for v in g.value_info:
        v.name = short(v.name)
    m.producer_name, m.producer_version = 'bopeval export_mrcnet.py', ''
    onnx.checker.check_model(m)
    onnx.save(m, path)


def fixture_synth(out):
    """Random-weight network for `bopeval synth` datasets (objects 1..6, decoder index
    obj_id - 1, tau_z range ref.DEPTH_RANGES['synth']). No reference values: it only has to
    run end to end (bopeval run --runner mrcnet ... --eval) with TTA on and off."""
    dataset = 'synth'
    obj_list = ref.object_list(dataset)
    torch.manual_seed(0)
    net = MRCNet(synth_widths()).eval()
    with torch.no_grad():
        for p in net.parameters():  # perturb norms away from identity
            if p.dim() == 1 and p.numel() > 1:
                p.add_(0.1 * torch.randn_like(p))
    # Bias bumps so that random weights classify a plausible depth (tau_z ~ 0.55, the middle
    # of the synth objects' 0.2-0.75) and a translation near the crop centre.
    near, far = ref.DEPTH_RANGES[dataset]
    z_bin = round((0.55 - near) / (far - near) * 1000)
    bias_window(net.classifier.depth_clf.linear2, z_bin, 40, 3.0)
    bias_window_2d(net.classifier.trans_clf.linear2, 32, 32, 6, 3.0)
    d = os.path.join(out, 'split')
    export_all(net, dataset, obj_list, d, ['split'], [1, 4], 11, extra=dict(fixture=True))
    for f in sorted(os.listdir(d)):
        if f.endswith('.onnx'):
            compact_onnx(os.path.join(d, f))


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--checkpoint')
    ap.add_argument('--dataset', choices=sorted(ref.DEPTH_RANGES))
    ap.add_argument('--out')
    ap.add_argument('--layout', default='split', choices=['split', 'monolithic', 'both'])
    ap.add_argument('--batch-sizes', default='1,4')
    ap.add_argument('--objects', default='', help='comma-separated obj_ids (default: all)')
    ap.add_argument('--num-rotation-bins', type=int, default=None,
                    help='K of an official checkpoint (default 4608); for a checkpoint of '
                         'train_mrcnet.py it must match the checkpoint when given')
    ap.add_argument('--input-size', type=int, default=None,
                    help='S of an official checkpoint (default 256); for a checkpoint of '
                         'train_mrcnet.py it must match the checkpoint when given')
    ap.add_argument('--quiet', action='store_true', help='do not print the model.json paths')
    ap.add_argument('--opset', type=int, default=11)
    ap.add_argument('--torchscript', action='store_true',
                    help='also write TorchScript traces of the split layout')
    ap.add_argument('--fixture', metavar='DIR')
    ap.add_argument('--fixture-torchscript', metavar='DIR')
    ap.add_argument('--fixture-from', metavar='DIR',
                    default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                         '../../tests/data/mrcnet_fixture'))
    ap.add_argument('--fixture-synth', metavar='DIR')
    ap.add_argument('--compact', action='store_true',
                    help='compact the ONNX tensor names (about half the bytes)')
    a = ap.parse_args()
    if a.fixture_torchscript:
        os.makedirs(a.fixture_torchscript, exist_ok=True)
        fixture_torchscript(a.fixture_torchscript, a.fixture_from)
        return
    if a.fixture_synth:
        os.makedirs(a.fixture_synth, exist_ok=True)
        fixture_synth(a.fixture_synth)
        return
    if a.fixture:
        os.makedirs(a.fixture, exist_ok=True)
        fixture(a.fixture)
        return
    if not (a.checkpoint and a.dataset and a.out):
        ap.error('--checkpoint, --dataset and --out are required (or --fixture DIR)')
    if a.num_rotation_bins is not None and a.num_rotation_bins not in (576, 1944, 4608):
        ap.error(f'--num-rotation-bins: K must be 576, 1944 or 4608, got {a.num_rotation_bins}')
    if a.input_size is not None and (a.input_size < 32 or a.input_size % 32):
        ap.error(f'--input-size: a positive multiple of 32, got {a.input_size}')
    if not os.path.isfile(a.checkpoint):
        ap.error(f'--checkpoint {a.checkpoint}: not found')
    ck = torch.load(a.checkpoint, map_location='cpu')  # once: meta, shape check and weights
    meta = checkpoint_meta(ck)
    extra, depth_range = None, None
    if meta:  # a bopeval-trained checkpoint: its own widths, objects, bins and input switches
        obj_list = list(meta['obj_ids'])
        wd = Widths(**{k: tuple(v) if k == 'blocks' else v for k, v in meta['widths'].items()})
        for opt, given, have in (('--num-rotation-bins', a.num_rotation_bins, wd.n_rot),
                                 ('--input-size', a.input_size, wd.input_size)):
            if given is not None and given != have:
                ap.error(f'{a.checkpoint}: the checkpoint is a network of {opt[2:]} {have}, '
                         f'{opt} says {given}')
        depth_range = list(meta['depth_range'])
        extra = dict(fov_mode=meta['fov_mode'], persp_correction=meta['persp_correction'],
                     training=meta.get('training', {}))
    else:
        obj_list = ref.object_list(a.dataset)
        wd = Widths.official(len(obj_list), a.num_rotation_bins or 4608)
        wd.input_size = a.input_size or 256
    objects = [int(v) for v in a.objects.split(',') if v] or obj_list
    for o in objects:
        if o not in obj_list:
            ap.error(f'object {o} is not an object of {a.dataset}: {obj_list}')
    net = MRCNet(wd).eval()
    sd = state_dict_of(ck)
    mismatch = checkpoint_mismatch(net, sd)
    if mismatch:
        ap.error(f'{a.checkpoint}: {mismatch} (K = {wd.n_rot}, input size {wd.input_size}, '
                 f'{len(obj_list)} objects; see --num-rotation-bins, --input-size)')
    net.load_state_dict(sd, strict=True)
    layouts = ['monolithic', 'split'] if a.layout == 'both' else [a.layout]
    bs = [int(v) for v in a.batch_sizes.split(',')]
    written = export_all(net, a.dataset, objects, a.out, layouts, bs, a.opset,
                         torchscript=a.torchscript, extra=extra, obj_list=obj_list,
                         depth_range=depth_range)
    if a.compact:
        for d in written.values():
            for f in sorted(os.listdir(d)):
                if f.endswith('.onnx'):
                    compact_onnx(os.path.join(d, f))
    if not a.quiet:
        for k, v in written.items():
            print(f'{k}: {v}/model.json')


if __name__ == '__main__':
    main()
