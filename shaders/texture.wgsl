// Textures and shader spaces, twin of src/texture.rs (the kinds, the
// record layout and the lookup rules are documented there): the texture
// block at frame.texture_base and the spaces at frame.space_base in the
// auxiliary words. Compiled in for scenes with textures (HAS_TEXTURES).
#import shared/bindings.wgsl

// TEXTURE_*, WRAP_CLAMP, TEXTURE_WORDS, SPACE_WORDS, NO_TEXTURE and
// SPACE_SHIFT come from src/texture.rs through the prelude.

fn tex_word(i: u32) -> f32 {
    return aux_at(frame.texture_base + i);
}

fn tex_uword(i: u32) -> u32 {
    return bitcast<u32>(aux_at(frame.texture_base + i));
}

fn wrap_index(i: i32, n: u32, wrap: u32) -> u32 {
    if (wrap == WRAP_CLAMP) {
        return u32(clamp(i, 0, i32(n) - 1));
    }
    let m = i % i32(n);
    return u32(select(m, m + i32(n), m < 0));
}

fn texel(offset: u32, w: u32, x: u32, y: u32) -> vec3<f32> {
    let k = offset + 3u * (y * w + x);
    return vec3<f32>(tex_word(k), tex_word(k + 1u), tex_word(k + 2u));
}

fn checker_parity(c: f32) -> bool {
    return c - 2.0 * floor(c * 0.5) == 0.0;
}

fn texture_eval(t: u32, uv: vec2<f32>, p: vec3<f32>) -> vec3<f32> {
    let r = TEXTURE_WORDS * t;
    let kind = tex_uword(r);
    let even = vec3<f32>(tex_word(r + 8u), tex_word(r + 9u), tex_word(r + 10u));
    let odd = vec3<f32>(tex_word(r + 12u), tex_word(r + 13u), tex_word(r + 14u));
    let scale = tex_word(r + 5u);
    if (kind == TEXTURE_CHECKER) {
        let c = floor(uv.x / scale) + floor(uv.y / scale);
        return select(odd, even, checker_parity(c));
    }
    if (kind == TEXTURE_CHECKER_VOLUME) {
        let c = floor(p.x / scale) + floor(p.y / scale) + floor(p.z / scale);
        return select(odd, even, checker_parity(c));
    }
    let wrap = tex_uword(r + 1u);
    let w = tex_uword(r + 2u);
    let h = tex_uword(r + 3u);
    let offset = tex_uword(r + 4u);
    let x = uv.x * f32(w) - 0.5;
    let y = (1.0 - uv.y) * f32(h) - 0.5;
    let fx = floor(x);
    let fy = floor(y);
    let tx = x - fx;
    let ty = y - fy;
    let x0 = i32(fx);
    let y0 = i32(fy);
    let xa = wrap_index(x0, w, wrap);
    let xb = wrap_index(x0 + 1, w, wrap);
    let ya = wrap_index(y0, h, wrap);
    let yb = wrap_index(y0 + 1, h, wrap);
    let top = texel(offset, w, xa, ya) * (1.0 - tx) + texel(offset, w, xb, ya) * tx;
    let bottom = texel(offset, w, xa, yb) * (1.0 - tx) + texel(offset, w, xb, yb) * tx;
    return top * (1.0 - ty) + bottom * ty;
}

// A point through the shader space named by a primitive's flags bits.
fn to_shader_space(space_bits: u32, p: vec3<f32>) -> vec3<f32> {
    let space = space_bits >> SPACE_SHIFT;
    if (space == 0u) {
        return p;
    }
    let b = frame.space_base + SPACE_WORDS * (space - 1u);
    let r0 = vec4<f32>(aux_at(b), aux_at(b + 1u), aux_at(b + 2u), aux_at(b + 3u));
    let r1 = vec4<f32>(aux_at(b + 4u), aux_at(b + 5u), aux_at(b + 6u), aux_at(b + 7u));
    let r2 = vec4<f32>(aux_at(b + 8u), aux_at(b + 9u), aux_at(b + 10u), aux_at(b + 11u));
    return vec3<f32>(dot(r0.xyz, p) + r0.w, dot(r1.xyz, p) + r1.w, dot(r2.xyz, p) + r2.w);
}
