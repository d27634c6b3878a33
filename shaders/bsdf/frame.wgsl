// The tangent frame of anisotropic BSDFs: the material's explicit tangent
// (tangent.w = 1), else the shape's dp/du, made orthogonal to n; the ONB of
// n when both are degenerate. Twin of src/bsdf/frame.rs.
#import shared/types.wgsl
#import shared/sampling.wgsl

struct TangentFrame {
    t: vec3<f32>,
    b: vec3<f32>,
    n: vec3<f32>,
}

fn frame_to_local(f: TangentFrame, w: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot(w, f.t), dot(w, f.b), dot(w, f.n));
}

fn frame_to_world(f: TangentFrame, l: vec3<f32>) -> vec3<f32> {
    return f.t * l.x + f.b * l.y + f.n * l.z;
}

fn shading_frame(m: Material, n: vec3<f32>, dpdu: vec3<f32>) -> TangentFrame {
    let dir = select(dpdu, m.tangent.xyz, m.tangent.w > 0.0);
    let t = dir - n * dot(n, dir);
    let len2 = dot(t, t);
    if (len2 > 1e-12 * max(dot(dir, dir), 1e-30) && len2 > 0.0) {
        let tn = t / sqrt(len2);
        return TangentFrame(tn, cross(n, tn), n);
    }
    let basis = onb(n);
    return TangentFrame(basis.t, basis.b, n);
}
