"""MRC-Net network definition for checkpoint loading and ONNX export.

Written from the bopeval MRC-Net specification (spec §3, §10), not copied from the official
code. Module and parameter names follow the official checkpoint's state_dict, so an official
`checkpoint['network']` loads with strict=True into `MRCNet(Widths.official(n_decoders, K))`.

Two forward flavours share the same parameters:
  * reference (onnx_safe=False): BatchNorm with batch statistics (F.batch_norm, training=True),
    ASPP image pooling with repeat, plain correlation -- the official computation;
  * export (onnx_safe=True): the spec §10 rewrites that OpenCV 4.6 dnn imports: batch-stat
    BatchNorm as InstanceNormalization on a (1, C, N*H, W) view, ASPP pooling as global mean +
    nearest Resize, correlation as ZeroPad2d + 121 shifted slices, CondConv frozen per object.
"""

import math
from dataclasses import dataclass

import torch
import torch.nn as nn
import torch.nn.functional as F

PATCH = 11  # correlation window (121 displacements)


@dataclass
class Widths:
    base: int = 64           # ResNet-34 stem/layer1 width (layers: base, 2, 4, 8 x base)
    blocks: tuple = (3, 4, 6, 3)
    emb: int = 64            # U-Net embedding channels (+1 mask logit)
    down: int = 128          # r8 / r16 channels (conv_down_x8, conv_down_x16)
    reg: int = 256           # stage-2 trunk channels (reg_conv_x16, reg_conv_add)
    hidden: int = 256        # TaskHead hidden size
    groups: int = 32         # GroupNorm groups
    n_decoders: int = 1
    n_rot: int = 4608
    n_depth: int = 1000
    n_xy: int = 4096
    input_size: int = 256    # crop side S (a multiple of 32; the heads see S/32 x S/32)

    @staticmethod
    def official(n_decoders, n_rot=4608):
        return Widths(n_decoders=n_decoders, n_rot=n_rot)

    @staticmethod
    def fixture(n_decoders, n_rot=576):
        return Widths(base=4, blocks=(1, 1, 1, 1), emb=8, down=8, reg=8, hidden=16,
                      groups=4, n_decoders=n_decoders, n_rot=n_rot)


class Flags:
    """Shared switches read by every module's forward.
    bn_group (training only): > 0 normalises each run of bn_group consecutive samples with
    their own batch statistics (a batch of B instances x 4 TTA crops then normalises exactly
    as inference with TTA does, one detection's 4 crops at a time)."""
    onnx_safe = False
    bn_group = 0


