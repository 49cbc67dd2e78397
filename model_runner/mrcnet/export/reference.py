"""Reference MRC-Net inference in Python (numpy + the PyTorch network), written from the
bopeval MRC-Net specification (§2-§7). Used by export_mrcnet.py --fixture to produce the
outputs that the C++ runner is tested against. The renderer is a numpy ray caster with the
PyTorch3D HardPhongShader constants of the official SyntheticRenderer (PyTorch3D itself is not
packaged in Debian)."""

import math

import numpy as np
import torch

from mrcnet_net import Flags

CROP = 256
# synth (`bopeval synth`, not an official MRC-Net dataset): tau_z = t_z / fx_roi
# = t_z * 1.5 max(bw, bh) / (256 fx) ~ 1.5 * (projected object extent in mm) / 256, so it hardly
# depends on the camera distance (400-1300 mm); the synth objects (diameters 94-124 mm, ids 7+
# scaled up to 1.25x per 6 ids) give 0.2-0.75 on the default dataset (GT boxes; smaller for
# truncated / occluded boxes); [0.05, 1.25] covers that with margin (1.2e-3 per bin, about 1 mm).
DEPTH_RANGES = {'tless': (0.05, 1.70), 'itodd': (0.01, 1.85), 'ycbv': (0.03, 2.00),
                'lmo': (0.01, 2.15), 'synth': (0.05, 1.25)}
LMO_OBJECTS = [1, 5, 6, 8, 9, 10, 11, 12]


def object_list(dataset):
    # synth: the default `bopeval synth` objects 1..6, decoder index obj_id - 1.
    return {'tless': list(range(1, 31)), 'itodd': list(range(1, 29)),
            'ycbv': list(range(1, 22)), 'lmo': LMO_OBJECTS, 'synth': list(range(1, 7))}[dataset]


# ---------------------------------------------------------------- SO(3) grid (spec §4)
def so3_grid(n_side):
    cap, belt = [], []
    for i in range(1, n_side):
        z = 1 - i * i / (3 * n_side * n_side)
        cap += [(math.acos(z), math.pi / (2 * i) * (j - 0.5)) for j in range(1, 4 * i + 1)]
    for i in range(n_side, 2 * n_side):
        z = 4 / 3 - 2 * i / (3 * n_side)
        s = (i - n_side + 1) % 2
        belt += [(math.acos(z), math.pi / (2 * n_side) * (j - s / 2))
                 for j in range(1, 4 * n_side + 1)]
    s0 = (n_side + 1) % 2
    eq = [(math.pi / 2, math.pi / (2 * n_side) * (j - s0 / 2)) for j in range(1, 4 * n_side + 1)]
    pts = cap + [(math.pi - t, p) for t, p in cap] + belt + [(math.pi - t, p) for t, p in belt] + eq
    n1 = int(math.floor(math.sqrt(math.pi * 12 * n_side * n_side)))
    quats = []
    for m in range(n1):
        psi = m * 2 * math.pi / n1
        for th, ph in pts:
            q = np.array([math.cos(th / 2) * math.cos(psi / 2),
                          math.sin(th / 2) * math.sin(ph - psi / 2),
                          math.sin(th / 2) * math.cos(ph - psi / 2),
                          math.cos(th / 2) * math.sin(psi / 2)])
            quats.append(q / np.linalg.norm(q))
    return np.array(quats)


def nside_for_bins(k):
    for n in range(1, 65):
        if 12 * n * n * int(math.floor(math.sqrt(math.pi * 12 * n * n))) == k:
            return n
    raise ValueError(f'no grid with {k} bins')


