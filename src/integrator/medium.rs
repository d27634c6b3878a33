//! Media along rays: Beer's law in homogeneous media, nested dielectrics
//! with priorities, and index-matched boundaries that are no surface at
//! all. Twin of `shaders/integrator/medium.wgsl`; compiled into the kernels
//! only for scenes with media (`HAS_MEDIA`, [`scene_has_media`]).
//!
//! A ray or photon carries a [`MediumStack`]: the dielectric materials
//! whose insides it is in, in the order it entered them (the priority
//! scheme of Schmidt and Budge 2002). The space is filled by the entry of
//! highest priority (the latest among equals), with that material's
//! `medium`; with no entry, by the camera's medium (`[render] medium`).
//! At a dielectric surface of material m:
//! - entering (the geometric normal's side): if an entry outranks m, the
//!   surface is a false interface, skipped (m is pushed); else the two
//!   sides' indices are the current entry's `ior` (or m's `ior_outside`
//!   with no entry) and m's `ior`;
//! - leaving: if m is not the entry that fills the space, the surface is a
//!   false interface, skipped (m is removed); else m's `ior` and the `ior`
//!   of the entry that fills the space once m is gone (or m's
//!   `ior_outside`).
//!
//! A surface whose two indices are equal is index-matched and skipped too.
//! Skipped surfaces take no bounce and no random number: [`trace_media`]
//! walks through them, so the path sees the next real surface at its full
//! distance, attenuated by every medium on the way. Refraction then pushes
//! (entering) or removes (leaving) m. The stack holds [`MEDIA_STACK`]
//! entries; a ray entering a fifth is treated as not entering it (the
//! documented limit).

use glam::Vec3;

use crate::bsdf::dielectric::dielectric_sample_eta;
use crate::bsdf::{bsdf_sample, BsdfSample};
use crate::bvh::{intersect_scene, Hit};
use crate::geometry::ray::spawn_ray;
use crate::geometry::Ray;
use crate::integrator::surface::surface_hit;
use crate::layout::tags;
use crate::scene_data::SceneData;

/// Entries of a medium stack.
pub const MEDIA_STACK: usize = 4;
const _: () = assert!(MEDIA_STACK == 4, "the WGSL twin holds the stack in a vec4<u32>");
/// Skipped surfaces one trace walks through before it gives up (the ray
/// then ends there, as if absorbed).
pub const MAX_SKIPPED: u32 = 32;

/// The dielectrics a ray is inside, first entered first; `tags::NONE`
/// marks the free slots, which all follow the used ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MediumStack(pub [u32; MEDIA_STACK]);

impl MediumStack {
    pub const EMPTY: Self = Self([tags::NONE; MEDIA_STACK]);
}

impl Default for MediumStack {
    fn default() -> Self {
        Self::EMPTY
    }
}

/// Whether the scene runs the medium code: a dielectric with a medium, an
/// index-matched dielectric, or a medium around the camera.
pub fn scene_has_media(scene: &SceneData) -> bool {
    scene_has_fog(scene) || scene_has_clear_media(scene)
}

/// Whether a medium of the scene scatters (the path tracer then samples
/// free flights; `HAS_FOG`).
pub fn scene_has_fog(scene: &SceneData) -> bool {
    scene.media.iter().any(|m| Vec3::from(m.scattering).max_element() > 0.0)
}

fn scene_has_clear_media(scene: &SceneData) -> bool {
    scene.frame.camera_medium != tags::NONE || scene.materials.iter().any(|m| m.kind == tags::MATERIAL_DIELECTRIC && (m.medium != tags::NONE || m.params[0] == m.params[1]))
}

/// The entry that fills the space (highest priority, latest among equals),
/// or `tags::NONE`.
pub fn stack_top(scene: &SceneData, s: &MediumStack) -> u32 {
    let mut best = tags::NONE;
    let mut best_priority = i32::MIN;
    for &e in &s.0 {
        if e != tags::NONE {
            let p = scene.materials[e as usize].priority;
            if p >= best_priority {
                best = e;
                best_priority = p;
            }
        }
    }
    best
}

