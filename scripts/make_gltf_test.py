#!/usr/bin/env python3
"""Writes tests/assets/two_boxes.glb with pygltflib (a third-party glTF
writer, `pip install pygltflib`): a textured floor, one box mesh used by
two nodes (one under a rotated parent), a metal box, a glass box
(KHR_materials_transmission + KHR_materials_ior), an emissive ceiling
quad, a KHR_lights_punctual point light and a perspective camera. One
material carries a normal texture, which liar-gpu cannot map (a warning).
"""
import struct, zlib, sys
import pygltflib as g

def png_rgb(w, h, rows):
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")

blob = bytearray()
views, accessors = [], []
def add(data, target=None):
    while len(blob) % 4:
        blob.append(0)
    off = len(blob)
    blob.extend(data)
    views.append(g.BufferView(buffer=0, byteOffset=off, byteLength=len(data), target=target))
    return len(views) - 1
def acc(floats, n, typ, comp=g.FLOAT, target=g.ARRAY_BUFFER, minmax=False):
    fmt = {g.FLOAT: "f", g.UNSIGNED_SHORT: "H"}[comp]
    v = add(struct.pack("<%d%s" % (len(floats), fmt), *floats), target)
    a = g.Accessor(bufferView=v, componentType=comp, count=len(floats) // n, type=typ)
    if minmax:
        a.min = [min(floats[i::n]) for i in range(n)]
        a.max = [max(floats[i::n]) for i in range(n)]
    accessors.append(a)
    return len(accessors) - 1

def box():
    P, N, U, I = [], [], [], []
    for axis in range(3):
        for s in (-1.0, 1.0):
            n = [0.0, 0.0, 0.0]; n[axis] = s
            a, b = [(axis + 1) % 3, (axis + 2) % 3]
            base = len(P) // 3
            for (x, y) in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = [0.0, 0.0, 0.0]; p[axis] = s; p[a] = x; p[b] = y
                P += [c * 0.5 for c in p]; N += n; U += [(x + 1) / 2, (y + 1) / 2]
            q = [0, 1, 2, 0, 2, 3] if s > 0 else [0, 2, 1, 0, 3, 2]
            I += [base + k for k in q]
    return P, N, U, I

def quad(y, size, up):
    P = [-size, y, -size, size, y, -size, size, y, size, -size, y, size]
    N = [0, 1 if up else -1, 0] * 4
    U = [0, 0, 1, 0, 1, 1, 0, 1]
    I = [0, 3, 2, 0, 2, 1] if up else [0, 1, 2, 0, 2, 3]
    return P, N, U, I

def mesh(name, geo, material):
    P, N, U, I = geo
    attrs = g.Attributes(POSITION=acc(P, 3, g.VEC3, minmax=True), NORMAL=acc(N, 3, g.VEC3), TEXCOORD_0=acc(U, 2, g.VEC2))
    ind = acc(I, 1, g.SCALAR, g.UNSIGNED_SHORT, g.ELEMENT_ARRAY_BUFFER)
    return g.Mesh(name=name, primitives=[g.Primitive(attributes=attrs, indices=ind, material=material)])

checker = png_rgb(8, 8, [[c for x in range(8) for c in ([230] * 3 if (x // 2 + y // 2) % 2 == 0 else [40] * 3)] for y in range(8)])
img_view = add(checker)
normal_png = png_rgb(1, 1, [[128, 128, 255]])
normal_view = add(normal_png)

materials = [
    g.Material(name="red", pbrMetallicRoughness=g.PbrMetallicRoughness(baseColorFactor=[0.8, 0.1, 0.1, 1], metallicFactor=0.0, roughnessFactor=0.5), normalTexture=g.NormalMaterialTexture(index=1)),
    g.Material(name="floor", pbrMetallicRoughness=g.PbrMetallicRoughness(baseColorTexture=g.TextureInfo(index=0), metallicFactor=0.0, roughnessFactor=1.0)),
    g.Material(name="gold", pbrMetallicRoughness=g.PbrMetallicRoughness(baseColorFactor=[1.0, 0.77, 0.34, 1], metallicFactor=1.0, roughnessFactor=0.3)),
    g.Material(name="glass", pbrMetallicRoughness=g.PbrMetallicRoughness(metallicFactor=0.0, roughnessFactor=0.0), extensions={"KHR_materials_transmission": {"transmissionFactor": 1.0}, "KHR_materials_ior": {"ior": 1.45}}),
    g.Material(name="lamp", emissiveFactor=[1.0, 0.9, 0.8], extensions={"KHR_materials_emissive_strength": {"emissiveStrength": 5.0}}),
]
meshes = [mesh("box", box(), 0), mesh("floor", quad(0.0, 3.0, True), 1), mesh("metal", box(), 2), mesh("glass", box(), 3), mesh("lamp", quad(2.5, 0.5, False), 4)]
nodes = [
    g.Node(name="box_a", mesh=0, translation=[-1.0, 0.5, 0.0]),
    g.Node(name="group", rotation=[0.0, 0.3826834, 0.0, 0.9238795], translation=[1.0, 0.0, -0.5], children=[2]),
    g.Node(name="box_b", mesh=0, translation=[0.0, 0.5, 0.0], scale=[0.6, 1.0, 0.6]),
    g.Node(name="floor", mesh=1),
    g.Node(name="metal", mesh=2, translation=[0.2, 0.3, 1.0], scale=[0.6, 0.6, 0.6]),
    g.Node(name="glass", mesh=3, translation=[-0.6, 0.25, 1.2], scale=[0.5, 0.5, 0.5]),
    g.Node(name="lamp", mesh=4),
    g.Node(name="bulb", translation=[0.0, 2.0, 2.0], extensions={"KHR_lights_punctual": {"light": 0}}),
    # Looking down −Z from (0, 1.5, 5), tilted down 15° about +X.
    g.Node(name="camera", camera=0, translation=[0.0, 1.5, 5.0], rotation=[-0.1305262, 0.0, 0.0, 0.9914449]),
]
gl = g.GLTF2(
    asset=g.Asset(generator="pygltflib " + g.__version__ + " (scripts/make_gltf_test.py)"),
    scene=0,
    scenes=[g.Scene(nodes=[0, 1, 3, 4, 5, 6, 7, 8])],
    nodes=nodes, meshes=meshes, materials=materials,
    textures=[g.Texture(source=0), g.Texture(source=1)],
    images=[g.Image(bufferView=img_view, mimeType="image/png"), g.Image(bufferView=normal_view, mimeType="image/png")],
    cameras=[g.Camera(type="perspective", perspective=g.Perspective(yfov=0.8, aspectRatio=1.5, znear=0.1))],
    accessors=accessors, bufferViews=views, buffers=[g.Buffer(byteLength=0)],
    extensionsUsed=["KHR_lights_punctual", "KHR_materials_transmission", "KHR_materials_ior", "KHR_materials_emissive_strength"],
    extensions={"KHR_lights_punctual": {"lights": [{"type": "point", "color": [1.0, 1.0, 1.0], "intensity": 3.0}]}},
)
while len(blob) % 4:
    blob.append(0)
gl.buffers[0].byteLength = len(blob)
gl.set_binary_blob(bytes(blob))
gl.save_binary(sys.argv[1] if len(sys.argv) > 1 else "tests/assets/two_boxes.glb")