def quat_to_rot(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


# ---------------------------------------------------------------- crop (spec §2)
def crop_box(bbox, W, H):
    x, y, w, h = bbox
    x1, y1, x2, y2 = int(x), int(y), int(x + w), int(y + h)
    c = np.array([min((x1 + x2) / 2, W), min((y1 + y2) / 2, H)])
    bw = int(max(0, min(x2 - x1, W)))
    bh = int(max(0, min(y2 - y1, H)))
    s = 1.5 * max(bw, bh)
    wr, hr = (x2 - x1) / s, (y2 - y1) / s
    return c, s, [0.5 - wr / 2, 0.5 - hr / 2, 0.5 + wr / 2, 0.5 + hr / 2]


def rz(k):
    th = np.float32(k) * np.float32(np.pi / 2)
    c, s = np.cos(th), np.sin(th)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=np.float32).astype(np.float64)


def crop_geometry(c, s, K, k):
    Rz = rz(k)
    T_rot = K @ Rz @ np.linalg.inv(K)
    cr = T_rot @ np.array([c[0], c[1], 1.0])
    cr = cr[:2] / cr[2]
    r = CROP / s
    T = np.array([[r, 0, -r * (cr[0] - s / 2)], [0, r, -r * (cr[1] - s / 2)], [0, 0, 1]])
    return Rz, T_rot, cr, (T @ T_rot), T @ K


def warp(img, M):
    """img HxWxC float; M 3x3 image->crop; bilinear, zero outside (per neighbour)."""
    H, W, C = img.shape
    Minv = np.linalg.inv(M)
    rows, cols = np.mgrid[0:CROP, 0:CROP]
    sx = Minv[0, 0] * cols + Minv[0, 1] * rows + Minv[0, 2]
    sy = Minv[1, 0] * cols + Minv[1, 1] * rows + Minv[1, 2]
    x0, y0 = np.floor(sx), np.floor(sy)
    ax, ay = sx - x0, sy - y0
    out = np.zeros((C, CROP, CROP))
    for dx, dy, wt in [(0, 0, (1 - ax) * (1 - ay)), (1, 0, ax * (1 - ay)),
                       (0, 1, (1 - ax) * ay), (1, 1, ax * ay)]:
        xi, yi = (x0 + dx).astype(int), (y0 + dy).astype(int)
        ok = (xi >= 0) & (yi >= 0) & (xi < W) & (yi < H)
        v = img[np.clip(yi, 0, H - 1), np.clip(xi, 0, W - 1)]  # CROP x CROP x C
        out += np.transpose(v * (wt * ok)[..., None], (2, 0, 1))
    return out


def box_map_rect(b, delta=0.125):
    if all(v < 0 for v in b):
        return None
    w, h = b[2] - b[0], b[3] - b[1]
    x0, x1 = b[0] - delta * w, b[2] + delta * w
    y0, y1 = b[1] - delta * h, b[3] + delta * h
    return (max(round(x0 * CROP), 0), max(round(y0 * CROP), 0),
            min(round(x1 * CROP), CROP), min(round(y1 * CROP), CROP))


def rotate_box_loc(b, Rz):
    Tc = np.array([[1, 0, -0.5], [0, 1, -0.5], [0, 0, 1.0]])
    T = np.linalg.inv(Tc) @ Rz @ Tc
    pts = np.array([[b[0], b[1], 1], [b[0], b[3], 1], [b[2], b[1], 1], [b[2], b[3], 1]]) @ T.T
    return [pts[:, 0].min(), pts[:, 1].min(), pts[:, 0].max(), pts[:, 1].max()]


def rasterize(rect):
    m = np.zeros((CROP, CROP))
    if rect is not None:
        x0, y0, x1, y1 = rect
        m[y0:y1, x0:x1] = 1.0
    return m


# ---------------------------------------------------------------- SITE (spec §5)
def decode_site(tau, K_roi):
    tz = tau[2] * K_roi[0, 0]
    tx = tz / K_roi[0, 0] * (CROP * tau[0] + CROP / 2 - K_roi[0, 2])
    ty = tz / K_roi[1, 1] * (CROP * tau[1] + CROP / 2 - K_roi[1, 2])
    return np.array([tx, ty, tz])


def xy_cell(i):
    row, col = divmod(i, 64)
    return (col + 0.5) / 64 - 0.5, (row + 0.5) / 64 - 0.5


