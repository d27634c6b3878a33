#!/usr/bin/env python3
"""Independent references: renders a liar-gpu TOML scene with Mitsuba 3.

The scene is rebuilt from the TOML by this script alone, with Mitsuba's own
camera, transforms, shapes and BSDFs, so that a mistake shared by liar-gpu's
two backends (a camera, transform or BSDF error) shows up against it. The
output is an EXR in liar-gpu's layout: R, G, B (the mean) and variance.R/G/B
(the variance of the mean, from K independent renders), plus an `spp`
attribute, so `liar-gpu compare` and the tests read it directly.

    pip install mitsuba==3.9.1
    apt-get download libllvm19 && dpkg -x libllvm19_*.deb /tmp/llvm19
    DRJIT_LIBLLVM_PATH=/tmp/llvm19/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 \\
        python3 scripts/mitsuba_reference.py scenes/cornell_box.toml \\
        --size 64 --spp 16384 -o tests/references/cornell_box_64.exr

Supported: the perspective camera, quads, cubes, disks (analytic in Mitsuba), spheres, meshes from files
(PLY/OBJ), `transform` (scale, rotate, translate, matrix), diffuse, mirror,
dielectric, conductor (smooth or GGX `roughconductor`, presets as liar-gpu's)
and plastic (`plastic` / `roughplastic`, `nonlinear = true`) materials, area
emission, the constant sky, lat-long environment maps (`envmap`), `max_depth`. Not supported (no Mitsuba
counterpart): thin_dielectric with absorption, ashikhmin_shirley.
"""

import argparse
import os
import sys
import tempfile
import tomllib

import numpy as np


def transform(mi, t):
    T = mi.ScalarTransform4f
    m = T()
    if t is None:
        return m
    if "matrix" in t:
        m = T(t["matrix"]) @ m
    if "translate" in t:
        m = m @ T().translate(t["translate"])
    if "rotate" in t:
        r = t["rotate"]
        m = m @ T().rotate(r["axis"], r["angle"])
    if "scale" in t:
        s = t["scale"]
        m = m @ T().scale(s if isinstance(s, list) else [s, s, s])
    return m


# liar-gpu's conductor presets (src/scene/parse.rs), as (eta, k) in RGB.
PRESETS = {
    "gold": ([0.143119, 0.374957, 1.44248], [3.98316, 2.38572, 1.60322]),
    "silver": ([0.155265, 0.116723, 0.138342], [4.82835, 3.12225, 2.14696]),
    "copper": ([0.200438, 0.924033, 1.10221], [3.91295, 2.45285, 2.14219]),
    "aluminium": ([1.65746, 0.880369, 0.521229], [9.22387, 6.26952, 4.837]),
}


def bsdf(m):
    kind = m["type"]
    if kind == "diffuse":
        inner = {"type": "diffuse", "reflectance": {"type": "rgb", "value": m.get("albedo", [0.5] * 3)}}
        return {"type": "twosided", "bsdf": inner}
    if kind == "mirror":
        inner = {"type": "conductor", "material": "none",
                 "specular_reflectance": {"type": "rgb", "value": m.get("reflectance", [1.0] * 3)}}
        return {"type": "twosided", "bsdf": inner}
    if kind == "dielectric":
        return {"type": "dielectric", "int_ior": float(m.get("ior", 1.5)), "ext_ior": float(m.get("ior_outside", 1.0))}
    if kind == "conductor":
        if "preset" in m:
            eta, k = PRESETS[m["preset"]]
        else:
            eta, k = m["eta"], m["k"]
        r = m.get("roughness", 0.0)
        au, av = (r, r) if not isinstance(r, list) else r
        idx = {"eta": {"type": "rgb", "value": eta}, "k": {"type": "rgb", "value": k}}
        if au == 0 and av == 0:
            return {"type": "conductor", **idx}
        return {"type": "roughconductor", "distribution": "ggx", "alpha_u": float(au), "alpha_v": float(av), "sample_visible": True, **idx}
    if kind == "plastic":
        base = {"diffuse_reflectance": {"type": "rgb", "value": m.get("albedo", [0.5] * 3)},
                "int_ior": float(m.get("ior", 1.5)), "ext_ior": 1.0, "nonlinear": True}
        r = float(m.get("roughness", 0.0))
        if r == 0:
            return {"type": "plastic", **base}
        return {"type": "roughplastic", "distribution": "ggx", "alpha": r, "sample_visible": True, **base}
    sys.exit(f"material type {kind!r} is not supported by this script")