/// Enters dielectric `m` (dropped when the stack is full).
pub fn stack_push(s: &mut MediumStack, m: u32) {
    for e in s.0.iter_mut() {
        if *e == tags::NONE {
            *e = m;
            return;
        }
    }
}

/// Leaves dielectric `m`: its latest entry goes, the later ones move down.
pub fn stack_remove(s: &mut MediumStack, m: u32) {
    let mut k = MEDIA_STACK;
    for (i, &e) in s.0.iter().enumerate() {
        if e == m {
            k = i;
        }
    }
    if k == MEDIA_STACK {
        return;
    }
    for i in k..MEDIA_STACK - 1 {
        s.0[i] = s.0[i + 1];
    }
    s.0[MEDIA_STACK - 1] = tags::NONE;
}

/// The medium filling the space the stack describes (`tags::NONE`: vacuum).
pub fn current_medium(scene: &SceneData, s: &MediumStack) -> u32 {
    let top = stack_top(scene, s);
    if top == tags::NONE {
        scene.frame.camera_medium
    } else {
        scene.materials[top as usize].medium
    }
}

/// The extinction σt = σa + σs of `medium` (zero for vacuum).
pub fn extinction(scene: &SceneData, medium: u32) -> Vec3 {
    if medium == tags::NONE {
        return Vec3::ZERO;
    }
    let m = &scene.media[medium as usize];
    Vec3::from(m.absorption) + Vec3::from(m.scattering)
}

/// Whether `medium` scatters (σs above 0 in some channel).
pub fn scatters(scene: &SceneData, medium: u32) -> bool {
    medium != tags::NONE && Vec3::from(scene.media[medium as usize].scattering).max_element() > 0.0
}

fn exp3(x: Vec3) -> Vec3 {
    Vec3::new(x.x.exp(), x.y.exp(), x.z.exp())
}

/// Beer's law: the transmittance exp(−σt·t) of `t` through `medium`.
pub fn medium_transmittance(scene: &SceneData, medium: u32, t: f32) -> Vec3 {
    if medium == tags::NONE {
        return Vec3::ONE;
    }
    exp3(-(extinction(scene, medium) * t))
}

/// What a ray meets at a dielectric surface of material `m`, arriving on
/// the geometric normal's side when `front`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MediumCrossing {
    /// A false or index-matched interface: no surface at all.
    pub skip: bool,
    /// Index on the arriving side and on the far side.
    pub eta_i: f32,
    pub eta_t: f32,
}

pub fn crossing(scene: &SceneData, s: &MediumStack, m: u32, front: bool) -> MediumCrossing {
    let mat = &scene.materials[m as usize];
    let top = stack_top(scene, s);
    let ior_of = |e: u32| if e == tags::NONE { mat.params[1] } else { scene.materials[e as usize].params[0] };
    if front {
        if top != tags::NONE && scene.materials[top as usize].priority > mat.priority {
            return MediumCrossing { skip: true, eta_i: 1.0, eta_t: 1.0 };
        }
        let (eta_i, eta_t) = (ior_of(top), mat.params[0]);
        return MediumCrossing { skip: eta_i == eta_t, eta_i, eta_t };
    }
    if top != m {
        return MediumCrossing { skip: true, eta_i: 1.0, eta_t: 1.0 };
    }
    let mut rest = *s;
    stack_remove(&mut rest, m);
    let (eta_i, eta_t) = (mat.params[0], ior_of(stack_top(scene, &rest)));
    MediumCrossing { skip: eta_i == eta_t, eta_i, eta_t }
}

/// The stack after the ray passes through dielectric `m` (entering when
/// `front`).
pub fn stack_cross(s: &mut MediumStack, m: u32, front: bool) {
    if front {
        stack_push(s, m);
    } else {
        stack_remove(s, m);
    }
}