def depth_centre(i, rng, n=1000):
    return rng[0] + (i + 0.5) * (rng[1] - rng[0]) / n


def rot6d(v):
    a, b = np.array(v[:3]), np.array(v[3:6])
    x = a / np.linalg.norm(a)
    z = np.cross(x, b)
    z = z / np.linalg.norm(z)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=1)


# ---------------------------------------------------------------- render (spec §7)
def vertex_normals(V, F):
    n = np.zeros_like(V)
    fn = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    for k in range(3):
        np.add.at(n, F[:, k], fn)
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-6)


def render(V, F, R, t, K):
    """Ray cast through (col + 0.5, row + 0.5); Moller-Trumbore, nearest hit, both sides."""
    rows, cols = np.mgrid[0:CROP, 0:CROP]
    d = np.stack([(cols + 0.5 - K[0, 2]) / K[0, 0], (rows + 0.5 - K[1, 2]) / K[1, 1],
                  np.ones_like(cols, dtype=float)], -1).reshape(-1, 3)
    Vc = V @ R.T + t  # camera frame
    a, b, c = Vc[F[:, 0]], Vc[F[:, 1]], Vc[F[:, 2]]
    e1, e2 = b - a, c - a
    best = np.full(len(d), np.inf)
    face = np.full(len(d), -1)
    bu = np.zeros(len(d))
    bv = np.zeros(len(d))
    for f in range(len(F)):
        p = np.cross(d, e2[f])
        det = p @ e1[f]
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = -a[f]  # origin - a
        u = (p @ s) * inv
        q = np.cross(s, e1[f])
        v = (d @ q) * inv
        tt = (q @ e2[f]) * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (tt > 0) & (tt < best)
        best[hit] = tt[hit]
        face[hit] = f
        bu[hit] = u[hit]
        bv[hit] = v[hit]
    vn = vertex_normals(V, F)
    grey = np.zeros(len(d))
    mask = face >= 0
    L = -t / np.linalg.norm(t)
    idx = np.nonzero(mask)[0]
    for i in idx:
        f = face[i]
        n = (1 - bu[i] - bv[i]) * vn[F[f, 0]] + bu[i] * vn[F[f, 1]] + bv[i] * vn[F[f, 2]]
        n = R @ n
        n = n / max(np.linalg.norm(n), 1e-6)
        pc = best[i] * d[i]
        vv = -pc / np.linalg.norm(pc)
        nl = n @ L
        g = 0.48 + 0.18 * max(0.0, nl)
        if nl > 0:
            rho = 2 * nl * n - L
            g += 0.06 * max(0.0, vv @ rho) ** 10
        grey[i] = g
    return grey.reshape(CROP, CROP), mask.reshape(CROP, CROP)


def silhouette_rect(mask):
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return None
    return box_map_rect([xs.min() / CROP, ys.min() / CROP, xs.max() / CROP, ys.max() / CROP])