def write_ply(path, vertices, faces):
    with open(path, "w") as f:
        f.write(f"ply\nformat ascii 1.0\nelement vertex {len(vertices)}\nproperty float x\nproperty float y\nproperty float z\n")
        f.write(f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
        for v in vertices:
            f.write(f"{v[0]} {v[1]} {v[2]}\n")
        for t in faces:
            f.write(f"3 {t[0]} {t[1]} {t[2]}\n")


def scene_dict(mi, doc, scene_dir, tmp, size, spp, seed, crop=None):
    cam = doc["camera"]
    render = doc.get("render", {})
    w, h = cam["resolution"]
    if size:
        w, h = size, size
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": int(render.get("max_depth", 65)), "rr_depth": 5},
        "sensor": {
            "type": "perspective",
            "fov": float(cam.get("fov", 40)),
            "fov_axis": "y",
            "to_world": mi.ScalarTransform4f().look_at(origin=cam["position"], target=cam["look_at"], up=cam.get("up", [0, 1, 0])),
            "film": {"type": "hdrfilm", "width": w, "height": h, "rfilter": {"type": "box"}, "pixel_format": "rgb", **crop_film(crop)},
            "sampler": {"type": "independent", "sample_count": spp, "seed": seed},
        },
    }
    mats = doc.get("materials", {})
    for i, s in enumerate(doc.get("shapes", [])):
        kind = s["type"]
        xf = transform(mi, s.get("transform"))
        if kind == "sphere":
            # Mitsuba's sphere is parameterised about its local +Z, liar-gpu's
            # about +Y (anisotropic BSDFs follow it): turn local +Z to +Y.
            T = mi.ScalarTransform4f
            c, r = s.get("center", [0, 0, 0]), float(s.get("radius", 1))
            local = T().translate(c) @ T().rotate([1, 0, 0], -90) @ T().scale([r, r, r])
            shape = {"type": "sphere", "to_world": xf @ local}
        elif kind == "cube":
            shape = {"type": "cube", "to_world": xf}
        elif kind == "disk":
            # Mitsuba's unit disk lies in z = 0 facing +Z: turn +Z to the normal.
            T = mi.ScalarTransform4f
            c, r = s.get("center", [0, 0, 0]), float(s.get("radius", 1))
            nrm = s.get("normal", [0, 0, 1])
            up = [0, 1, 0] if abs(nrm[1]) < 0.9 * (sum(x * x for x in nrm) ** 0.5) else [1, 0, 0]
            local = T().look_at(origin=c, target=[c[i] + nrm[i] for i in range(3)], up=up) @ T().scale([r, r, r])
            shape = {"type": "disk", "to_world": xf @ local}
        elif kind == "quad":
            path = os.path.join(tmp, f"shape{i}.ply")
            write_ply(path, s["vertices"], [[0, 1, 2], [0, 2, 3]])
            shape = {"type": "ply", "filename": path, "to_world": xf, "face_normals": True}
        elif kind == "mesh" and "file" in s:
            f = os.path.join(scene_dir, s["file"])
            shape = {"type": "ply" if f.endswith(".ply") else "obj", "filename": f, "to_world": xf, "face_normals": True}
        elif kind == "mesh":
            idx = s["indices"]
            faces = idx if isinstance(idx[0], list) else [idx[k:k + 3] for k in range(0, len(idx), 3)]
            path = os.path.join(tmp, f"shape{i}.ply")
            write_ply(path, s["vertices"], faces)
            shape = {"type": "ply", "filename": path, "to_world": xf, "face_normals": True}
        else:
            sys.exit(f"shape type {kind!r} is not supported by this script")
        if s.get("flip_normals", False):
            shape["flip_normals"] = True
        shape["bsdf"] = bsdf(mats[s["material"]])
        if "emission" in s:
            shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": s["emission"]}}
        d[f"shape{i}"] = shape
    if "sky" in doc and "map" in doc["sky"]:
        sky = doc["sky"]
        if sky.get("mapping", "latlong") != "latlong":
            sys.exit("only lat-long environment maps are supported by this script")
        env = {"type": "envmap", "filename": os.path.join(scene_dir, sky["map"]), "scale": float(sky.get("scale", 1.0))}
        if "rotate" in sky:
            env["to_world"] = mi.ScalarTransform4f().rotate(sky["rotate"]["axis"], sky["rotate"]["angle"])
        d["sky"] = env
    elif "sky" in doc:
        d["sky"] = {"type": "constant", "radiance": {"type": "rgb", "value": doc["sky"]["radiance"]}}
    return d


def crop_film(crop):
    """The film's crop window for `--crop X0 Y0 X1 Y1` (pixels x0..x1, y0..y1, ends excluded)."""
    if not crop:
        return {}
    x0, y0, x1, y1 = crop
    return {"crop_offset_x": x0, "crop_offset_y": y0, "crop_width": x1 - x0, "crop_height": y1 - y0}


def write_exr(mi, path, mean, var, spp):
    data = np.concatenate([mean, var], axis=2).astype(np.float32)
    names = ["R", "G", "B", "variance.R", "variance.G", "variance.B"]
    bmp = mi.Bitmap(data, mi.Bitmap.PixelFormat.MultiChannel, channel_names=names)
    bmp.metadata()["spp"] = int(spp)
    bmp.write(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--size", type=int, default=0, help="square resolution (default: the scene's)")
    ap.add_argument("--spp", type=int, default=16384, help="samples per pixel in all")
    ap.add_argument("--runs", type=int, default=16, help="independent renders for the variance")
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--crop", type=int, nargs=4, metavar=("X0", "Y0", "X1", "Y1"),
                    help="render only pixels x0..x1, y0..y1 (ends excluded); the EXR is the crop alone")
    a = ap.parse_args()
    import mitsuba as mi
    mi.set_variant(a.variant)
    with open(a.scene, "rb") as f:
        doc = tomllib.load(f)
    per = max(1, a.spp // a.runs)
    images = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(a.runs):
            scene = mi.load_dict(scene_dict(mi, doc, os.path.dirname(os.path.abspath(a.scene)), tmp, a.size, per, 1000 + k, a.crop))
            images.append(np.array(mi.render(scene, spp=per, seed=1000 + k), dtype=np.float64)[:, :, :3])
            print(f"run {k + 1}/{a.runs}", file=sys.stderr)
    stack = np.stack(images)
    mean = stack.mean(axis=0)
    var = stack.var(axis=0, ddof=1) / a.runs
    write_exr(mi, a.output, mean, var, per * a.runs)
    print(f"{a.output}: {mean.shape[1]}x{mean.shape[0]}, {per * a.runs} spp, mean {mean.mean():.5f}", file=sys.stderr)


if __name__ == "__main__":
    main()
