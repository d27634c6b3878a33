#!/usr/bin/env python3
"""Times Mitsuba 3 on its built-in Cornell box, the scene of
scenes/cornell_box.toml: `path` integrator with max_depth 65, 256 x 256.

    python3 scripts/mitsuba_cornell_time.py SPP [VARIANT] [--bunny PLY]

With --bunny: the throughput bench's second scene, the box without its two
boxes and with the Stanford bunny (PLY, flat-shaded as liar-gpu shades a
mesh without normals) scaled by 9 and moved by (0.1, -1.3, 0), white.

Prints one line: `mitsuba VARIANT SPP spp: RENDER_S s render, TOTAL_S s
process` (render = mi.render plus the readback; process = from the start
of this script, imports and JIT included). Needs `pip install mitsuba`;
for llvm_ad_rgb on Debian bookworm, DRJIT_LIBLLVM_PATH must point at a
libLLVM.so.19 (see docs/performance.md).
"""
import sys
import time

t_start = time.perf_counter()
import mitsuba as mi  # noqa: E402

args = sys.argv[1:]
bunny = None
if "--bunny" in args:
    k = args.index("--bunny")
    bunny = args[k + 1]
    del args[k : k + 2]
spp = int(args[0]) if len(args) > 0 else 512
variant = args[1] if len(args) > 1 else "llvm_ad_rgb"
mi.set_variant(variant)
scene_dict = mi.cornell_box()
scene_dict["integrator"] = {"type": "path", "max_depth": 65}
if bunny is not None:
    del scene_dict["small-box"]
    del scene_dict["large-box"]
    to_world = mi.ScalarTransform4f([[9, 0, 0, 0.1], [0, 9, 0, -1.3], [0, 0, 9, 0], [0, 0, 0, 1]])
    scene_dict["bunny"] = {"type": "ply", "filename": bunny, "face_normals": True, "to_world": to_world, "bsdf": {"type": "ref", "id": "white"}}
scene_dict["sensor"]["film"]["width"] = 256
scene_dict["sensor"]["film"]["height"] = 256
scene_dict["sensor"]["sampler"]["sample_count"] = spp
scene = mi.load_dict(scene_dict)
t0 = time.perf_counter()
img = mi.render(scene, spp=spp)
mean = float(mi.TensorXf(img).numpy().mean())
t1 = time.perf_counter()
print(f"mitsuba {variant} {spp} spp: {t1 - t0:.2f} s render, {t1 - t_start:.2f} s process (mean {mean:.5f})")
