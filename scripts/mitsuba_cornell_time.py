#!/usr/bin/env python3
"""Times Mitsuba 3 on its built-in Cornell box, the scene of
scenes/cornell_box.toml: `path` integrator with max_depth 65, 256 x 256.

    python3 scripts/mitsuba_cornell_time.py SPP [VARIANT]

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

spp = int(sys.argv[1]) if len(sys.argv) > 1 else 512
variant = sys.argv[2] if len(sys.argv) > 2 else "llvm_ad_rgb"
mi.set_variant(variant)
scene_dict = mi.cornell_box()
scene_dict["integrator"] = {"type": "path", "max_depth": 65}
scene_dict["sensor"]["film"]["width"] = 256
scene_dict["sensor"]["film"]["height"] = 256
scene_dict["sensor"]["sampler"]["sample_count"] = spp
scene = mi.load_dict(scene_dict)
t0 = time.perf_counter()
img = mi.render(scene, spp=spp)
mean = float(mi.TensorXf(img).numpy().mean())
t1 = time.perf_counter()
print(f"mitsuba {variant} {spp} spp: {t1 - t0:.2f} s render, {t1 - t_start:.2f} s process (mean {mean:.5f})")