# ---------------------------------------------------------------- pipeline (spec §6)
def run_detection(net, obj_index, image_bgr, K, det, dataset, tta, fov_mode='official',
                  mesh=None):
    """Returns a dict with per-crop traces and the final pose. image_bgr: HxWx3 float (0..255)."""
    Flags.onnx_safe = False
    H, W = image_bgr.shape[:2]
    c, s, box_loc = crop_box(det['bbox'], W, H)
    ks = [0, 1, 2, 3] if tta else [0]
    grid = so3_grid(nside_for_bins(net.widths.n_rot))
    rng = DEPTH_RANGES[dataset]
    crops, fovs, geos = [], [], []
    for k in ks:
        Rz, T_rot, cr, M, K_roi = crop_geometry(c, s, K, k)
        img = warp(image_bgr, M) / 255.0
        rect = box_map_rect(rotate_box_loc(box_loc, Rz))
        crops.append(np.concatenate([img, rasterize(rect)[None]], 0))
        ref = c if fov_mode == 'official' else K[:2, 2]
        fovs.append([(cr[0] - ref[0]) / K[0, 0], (cr[1] - ref[1]) / K[1, 1], s / K[0, 0]])
        geos.append(dict(k=k, Rz=Rz, K_roi=K_roi, rect=rect))
    img4 = torch.tensor(np.stack(crops), dtype=torch.float32)
    fov = torch.tensor(fovs, dtype=torch.float32)
    with torch.no_grad():
        rot, z, xy, mask, r4, r8, r16 = net.stage1(img4, fov, obj_index)
    traces, renders, fov2s = [], [], []
    V, F = mesh
    for n, g in enumerate(geos):
        kr = int(torch.argmax(rot[n]))
        kz = int(torch.argmax(z[n]))
        kxy = int(torch.argmax(xy[n]))
        R0 = quat_to_rot(grid[kr])
        tau0 = np.array([*xy_cell(kxy), depth_centre(kz, rng)])
        t0 = decode_site(tau0, g['K_roi'])
        grey, m = render(V, F, R0, t0, g['K_roi'])
        srect = silhouette_rect(m)
        renders.append(np.stack([grey, grey, grey, rasterize(srect)]))
        fov2s.append([t0[0] / t0[2], t0[1] / t0[2], s / K[0, 0]])
        tr = dict(k=g['k'], fov=fovs[n], K_roi=g['K_roi'].reshape(-1).tolist(),
                  box_rect=list(g['rect']) if g['rect'] else [0, 0, 0, 0],
                  img_sums=[float(v) for v in crops[n].reshape(4, -1).sum(1)],
                  img_samples=[float(crops[n][ch, yy, xx]) for ch in range(4)
                               for yy, xx in [(0, 0), (37, 91), (128, 128), (200, 17),
                                              (255, 255), (64, 190)]],
                  rot_argmax=kr, z_argmax=kz, xy_argmax=kxy,
                  rot_margin=float(torch.topk(rot[n], 2).values.diff().abs()),
                  z_margin=float(torch.topk(z[n], 2).values.diff().abs()),
                  xy_margin=float(torch.topk(xy[n], 2).values.diff().abs()),
                  rot_max=float(rot[n].max()), z_max=float(z[n].max()),
                  R0=R0.reshape(-1).tolist(), t0=t0.tolist(), tau0=tau0.tolist(),
                  render_sum=float(grey.sum()), render_pixels=int(m.sum()),
                  render_rect=list(srect) if srect else [0, 0, 0, 0], fov2=fov2s[-1])
        traces.append(tr)
    render4 = torch.tensor(np.stack(renders), dtype=torch.float32)
    fov2 = torch.tensor(fov2s, dtype=torch.float32)
    with torch.no_grad():
        r6, dz, dxy = net.stage2(r4, r8, r16, render4, fov2, obj_index)
    Rs, ts = [], []
    for n, tr in enumerate(traces):
        res = r6[n].double().numpy()
        dR = rot6d(res)
        R = dR @ np.array(tr['R0']).reshape(3, 3)
        tau = np.array(tr['tau0']) + np.array([float(dxy[n, 0]), float(dxy[n, 1]), float(dz[n, 0])])
        t = decode_site(tau, np.array(tr['K_roi']).reshape(3, 3))
        Rz = geos[n]['Rz']
        R, t = Rz.T @ R, Rz.T @ t
        tr.update(rot6d=res.tolist(), z_res=float(dz[n, 0]), xy_res=dxy[n].double().tolist(),
                  R=R.reshape(-1).tolist(), t=t.tolist())
        Rs.append(R)
        ts.append(t)
    k_rot = int(np.argmax([tr['rot_max'] for tr in traces]))
    k_trans = int(np.argmax([tr['z_max'] for tr in traces]))
    logits = torch.cat([rot, z, xy], 1).numpy().astype(np.float32)
    return dict(crops=traces, k_rot=k_rot, k_trans=k_trans, R=Rs[k_rot].reshape(-1).tolist(),
                t=ts[k_trans].tolist()), logits, dict(img4=img4, fov=fov, render4=render4,
                                                      fov2=fov2, r4=r4, r8=r8, r16=r16)
