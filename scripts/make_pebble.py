#!/usr/bin/env python3
"""Writes scenes/meshes/pebble.ply: the small example mesh the scene-format
examples name (an icosphere subdivided twice, 320 triangles, squashed and
dented by a fixed formula: a pebble of about 1 unit). Our own geometry, no
third-party terms. Usage: python3 scripts/make_pebble.py"""
import math, os

t = (1 + 5 ** 0.5) / 2
verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
         (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
verts = [tuple(c / math.sqrt(sum(x * x for x in v)) for c in v) for v in verts]
for _ in range(2):
    mid = {}
    def m(a, b):
        k = (min(a, b), max(a, b))
        if k not in mid:
            p = [(verts[a][i] + verts[b][i]) / 2 for i in range(3)]
            n = math.sqrt(sum(x * x for x in p))
            verts.append(tuple(x / n for x in p))
            mid[k] = len(verts) - 1
        return mid[k]
    faces = [f for a, b, c in faces for f in ((a, m(a, b), m(c, a)), (b, m(b, c), m(a, b)), (c, m(c, a), m(b, c)), (m(a, b), m(b, c), m(c, a)))]
out = []
for x, y, z in verts:
    r = 1 + 0.06 * math.sin(5 * x + 2 * z) * math.cos(4 * y)
    out.append((0.5 * r * x * 1.2, 0.5 * r * y * 0.7, 0.5 * r * z))
path = os.path.join(os.path.dirname(__file__), "..", "scenes", "meshes", "pebble.ply")
with open(path, "w") as f:
    f.write(f"ply\nformat ascii 1.0\ncomment liar-gpu example mesh (scripts/make_pebble.py)\nelement vertex {len(out)}\nproperty float x\nproperty float y\nproperty float z\nelement face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
    for v in out:
        f.write("%.6f %.6f %.6f\n" % v)
    for a, b, c in faces:
        f.write(f"3 {a} {b} {c}\n")
print(path, len(out), "vertices", len(faces), "triangles")