/// The surface `hit` of ray `r` and the side it is met from (true: the
/// geometric normal's) when it is a skipped interface for `stack` (a false
/// or index-matched dielectric); `None` for a real surface. The
/// primitive's material is looked at first, so a real surface costs no
/// surface evaluation here (its caller makes its own).
pub fn skipped_surface(scene: &SceneData, stack: &MediumStack, hit: &Hit, r: &Ray) -> Option<(crate::integrator::surface::SurfaceHit, bool)> {
    let ntri = scene.triangles.len() as u32;
    let material = if hit.prim < ntri { scene.triangles[hit.prim as usize].material } else { scene.spheres[(hit.prim - ntri) as usize].material };
    if scene.materials[material as usize].kind != tags::MATERIAL_DIELECTRIC {
        return None;
    }
    let s = surface_hit(scene, hit, r.origin, r.dir);
    let front = s.n.dot(r.dir) < 0.0;
    crossing(scene, stack, s.material, front).skip.then_some((s, front))
}

/// BSDF sampling at a real surface (material `mi`, `m` as evaluated
/// there) in a scene with media:
/// a dielectric's two indices come from the stack ([`crossing`]), and a
/// refraction through it updates the stack ([`stack_cross`]). `n` is the
/// geometric normal turned towards `wo`, `ns` the shading normal on its
/// side.
#[allow(clippy::too_many_arguments)]
pub fn sample_in_media(scene: &SceneData, stack: &mut MediumStack, mi: u32, m: &crate::layout::Material, ns: Vec3, n: Vec3, dpdu: Vec3, wo: Vec3, front: bool, radiance: bool, u: f32, v: f32) -> BsdfSample {
    if m.kind != tags::MATERIAL_DIELECTRIC {
        return bsdf_sample(m, ns, dpdu, wo, front, radiance, u, v);
    }
    let c = crossing(scene, stack, mi, front);
    let bs = dielectric_sample_eta(ns, wo, c.eta_i, c.eta_t, radiance, u);
    if bs.pdf > 0.0 && bs.wi.dot(n) < 0.0 {
        stack_cross(stack, mi, front);
    }
    bs
}

/// What [`trace_media`] found: the next real surface (or a miss), the
/// weight of the way there, the rays cast, and a scattering event before
/// the surface when one was sampled.
#[derive(Clone, Copy, Debug)]
pub struct MediaHit {
    /// The surface; `t` is its distance from the ray's origin.
    pub hit: Hit,
    /// Transmittance (or, with free-flight sampling, transmittance over
    /// the sampling pdf; at a scattering event σs·T/pdf).
    pub tr: Vec3,
    pub rays: u32,
    /// A scattering event: its point and medium, before `hit`.
    pub scatter: Option<(Vec3, u32)>,
}

