// BSDF dispatch on Material.kind, twin of src/bsdf/mod.rs. Only the
// materials a scene uses are compiled in (MAT_* features). Conventions: n is
// the unit geometric normal turned to the side of wo, `front` says whether
// wo is on the geometric normal's own side; eval returns f * |cos theta_i|;
// sample returns weight = f |cos| / pdf and the solid-angle pdf (pdf = 0: no
// sample). Delta lobes are only sampled (eval = pdf = 0, sample.delta).
// `radiance` is true on camera paths, false for photons.
#import shared/types.wgsl
#import bsdf/sample.wgsl
#ifdef MAT_DIFFUSE
#import bsdf/diffuse.wgsl
#endif
#ifdef MAT_MIRROR
#import bsdf/mirror.wgsl
#endif
#ifdef MAT_DIELECTRIC
#import bsdf/dielectric.wgsl
#endif
#ifdef MAT_CONDUCTOR
#import bsdf/conductor.wgsl
#endif
#ifdef MAT_THIN_DIELECTRIC
#import bsdf/thin_dielectric.wgsl
#endif
#ifdef MAT_PLASTIC
#import bsdf/plastic.wgsl
#endif
#ifdef MAT_ASHIKHMIN_SHIRLEY
#import bsdf/ashikhmin_shirley.wgsl
#endif

fn bsdf_is_delta(m: Material) -> bool {
    var smooth_conductor = false;
#ifdef MAT_CONDUCTOR
    smooth_conductor = m.kind == MATERIAL_CONDUCTOR && conductor_is_smooth(m);
#endif
    return m.kind == MATERIAL_MIRROR || m.kind == MATERIAL_DIELECTRIC || m.kind == MATERIAL_THIN_DIELECTRIC || smooth_conductor;
}

fn bsdf_transmits(m: Material) -> bool {
    return m.kind == MATERIAL_DIELECTRIC || m.kind == MATERIAL_THIN_DIELECTRIC;
}

fn bsdf_eval(m: Material, n: vec3<f32>, dpdu: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    switch m.kind {
#ifdef MAT_DIFFUSE
        case MATERIAL_DIFFUSE: {
            return diffuse_eval(m, n, wo, wi);
        }
#endif
#ifdef MAT_CONDUCTOR
        case MATERIAL_CONDUCTOR: {
            return conductor_eval(m, n, dpdu, wo, wi);
        }
#endif
#ifdef MAT_PLASTIC
        case MATERIAL_PLASTIC: {
            return plastic_eval(m, n, wo, wi);
        }
#endif
#ifdef MAT_ASHIKHMIN_SHIRLEY
        case MATERIAL_ASHIKHMIN_SHIRLEY: {
            return ashikhmin_shirley_eval(m, n, dpdu, wo, wi);
        }
#endif
        default: {
            return vec3<f32>(0.0);
        }
    }
}

fn bsdf_pdf(m: Material, n: vec3<f32>, dpdu: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    switch m.kind {
#ifdef MAT_DIFFUSE
        case MATERIAL_DIFFUSE: {
            return diffuse_pdf(m, n, wo, wi);
        }
#endif
#ifdef MAT_CONDUCTOR
        case MATERIAL_CONDUCTOR: {
            return conductor_pdf(m, n, dpdu, wo, wi);
        }
#endif
#ifdef MAT_PLASTIC
        case MATERIAL_PLASTIC: {
            return plastic_pdf(m, n, wo, wi);
        }
#endif
#ifdef MAT_ASHIKHMIN_SHIRLEY
        case MATERIAL_ASHIKHMIN_SHIRLEY: {
            return ashikhmin_shirley_pdf(m, n, dpdu, wo, wi);
        }
#endif
        default: {
            return 0.0;
        }
    }
}

fn bsdf_sample(m: Material, n: vec3<f32>, dpdu: vec3<f32>, wo: vec3<f32>, front: bool, radiance: bool, u: f32, v: f32) -> BsdfSample {
    switch m.kind {
#ifdef MAT_DIFFUSE
        case MATERIAL_DIFFUSE: {
            return diffuse_sample(m, n, wo, u, v);
        }
#endif
#ifdef MAT_MIRROR
        case MATERIAL_MIRROR: {
            return mirror_sample(m, n, wo);
        }
#endif
#ifdef MAT_DIELECTRIC
        case MATERIAL_DIELECTRIC: {
            return dielectric_sample(m, n, wo, front, radiance, u);
        }
#endif
#ifdef MAT_CONDUCTOR
        case MATERIAL_CONDUCTOR: {
            return conductor_sample(m, n, dpdu, wo, u, v);
        }
#endif
#ifdef MAT_THIN_DIELECTRIC
        case MATERIAL_THIN_DIELECTRIC: {
            return thin_dielectric_sample(m, n, wo, u);
        }
#endif
#ifdef MAT_PLASTIC
        case MATERIAL_PLASTIC: {
            return plastic_sample(m, n, wo, u, v);
        }
#endif
#ifdef MAT_ASHIKHMIN_SHIRLEY
        case MATERIAL_ASHIKHMIN_SHIRLEY: {
            return ashikhmin_shirley_sample(m, n, dpdu, wo, u, v);
        }
#endif
        default: {
            return BsdfSample(vec3<f32>(0.0), vec3<f32>(0.0), 0.0, false);
        }
    }
}
