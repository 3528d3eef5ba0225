"""Regular particle lattices (cubic, hexagonal close-packed): positions in m."""
import math

import numpy as np


def lattice(kind, dim, dx, lo, hi, symmetric_y=False):
    """Points of a cubic or hexagonal lattice (volume dx^dim per point) inside [lo, hi] per axis;
    the last axis starts dx/2 below hi[-1] (the top layer).  symmetric_y (cubic, 3-D): the y layers
    sit at y = (k + 1/2) dx, mirror symmetric about y = 0 with none on it (a half domain mirrored in
    y = 0 is then exactly the half y > 0 of the whole body's lattice)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    pts = _lattice(kind, dim, dx, lo, hi, symmetric_y)
    return pts[np.all((pts >= lo) & (pts <= hi), axis=1)]


def _lattice(kind, dim, dx, lo, hi, symmetric_y=False):
    if kind == "cubic":
        axes = [np.arange(lo[k] + 0.5 * dx, hi[k], dx) for k in range(dim - 1)]
        if symmetric_y and dim == 3:
            j = np.arange(math.ceil(lo[1] / dx - 0.5), math.floor(hi[1] / dx - 0.5) + 1)
            axes[1] = (j + 0.5) * dx
        axes.append(hi[-1] - 0.5 * dx - dx * np.arange(int((hi[-1] - lo[-1]) / dx) + 1))
        g = np.meshgrid(*axes, indexing="ij")
        return np.stack([a.ravel() for a in g], axis=1)
    if dim == 2:
        a = dx * math.sqrt(2.0 / math.sqrt(3.0))  # a^2 sqrt(3)/2 = dx^2
        dz = a * math.sqrt(3.0) / 2.0
        nz = int((hi[1] - lo[1]) / dz) + 1
        pts = []
        for k in range(nz):
            z = hi[1] - 0.5 * dx - k * dz
            xs = np.arange(lo[0] + 0.5 * a * (1 + (k % 2)), hi[0], a)
            pts.append(np.stack([xs, np.full(xs.size, z)], axis=1))
        return np.concatenate(pts)
    a = dx * 2.0 ** (1.0 / 6.0)  # a^3/sqrt(2) = dx^3
    dy = a * math.sqrt(3.0) / 2.0
    dz = a * math.sqrt(6.0) / 3.0
    ny = int((hi[1] - lo[1]) / dy) + 2
    nz = int((hi[2] - lo[2]) / dz) + 1
    pts = []
    for k in range(nz):
        z = hi[2] - 0.5 * dx - k * dz
        for j in range(ny):
            y = lo[1] + j * dy + (k % 2) * dy / 3.0
            xs = np.arange(lo[0] + 0.5 * a * ((j + k) % 2), hi[0], a)
            pts.append(np.stack([xs, np.full(xs.size, y), np.full(xs.size, z)], axis=1))
    return np.concatenate(pts)
