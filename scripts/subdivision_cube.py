#!/usr/bin/env python3
"""Writes scenes/subdivision_cube.toml: the seed's subdivision figure, a cube
at Loop subdivision levels 0-6 without creases (top row) and at level 6 with
crease level 1-6 on its twelve edges (bottom row), flat-shaded.

    python3 scripts/subdivision_cube.py
"""
import os

CUBE_V = "[[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]]"
CUBE_I = "[[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4], [3, 7, 6], [3, 6, 2], [0, 4, 7], [0, 7, 3], [1, 2, 6], [1, 6, 5]]"
EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7)]

HEADER = """# The seed's subdivision figure: a cube under Loop subdivision, flat-shaded
# so that the facets show. Top row: subdivision levels 0-6 with no creases
# (crease level 0). Bottom row: level 6 with crease level 1-6 on the cube's
# twelve edges (an edge of crease level c is sharp for the first c steps).
# Written by scripts/subdivision_cube.py; edit that, not this.

[camera]
position = [0, 0, 15.5]
look_at = [0, 0, 0]
up = [0, 1, 0]
fov = 30
resolution = [900, 300]

[render]
spp = 64
max_depth = 4
output = ["subdivision_cube.exr", "subdivision_cube.png"]

[sky]
radiance = [0.6, 0.6, 0.65]

[materials.clay]
type = "diffuse"
albedo = [0.75, 0.6, 0.45]

[[lights]]
type = "directional"
direction = [-0.4, -0.6, -1]
irradiance = [2.5, 2.4, 2.2]
"""


def shape(comment, subdivision, x, y):
    return f"""
[[shapes]] # {comment}
type = "mesh"
material = "clay"
vertices = {CUBE_V}
indices = {CUBE_I}
subdivision = {subdivision}
transform = {{ rotate = {{ axis = [1, 1, 0], angle = 30 }}, translate = [{x:.2f}, {y}, 0] }}
"""


def main():
    out = [HEADER]
    for k in range(7):
        out.append(shape(f"top row: level {k}", f"{{ levels = {k} }}", (k - 3) * 2.9, 1.6))
    for c in range(1, 7):
        creases = ", ".join(f"[{a}, {b}, {c}]" for a, b in EDGES)
        out.append(shape(f"bottom row: level 6, crease level {c}", f"{{ levels = 6, creases = [{creases}] }}", (c - 3.5) * 2.9, -1.6))
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes", "subdivision_cube.toml")
    with open(path, "w") as f:
        f.write("".join(out))


if __name__ == "__main__":
    main()
