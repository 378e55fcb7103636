#!/usr/bin/env python3
"""Writes scenes/meshes/knot.obj: a (3, 2) torus knot as a closed tube of
triangles with vertex normals, the sample mesh of scenes/knot.json. The
project writes it itself (no fetched model); rerun to regenerate:
    python3 tools/make_knot_mesh.py scenes/meshes/knot.obj
"""
import math
import sys

P, Q = 3, 2           # the knot winds P times around the axis, Q times through the hole
R, r_knot = 1.0, 0.4  # the torus it lies on
TUBE = 0.16           # the tube's radius
ALONG, AROUND = 240, 24


def knot(t):
    c = R + r_knot * math.cos(Q * t)
    return (c * math.cos(P * t), c * math.sin(P * t), r_knot * math.sin(Q * t))


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def unit(a):
    n = math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2)
    return (a[0] / n, a[1] / n, a[2] / n)


def main(path):
    points, normals = [], []
    for i in range(ALONG):
        t = 2 * math.pi * i / ALONG
        p = knot(t)
        tangent = unit(sub(knot(t + 1e-4), knot(t - 1e-4)))
        # A frame around the tangent: the normal leans towards the torus' core.
        core = (R * math.cos(P * t), R * math.sin(P * t), 0.0)
        b = unit(cross(tangent, sub(p, core)))
        n = cross(b, tangent)
        for j in range(AROUND):
            a = 2 * math.pi * j / AROUND
            d = tuple(math.cos(a) * n[k] + math.sin(a) * b[k] for k in range(3))
            points.append(tuple(p[k] + TUBE * d[k] for k in range(3)))
            normals.append(d)
    with open(path, "w") as out:
        out.write("# A (3, 2) torus knot tube, written by tools/make_knot_mesh.py\n")
        for v in points:
            out.write("v %.6f %.6f %.6f\n" % v)
        for v in normals:
            out.write("vn %.6f %.6f %.6f\n" % v)
        for i in range(ALONG):
            for j in range(AROUND):
                a = i * AROUND + j + 1
                b = ((i + 1) % ALONG) * AROUND + j + 1
                c = ((i + 1) % ALONG) * AROUND + (j + 1) % AROUND + 1
                d = i * AROUND + (j + 1) % AROUND + 1
                out.write("f %d//%d %d//%d %d//%d\n" % (a, a, b, b, c, c))
                out.write("f %d//%d %d//%d %d//%d\n" % (a, a, c, c, d, d))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scenes/meshes/knot.obj")
