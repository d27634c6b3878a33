// Environment maps: lat-long or angular light-probe images, bilinear
// lookups, importance sampling by the host's marginal and conditional CDFs.
// The block (layout in src/lights/envmap.rs) lives in the light CDF buffer
// at offset `base` (the sky light's prim). Twin of src/lights/envmap.rs.
#import shared/bindings.wgsl
#import shared/sampling.wgsl

const ENV_HEADER: u32 = 16u;

struct EnvHeader {
    rot: mat3x3<f32>,
    scale: f32,
    w: u32,
    h: u32,
    mapping: u32,
}

fn env_header(base: u32) -> EnvHeader {
    let b = base;
    // Stored as rows of world -> map; mat3x3 takes columns.
    let rot = mat3x3<f32>(
        vec3<f32>(aux_at(b), aux_at(b + 3u), aux_at(b + 6u)),
        vec3<f32>(aux_at(b + 1u), aux_at(b + 4u), aux_at(b + 7u)),
        vec3<f32>(aux_at(b + 2u), aux_at(b + 5u), aux_at(b + 8u)),
    );
    return EnvHeader(rot, aux_at(b + 9u), u32(aux_at(b + 10u)), u32(aux_at(b + 11u)), u32(aux_at(b + 12u)));
}

fn env_jacobian(mapping: u32, x: f32, y: f32) -> f32 {
    if (mapping == 0u) {
        return 2.0 * PI * PI * sin(PI * y);
    }
    let s = 2.0 * x - 1.0;
    let t = 1.0 - 2.0 * y;
    let r = sqrt(s * s + t * t);
    if (r >= 1.0) {
        return 0.0;
    }
    if (r < 1e-6) {
        return 4.0 * PI * PI;
    }
    return 4.0 * PI * sin(PI * r) / r;
}

fn env_image_to_dir(mapping: u32, x: f32, y: f32) -> vec3<f32> {
    if (mapping == 0u) {
        let phi = 2.0 * PI * x;
        let theta = PI * y;
        let st = sin(theta);
        return vec3<f32>(st * sin(phi), cos(theta), -st * cos(phi));
    }
    let s = 2.0 * x - 1.0;
    let t = 1.0 - 2.0 * y;
    let r = sqrt(s * s + t * t);
    if (r < 1e-7) {
        return vec3<f32>(0.0, 0.0, -1.0);
    }
    let theta = PI * min(r, 1.0);
    let st = sin(theta);
    return vec3<f32>(st * s / r, st * t / r, -cos(theta));
}

fn env_dir_to_image(mapping: u32, d: vec3<f32>) -> vec2<f32> {
    if (mapping == 0u) {
        var x = atan2(d.x, -d.z) / (2.0 * PI);
        if (x < 0.0) {
            x += 1.0;
        }
        return vec2<f32>(min(x, 1.0), atan2(sqrt(d.x * d.x + d.z * d.z), d.y) / PI);
    }
    let l = sqrt(d.x * d.x + d.y * d.y);
    let theta = atan2(l, -d.z);
    let r = theta / PI;
    var st = vec2<f32>(0.0);
    if (l > 1e-9) {
        st = vec2<f32>(d.x / l * r, d.y / l * r);
    }
    return vec2<f32>(0.5 * (st.x + 1.0), 0.5 * (1.0 - st.y));
}

fn env_texel(base: u32, w: u32, i: u32, j: u32) -> vec3<f32> {
    let k = base + ENV_HEADER + 3u * (i * w + j);
    return vec3<f32>(aux_at(k), aux_at(k + 1u), aux_at(k + 2u));
}