class BatchStatNorm(nn.Module):
    """BatchNorm2d(track_running_stats=False): always normalises with the batch statistics.
    Parameters: weight, bias (same names as nn.BatchNorm2d without running stats)."""

    def __init__(self, channels, eps=1e-5):
        super().__init__()
        self.weight = nn.Parameter(torch.ones(channels))
        self.bias = nn.Parameter(torch.zeros(channels))
        self.eps = eps

    def forward(self, x):
        g = Flags.bn_group
        if not Flags.onnx_safe and g > 0 and x.shape[0] > g:
            # Statistics over each run of g samples: instance norm of a (n / g, c, g h, w) view
            # (one fused op instead of mean, var and four element-wise passes).
            n, c, h, w = x.shape
            y = x.view(n // g, g, c, h, w).transpose(1, 2).reshape(n // g, c, g * h, w)
            y = F.instance_norm(y, weight=self.weight, bias=self.bias, eps=self.eps)
            return y.view(n // g, c, g, h, w).transpose(1, 2).reshape(n, c, h, w)
        if not Flags.onnx_safe:
            return F.batch_norm(x, None, None, self.weight, self.bias, True, 0.0, self.eps)
        n, c, h, w = x.shape
        if n == 1:
            return F.instance_norm(x, weight=self.weight, bias=self.bias, eps=self.eps)
        y = x.transpose(0, 1).reshape(1, c, n * h, w)
        y = F.instance_norm(y, weight=self.weight, bias=self.bias, eps=self.eps)
        return y.reshape(c, n, h, w).transpose(0, 1)


class ConvGnAct(nn.Module):
    """Conv (no bias) -> GroupNorm -> SiLU; attribute names conv, norm, relu."""

    def __init__(self, cin, cout, k, stride=1, padding=0, dilation=1, groups=32):
        super().__init__()
        self.conv = nn.Conv2d(cin, cout, k, stride=stride, padding=padding, dilation=dilation,
                              bias=False)
        self.norm = nn.GroupNorm(groups, cout)
        self.relu = nn.SiLU()

    def forward(self, x):
        return self.relu(self.norm(self.conv(x)))


class BasicBlock(nn.Module):
    """torchvision's ResNet BasicBlock layout (conv1, bn1, relu, conv2, bn2, downsample)."""

    def __init__(self, cin, cout, stride):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride=stride, padding=1, bias=False)
        self.bn1 = BatchStatNorm(cout)
        self.relu = nn.ReLU()
        self.conv2 = nn.Conv2d(cout, cout, 3, stride=1, padding=1, bias=False)
        self.bn2 = BatchStatNorm(cout)
        self.downsample = None
        if stride != 1 or cin != cout:
            self.downsample = nn.Sequential(nn.Conv2d(cin, cout, 1, stride=stride, bias=False),
                                            BatchStatNorm(cout))

    def forward(self, x):
        idt = x if self.downsample is None else self.downsample(x)
        y = self.relu(self.bn1(self.conv1(x)))
        y = self.bn2(self.conv2(y))
        return self.relu(y + idt)


def make_layer(cin, cout, blocks, stride):
    mods = [BasicBlock(cin, cout, stride)]
    mods += [BasicBlock(cout, cout, 1) for _ in range(blocks - 1)]
    return nn.Sequential(*mods)


class ASPP(nn.Module):
    """concat[x, global mean of x broadcast, 6 dilated ConvGnAct(x)] -> 8 C channels."""

    def __init__(self, n, rates=(2, 3, 4, 6, 8, 12), groups=32):
        super().__init__()
        self.convs = nn.ModuleList(
            [ConvGnAct(n, n, 3, padding=r, dilation=r, groups=groups) for r in rates])
        self.global_pool = nn.AdaptiveAvgPool2d((1, 1))

    def forward(self, x):
        h, w = x.shape[-2:]
        pooled = self.global_pool(x)
        if Flags.onnx_safe:
            pooled = F.interpolate(pooled, scale_factor=(float(h), float(w)), mode='nearest')
        else:
            pooled = pooled.repeat(1, 1, h, w)
        if Flags.bn_group > 0:  # training
            return torch.cat([x, pooled] + [self._dilated(c, x) for c in self.convs], dim=1)
        return torch.cat([x, pooled] + [c(x) for c in self.convs], dim=1)

    @staticmethod
    def _dilated(c, x):
        """c(x); a 3x3 tap at a dilation >= the map's size reads only zero padding, so there
        the conv is the centre tap alone (at 64 px: 4 of the 6 rates on the 4 x 4 map, a third
        of the ASPP arithmetic)."""
        r = c.conv.dilation[0]
        if r < x.shape[-2] or r < x.shape[-1]:
            return c(x)
        return c.relu(c.norm(F.conv2d(x, c.conv.weight[:, :, 1:2, 1:2])))


class CondConv(nn.Module):
    """Per-object conv: weights (n_obj, Cout, Cin, k, k), bias (n_obj, Cout, 1, 1)."""

    def __init__(self, cin, cout, k, n_obj, padding=None, act=True):
        super().__init__()
        self.weights = nn.Parameter(torch.empty(n_obj, cout, cin, k, k))
        self.bias = nn.Parameter(torch.empty(n_obj, cout, 1, 1))
        self.padding = k // 2 if padding is None else padding
        self.act = act
        fan_in = cin * k * k
        bound = 1.0 / math.sqrt(fan_in)
        nn.init.uniform_(self.weights, -bound, bound)
        nn.init.uniform_(self.bias, -bound, bound)

    def forward(self, x, obj):
        if Flags.onnx_safe:
            # Constant weights of one object (OpenCV needs constant conv weights).
            wt = self.weights[obj].detach().clone()
            b = self.bias[obj].detach().reshape(-1).clone()
        else:
            wt = self.weights[obj]
            b = self.bias[obj].reshape(-1)
        y = F.conv2d(x, wt, b, padding=self.padding)
        return F.silu(y) if self.act else y


class Backbone(nn.Module):
    """ResNet34_AsymUNet: 4-channel stem, ResNet layers 1-4 without max-pool, ASPP pool,
    per-object U-Net decoder."""

    def __init__(self, wd: Widths):
        super().__init__()
        b = wd.base
        # base_model: torchvision resnet34 children minus avgpool/fc (conv1, bn1 unused).
        l1 = make_layer(b, b, wd.blocks[0], 1)
        l2 = make_layer(b, 2 * b, wd.blocks[1], 2)
        l3 = make_layer(2 * b, 4 * b, wd.blocks[2], 2)
        l4 = make_layer(4 * b, 8 * b, wd.blocks[3], 2)
        self.base_model = nn.Sequential(
            nn.Conv2d(3, b, 7, stride=2, padding=3, bias=False), BatchStatNorm(b), nn.ReLU(),
            nn.MaxPool2d(3, 2, 1), l1, l2, l3, l4)
        self.layer0 = nn.Sequential(nn.Conv2d(4, b, 7, stride=2, padding=3, bias=False),
                                    BatchStatNorm(b), nn.SiLU())
        self.layer1 = nn.Sequential(l1)
        self.layer2 = nn.Sequential(l2)
        self.layer3 = nn.Sequential(l3)
        self.layer4 = nn.Sequential(l4)
        self.pool = nn.Sequential(ASPP(8 * b, groups=wd.groups),
                                  nn.Conv2d(64 * b, 8 * b, 1),
                                  nn.GroupNorm(wd.groups, 8 * b), nn.SiLU())
        n = wd.n_decoders
        self.decoder = nn.ModuleDict(dict(
            layer2_1x1=CondConv(2 * b, 2 * b, 1, n),
            layer3_1x1=CondConv(4 * b, 4 * b, 1, n),
            layer4_1x1=CondConv(8 * b, 8 * b, 1, n),
            conv_up3=CondConv(4 * b + 8 * b, 8 * b, 3, n, padding=1),
            conv_up2=CondConv(2 * b + 8 * b, 4 * b, 3, n, padding=1),
            conv_last=CondConv(4 * b, wd.emb + 1, 1, n, act=False)))

    def encode(self, x):
        x = self.layer0(x)
        x = self.layer1(x)
        l2 = self.layer2(x)
        l3 = self.layer3(l2)
        l4 = self.layer4(l3)
        return l2, l3, self.pool(l4)

    def decode(self, l2, l3, p4, obj):
        d = self.decoder
        x = d['layer4_1x1'](p4, obj)
        x = F.interpolate(x, scale_factor=2.0, mode='bilinear', align_corners=False)
        x = torch.cat([x, d['layer3_1x1'](l3, obj)], dim=1)
        x = d['conv_up3'](x, obj)
        x = F.interpolate(x, scale_factor=2.0, mode='bilinear', align_corners=False)
        x = torch.cat([x, d['layer2_1x1'](l2, obj)], dim=1)
        x = d['conv_up2'](x, obj)
        out = d['conv_last'](x, obj)
        return out[:, :-1], out[:, -1:]  # embedding, mask logit

    def forward(self, x, obj):
        return self.decode(*self.encode(x), obj)


class _CorrelationFn(torch.autograd.Function):
    """The 121 shifted channel sums of Correlation (training), with a hand-written backward
    that saves only the two inputs: F.unfold materialised N*C*121*H*W floats (270 MB at 128
    crops of 64 px) and autograd kept as many again, so the step went to memory traffic.
    Forward sums in the same order as the loop of the export path (same values)."""

    @staticmethod
    def forward(ctx, a, b):
        ctx.save_for_backward(a, b)
        n, c, h, w = a.shape
        out = a.new_empty(n, PATCH * PATCH, h, w)
        prod = torch.empty_like(a)
        for dy in range(PATCH):
            for dx in range(PATCH):
                torch.mul(a, b[:, :, dy:dy + h, dx:dx + w], out=prod)
                torch.sum(prod, 1, out=out[:, dy * PATCH + dx])
        return out

    @staticmethod
    def backward(ctx, g):
        a, b = ctx.saved_tensors
        h, w = a.shape[-2:]
        ga, gb = torch.zeros_like(a), torch.zeros_like(b)
        g = g.contiguous()
        for dy in range(PATCH):
            for dx in range(PATCH):
                gd = g[:, dy * PATCH + dx:dy * PATCH + dx + 1]
                ga.addcmul_(gd, b[:, :, dy:dy + h, dx:dx + w])
                gb[:, :, dy:dy + h, dx:dx + w].addcmul_(gd, a)
        return ga, gb


class Correlation(nn.Module):
    def __init__(self, cin, dim):
        super().__init__()
        self.proj_in = nn.Conv2d(cin, dim, 1)
        self.feature_dim = dim
        self.pad = nn.ZeroPad2d(PATCH // 2)

    def forward(self, synt, real):
        a = self.proj_in(synt)
        b = self.pad(self.proj_in(real))
        h, w = a.shape[-2:]
        if Flags.bn_group > 0:  # training: the same sums, a backward without big buffers
            return _CorrelationFn.apply(a.contiguous(), b.contiguous()) / math.sqrt(
                self.feature_dim)
        outs = []
        for dy in range(PATCH):
            for dx in range(PATCH):
                win = b[:, :, dy:dy + h, dx:dx + w]
                outs.append((a * win).sum(dim=1, keepdim=True))
        return torch.cat(outs, dim=1) / math.sqrt(self.feature_dim)


class PoseDecoder(nn.Module):
    def __init__(self, wd: Widths):
        super().__init__()
        e1, d, g, gr = wd.emb + 1, wd.down, wd.reg, wd.groups
        p = PATCH * PATCH
        self.conv_down_x8 = ConvGnAct(e1, d, 3, stride=2, padding=1, groups=gr)
        self.conv_down_x16 = ConvGnAct(d, d, 3, stride=2, padding=1, groups=gr)
        self.clf_pool = ASPP(d, groups=gr)
        self.corr_x4 = Correlation(e1, wd.emb)
        self.reg_conv_x8 = ConvGnAct(e1 + p, d, 3, stride=2, padding=1, groups=gr)
        self.corr_x8 = Correlation(d, d)
        self.reg_conv_x16 = ConvGnAct(d + p + d, g, 3, stride=2, padding=1, groups=gr)
        self.corr_x16 = Correlation(d, d)
        self.reg_conv_add = ConvGnAct(d + p + g, g, 3, stride=1, padding=1, groups=gr)
        self.reg_pool = ASPP(g, groups=gr)

    def real(self, r4):
        r8 = self.conv_down_x8(r4)
        r16 = self.conv_down_x16(r8)
        return r8, r16, self.clf_pool(r16)

    def synt(self, r4, r8, r16, s4):
        c4 = self.corr_x4(s4, r4)
        g8 = self.reg_conv_x8(torch.cat([r4, c4], 1))
        s8 = self.conv_down_x8(s4)
        c8 = self.corr_x8(s8, r8)
        g16 = self.reg_conv_x16(torch.cat([r8, c8, g8], 1))
        s16 = self.conv_down_x16(s8)
        c16 = self.corr_x16(s16, r16)
        g = self.reg_conv_add(torch.cat([r16, c16, g16], 1))
        return self.reg_pool(g)


class TaskHead(nn.Module):
    def __init__(self, c, n_out, hidden, groups, input_size=256):
        super().__init__()
        self.conv_in = ConvGnAct(c, c // 8, 3, stride=2, padding=1, groups=groups)
        self.flat = nn.Flatten(1)
        side = input_size // 32  # 16 x 16 pooled features -> 8 x 8 after the stride-2 conv
        self.linear1 = nn.Linear((c // 8) * side * side + 3, hidden)
        self.relu = nn.SiLU()
        self.linear2 = nn.Linear(hidden, n_out)

    def forward(self, x, aux):
        x = self.flat(self.conv_in(x))
        return self.linear2(self.relu(self.linear1(torch.cat([x, aux], 1))))


class ClassificationHead(nn.Module):
    def __init__(self, wd: Widths):
        super().__init__()
        c = 8 * wd.down
        s = wd.input_size
        self.pose_clf = TaskHead(c, wd.n_rot, wd.hidden, wd.groups, s)
        self.depth_clf = TaskHead(c, wd.n_depth, wd.hidden, wd.groups, s)
        self.trans_clf = TaskHead(c, wd.n_xy, wd.hidden, wd.groups, s)


class RegressionHead(nn.Module):
    def __init__(self, wd: Widths):
        super().__init__()
        c = 8 * wd.reg
        s = wd.input_size
        self.pose_reg = TaskHead(c, 6, wd.hidden, wd.groups, s)
        self.depth_reg = TaskHead(c, 1, wd.hidden, wd.groups, s)
        self.trans_reg = TaskHead(c, 2, wd.hidden, wd.groups, s)
        nn.init.xavier_uniform_(self.depth_reg.linear2.weight, gain=1.0 / wd.n_depth)
        nn.init.zeros_(self.depth_reg.linear2.bias)
        nn.init.xavier_uniform_(self.trans_reg.linear2.weight, gain=1.0 / 64)
        nn.init.zeros_(self.trans_reg.linear2.bias)


class MRCNet(nn.Module):
    """Parameter container with the official top-level names (backbone, decoder, classifier,
    regressor); the renderer has no parameters."""

    def __init__(self, wd: Widths):
        super().__init__()
        self.widths = wd
        self.backbone = Backbone(wd)
        self.decoder = PoseDecoder(wd)
        self.classifier = ClassificationHead(wd)
        self.regressor = RegressionHead(wd)

    # ---- stage pieces (used by the export wrappers and the reference pipeline) ----
    def stage1_heads(self, r4, fov):
        r8, r16, pooled = self.decoder.real(r4)
        c = self.classifier
        return (c.pose_clf(pooled, fov), c.depth_clf(pooled, fov), c.trans_clf(pooled, fov),
                r8, r16)

    def features_x4(self, img4, obj):
        emb, mask = self.backbone(img4, obj)
        return torch.cat([emb, torch.sigmoid(mask)], 1), mask

    def stage1(self, img4, fov, obj):
        r4, mask = self.features_x4(img4, obj)
        rot, z, xy, r8, r16 = self.stage1_heads(r4, fov)
        return rot, z, xy, mask, r4, r8, r16

    def stage2_trunk(self, r4, r8, r16, s4, fov2):
        pooled = self.decoder.synt(r4, r8, r16, s4)
        r = self.regressor
        return r.pose_reg(pooled, fov2), r.depth_reg(pooled, fov2), r.trans_reg(pooled, fov2)

    def stage2(self, r4, r8, r16, render4, fov2, obj):
        s4, _ = self.features_x4(render4, obj)
        return self.stage2_trunk(r4, r8, r16, s4, fov2)


# ---- export wrappers: fixed object, ONNX-friendly forward ----
class Stage1(nn.Module):
    """img4, fov -> rot_logits, z_logits, xy_logits, mask_logits, feat_x4, feat_x8, feat_x16"""

    def __init__(self, net, obj):
        super().__init__()
        self.net, self.obj = net, obj

    def forward(self, img4, fov):
        return self.net.stage1(img4, fov, self.obj)


class Stage2(nn.Module):
    """feat_x4, feat_x8, feat_x16, render4, fov2 -> rot6d_res, z_res, xy_res"""

    def __init__(self, net, obj):
        super().__init__()
        self.net, self.obj = net, obj

    def forward(self, feat_x4, feat_x8, feat_x16, render4, fov2):
        return self.net.stage2(feat_x4, feat_x8, feat_x16, render4, fov2, self.obj)


class Encoder(nn.Module):
    """img4 -> enc_x4 (layer2), enc_x8 (layer3), enc_x16 (pool(layer4)); the only part with
    BatchNorm, so the only part whose output depends on the batch."""

    def __init__(self, net):
        super().__init__()
        self.net = net

    def forward(self, img4):
        return self.net.backbone.encode(img4)


class Decoder(nn.Module):
    """enc_x4, enc_x8, enc_x16 -> feat_x4 (concat[emb, sigmoid(mask)]), mask_logits"""

    def __init__(self, net, obj):
        super().__init__()
        self.net, self.obj = net, obj

    def forward(self, l2, l3, p4):
        emb, mask = self.net.backbone.decode(l2, l3, p4, self.obj)
        return torch.cat([emb, torch.sigmoid(mask)], 1), mask


class Heads1(nn.Module):
    """feat_x4, fov -> rot_logits, z_logits, xy_logits, feat_x8, feat_x16"""

    def __init__(self, net):
        super().__init__()
        self.net = net

    def forward(self, r4, fov):
        return self.net.stage1_heads(r4, fov)


class Trunk2(nn.Module):
    """feat_x4, feat_x8, feat_x16, synt_x4, fov2 -> rot6d_res, z_res, xy_res"""

    def __init__(self, net):
        super().__init__()
        self.net = net

    def forward(self, r4, r8, r16, s4, fov2):
        return self.net.stage2_trunk(r4, r8, r16, s4, fov2)
