#!/usr/bin/env python3
"""Writes the circle-to-heart example of the seed slides (see README.md here).

circle.obj        the reference F: a circle of radius R0 drawn as a thin band (two rings of N
                  vertices at z = +-H), so that its vertex normals are the curve's normals
heart.ply         the target T: 32 points on a heart curve, numbered 0..31 from the top dip
                  clockwise, with their in-plane normals (x y z nx ny nz)
base_circle.txt   3 base points on F: an equilateral triangle inside the circle
base_heart.txt    the same 3 points on T (the triangle sits inside both figures)
Deterministic: no randomness.
"""
import math

N, R0, H, CY = 96, 0.62, 0.02, 0.30  # band resolution, circle radius, half height, centre y


def heart(t):
    # The classic heart curve, scaled to a width of 2 (x in [-1, 1]).
    x = 16 * math.sin(t) ** 3
    y = 13 * math.cos(t) - 5 * math.cos(2 * t) - 2 * math.cos(3 * t) - math.cos(4 * t)
    return x / 16.0, y / 16.0


def heart_normal(t, eps=1e-5):
    (x0, y0), (x1, y1) = heart(t - eps), heart(t + eps)
    dx, dy = x1 - x0, y1 - y0
    n = math.hypot(dx, dy)
    return -dy / n, dx / n  # outward: t runs clockwise


with open("circle.obj", "w") as f:
    f.write("# the reference F: a circle of radius %.2f as a thin band (see README.md)\n" % R0)
    for z in (-H, H):
        for i in range(N):
            a = 2 * math.pi * i / N
            f.write("v %.6f %.6f %.6f\n" % (R0 * math.sin(a), CY + R0 * math.cos(a), z))
    for i in range(N):
        j = (i + 1) % N
        # lower ring 1..N, upper ring N+1..2N; counter-clockwise seen from outside
        f.write("f %d %d %d\n" % (i + 1, N + i + 1, j + 1))
        f.write("f %d %d %d\n" % (j + 1, N + i + 1, N + j + 1))

with open("heart.ply", "w") as f:
    f.write("ply\nformat ascii 1.0\ncomment the target T: 32 heart points, 0 at the top dip\n")
    f.write("element vertex 32\nproperty float x\nproperty float y\nproperty float z\n")
    f.write("property float nx\nproperty float ny\nproperty float nz\nend_header\n")
    for j in range(32):
        t = 2 * math.pi * j / 32
        (x, y), (nx, ny) = heart(t), heart_normal(t)
        f.write("%.6f %.6f 0 %.6f %.6f 0\n" % (x, y, nx, ny))

tri = [(0.0, CY + 0.25), (-0.2165, CY - 0.125), (0.2165, CY - 0.125)]  # side 0.433
for name in ("base_circle.txt", "base_heart.txt"):
    with open(name, "w") as f:
        f.write("# x y z: an equilateral triangle inside both figures (fixed anchors)\n")
        for x, y in tri:
            f.write("%.6f %.6f 0\n" % (x, y))