fn env_eval(base: u32, dir: vec3<f32>) -> vec3<f32> {
    let hd = env_header(base);
    let uv = env_dir_to_image(hd.mapping, normalize(hd.rot * dir));
    let px = uv.x * f32(hd.w) - 0.5;
    var py = clamp(uv.y * f32(hd.h) - 0.5, 0.0, f32(hd.h) - 1.0);
    if (hd.mapping == 0u) {
        py = uv.y * f32(hd.h - 1u);
    }
    let x0 = floor(px);
    let y0 = floor(py);
    let fx = px - x0;
    let fy = py - y0;
    var j0: u32;
    var j1: u32;
    if (hd.mapping == 0u) {
        let wi = i32(hd.w);
        j0 = u32(((i32(x0) % wi) + wi) % wi);
        j1 = u32(((i32(x0) + 1) % wi + wi) % wi);
    } else {
        j0 = min(u32(max(x0, 0.0)), hd.w - 1u);
        j1 = min(u32(max(x0 + 1.0, 0.0)), hd.w - 1u);
    }
    let i0 = u32(y0);
    let i1 = min(i0 + 1u, hd.h - 1u);
    let top = env_texel(base, hd.w, i0, j0) * (1.0 - fx) + env_texel(base, hd.w, i0, j1) * fx;
    let bottom = env_texel(base, hd.w, i1, j0) * (1.0 - fx) + env_texel(base, hd.w, i1, j1) * fx;
    return (top * (1.0 - fy) + bottom * fy) * hd.scale;
}

// Index k with cdf[off + k] <= u < cdf[off + k + 1] among n intervals.
fn env_find(off: u32, n: u32, u: f32) -> u32 {
    var lo = 0u;
    var hi = n - 1u;
    while (lo < hi) {
        let mid = (lo + hi + 1u) / 2u;
        if (aux_at(off + mid) <= u) {
            lo = mid;
        } else {
            hi = mid - 1u;
        }
    }
    return lo;
}

struct EnvSample {
    dir: vec3<f32>,
    pdf: f32,
}

fn env_sample(base: u32, u: f32, v: f32) -> EnvSample {
    let hd = env_header(base);
    let mo = base + ENV_HEADER + 3u * hd.w * hd.h;
    let co = mo + hd.h + 1u;
    let i = env_find(mo, hd.h, u);
    let pr = aux_at(mo + i + 1u) - aux_at(mo + i);
    let ro = co + i * (hd.w + 1u);
    let j = env_find(ro, hd.w, v);
    let pc = aux_at(ro + j + 1u) - aux_at(ro + j);
    if (!(pr > 0.0 && pc > 0.0)) {
        return EnvSample(vec3<f32>(0.0, 0.0, 1.0), 0.0);
    }
    let fy = clamp((u - aux_at(mo + i)) / pr, 0.0, 1.0);
    let fx = clamp((v - aux_at(ro + j)) / pc, 0.0, 1.0);
    let x = (f32(j) + fx) / f32(hd.w);
    let y = (f32(i) + fy) / f32(hd.h);
    let jac = env_jacobian(hd.mapping, x, y);
    if (!(jac > 0.0)) {
        return EnvSample(vec3<f32>(0.0, 0.0, 1.0), 0.0);
    }
    let pdf = pr * pc * f32(hd.w * hd.h) / jac;
    return EnvSample(transpose(hd.rot) * env_image_to_dir(hd.mapping, x, y), pdf);
}

fn env_pdf(base: u32, dir: vec3<f32>) -> f32 {
    let hd = env_header(base);
    let uv = env_dir_to_image(hd.mapping, normalize(hd.rot * dir));
    let jac = env_jacobian(hd.mapping, uv.x, uv.y);
    if (!(jac > 0.0)) {
        return 0.0;
    }
    let mo = base + ENV_HEADER + 3u * hd.w * hd.h;
    let co = mo + hd.h + 1u;
    let i = min(u32(uv.y * f32(hd.h)), hd.h - 1u);
    let j = min(u32(uv.x * f32(hd.w)), hd.w - 1u);
    let pr = aux_at(mo + i + 1u) - aux_at(mo + i);
    let ro = co + i * (hd.w + 1u);
    let pc = aux_at(ro + j + 1u) - aux_at(ro + j);
    return pr * pc * f32(hd.w * hd.h) / jac;
}
