#!/usr/bin/python3
"""Writes sums.txt: numpy's np.sum / np.mean of deterministic float64 arrays, for
tests/core/numeric_test.cc (which regenerates the same arrays and needs no numpy).

Run with Debian's numpy (1.24.2 made the committed file): /usr/bin/python3 generate.py > sums.txt

Values: splitmix64(seed) -> u = (z >> 11) * 2**-53 in [0, 1), times SCALES[z & 7] (mixed
magnitudes and signs, so the summation order shows in the last bits).
Kinds, each of n source values:
  contiguous  gen(1, n)
  strided     gen(2, 2n)[::2]          (a non-contiguous view, n values)
  masked      x = gen(3, n); x[x > 0]  (boolean mask, as pycocotools' s[s > -1])
Columns: kind n_source n_summed np.sum.hex() np.mean.hex() old
where old = 1 when the whole-array pairwise split (bopeval before NumpySum, which is numpy's
pairwise_sum kernel without the 8192-value blocks) gives another sum than numpy.
"""
import numpy as np

M = (1 << 64) - 1
SCALES = [1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 1e3, -1.0]


def gen(seed, n):
    s, out = seed, []
    for _ in range(n):
        s = (s + 0x9E3779B97F4A7C15) & M
        z = s
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M
        z ^= z >> 31
        out.append((z >> 11) * 2.0**-53 * SCALES[z & 7])
    return np.array(out, dtype=np.float64)


def whole_pairwise(a):
    n = len(a)
    if n < 8:
        r = 0.0
        for x in a:
            r += x
        return r
    if n <= 128:
        r = list(a[:8])
        i = 8
        while i < n - n % 8:
            for j in range(8):
                r[j] += a[i + j]
            i += 8
        res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
        for x in a[i:]:
            res += x
        return res
    n2 = n // 2
    n2 -= n2 % 8
    return whole_pairwise(a[:n2]) + whole_pairwise(a[n2:])


LENGTHS = [1, 2, 7, 8, 9, 15, 16, 17, 127, 128, 129, 130, 1000, 4096, 8191, 8192, 8193,
           8194, 8200, 9000, 13130, 16383, 16384, 16385, 16392, 24576, 24577, 32769, 50000,
           65536, 99999, 100000]

print(f"# numpy {np.__version__}, bufsize {np.getbufsize()}; made by generate.py")
for n in LENGTHS:
    x = gen(2, 2 * n)
    kinds = [("contiguous", gen(1, n)), ("strided", x[::2])]
    y = gen(3, n)
    kinds.append(("masked", y[y > 0]))
    for kind, a in kinds:
        assert (kind == "strided") != a.flags.c_contiguous or len(a) == 1
        s, m = np.sum(a), np.mean(a) if len(a) else float("nan")
        old = int(whole_pairwise(a.tolist()) != s)
        print(kind, n, len(a), float(s).hex(), float(m).hex(), old)