/// The next real surface along `ray` and the weight of the way there:
/// skips false and index-matched interfaces (updating `stack`),
/// attenuating by each medium on the way. A miss has the transmittance of
/// an unbounded distance (0 in an absorbing medium). After [`MAX_SKIPPED`]
/// skipped surfaces the ray ends (a miss of weight 0).
///
/// With `sample` = (u_channel, u_distance) the distance to a scattering
/// event is sampled through scattering media (free flight; absorbing-only
/// media stay analytic): a channel c is picked uniformly, the event lies
/// where the optical depth in c reaches −ln(1 − u); the pdf is the mean
/// over the three channels of each one's (spectral MIS, one-sample,
/// balance heuristic), so the weight is σs·T/mean(σt·T) at an event and
/// T/mean(T) at the surface, unbiased for any chromatic σt.
pub fn trace_media(scene: &SceneData, ray: &Ray, stack: &mut MediumStack, sample: Option<(f32, f32)>) -> MediaHit {
    let mut r = *ray;
    let mut tr = Vec3::ONE;
    let mut dist = 0.0;
    // Free flight: the channel, the optical depth left in it, and the
    // optical depth of the sampled segments so far (per channel).
    let (c, mut budget) = match sample {
        Some((uc, ud)) => (((uc * 3.0) as usize).min(2), -(1.0 - ud).ln()),
        None => (0, f32::INFINITY),
    };
    let mut tau = Vec3::ZERO;
    let free_flight = |tau: Vec3| {
        let t = exp3(-tau);
        let pdf = (t.x + t.y + t.z) / 3.0;
        if pdf > 0.0 { t / pdf } else { Vec3::ZERO }
    };
    for k in 0..=MAX_SKIPPED {
        let hit = intersect_scene(scene, &r, f32::MAX);
        let medium = current_medium(scene, stack);
        let len = if hit.prim == tags::NONE { f32::MAX } else { hit.t };
        if sample.is_some() && scatters(scene, medium) {
            let st = extinction(scene, medium);
            if st[c] * len > budget {
                let t = budget / st[c];
                let at = exp3(-(tau + st * t));
                let pdf = (st * at).dot(Vec3::ONE) / 3.0;
                let sigma_s = Vec3::from(scene.media[medium as usize].scattering);
                let w = if pdf > 0.0 { sigma_s * at / pdf } else { Vec3::ZERO };
                return MediaHit { hit: Hit::miss(dist + t), tr: tr * w, rays: k + 1, scatter: Some((r.origin + r.dir * t, medium)) };
            }
            budget -= st[c] * len;
            tau += st * len;
        } else {
            tr *= medium_transmittance(scene, medium, len);
        }
        if hit.prim == tags::NONE {
            let w = if sample.is_some() { free_flight(tau) } else { Vec3::ONE };
            return MediaHit { hit, tr: tr * w, rays: k + 1, scatter: None };
        }
        let Some((s, front)) = skipped_surface(scene, stack, &hit, &r) else {
            let w = if sample.is_some() { free_flight(tau) } else { Vec3::ONE };
            return MediaHit { hit: Hit { t: dist + hit.t, ..hit }, tr: tr * w, rays: k + 1, scatter: None };
        };
        stack_cross(stack, s.material, front);
        dist += hit.t;
        r = spawn_ray(s.p, s.n, r.dir, scene.frame.cam_pos[3]);
    }
    MediaHit { hit: Hit::miss(f32::MAX), tr: Vec3::ZERO, rays: MAX_SKIPPED + 1, scatter: None }
}

/// The transmittance of a shadow ray from inside `stack` up to `tmax`:
/// 0 when a real surface blocks it, else the media's along the way
/// (through skipped interfaces). Also returns the rays cast.
pub fn shadow_transmittance(scene: &SceneData, ray: &Ray, tmax: f32, stack: &MediumStack) -> (Vec3, u32) {
    let mut s = *stack;
    let mut r = *ray;
    let mut tr = Vec3::ONE;
    let mut left = tmax;
    for k in 0..=MAX_SKIPPED {
        let hit = intersect_scene(scene, &r, left);
        let medium = current_medium(scene, &s);
        if hit.prim == tags::NONE {
            return (tr * medium_transmittance(scene, medium, left), k + 1);
        }
        let Some((sh, front)) = skipped_surface(scene, &s, &hit, &r) else {
            return (Vec3::ZERO, k + 1);
        };
        tr *= medium_transmittance(scene, medium, hit.t);
        stack_cross(&mut s, sh.material, front);
        let next = spawn_ray(sh.p, sh.n, r.dir, scene.frame.cam_pos[3]);
        left -= hit.t + (next.origin - sh.p).dot(r.dir);
        if left <= 0.0 {
            return (tr, k + 1);
        }
        r = next;
    }
    (Vec3::ZERO, MAX_SKIPPED + 1)
}
