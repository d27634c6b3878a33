// Density estimates and irradiance records, twin of
// src/integrator/photon/estimate.rs (box kernel for the global map, cone
// filter for caustics, normal test; records after Christensen 1999).
#import integrator/photon/grid.wgsl
#import shared/sampling.wgsl

// How a lookup of radius r weights its photons (twin of estimate::Filter):
// the box kernel, Jensen's cone filter (k = 1), or every caustic photon's
// cone at its own radius (caustic_neighbours = k > 0, adaptive_weight).
const FILTER_BOX: u32 = 0u;
const FILTER_CONE: u32 = 1u;
const FILTER_ADAPTIVE: u32 = 2u;

// Photon p's weight at x (normal n, squared distance d2 < r^2), not
// normalised; 0 where it does not count.
fn filter_weight(p: Photon, x: vec3<f32>, n: vec3<f32>, d2: f32, r: f32, filt: u32) -> f32 {
#ifdef HAS_CAUSTICS
    if (filt == FILTER_ADAPTIVE) {
        return adaptive_weight(p, x, n, d2, r, params.caustic_k);
    }
#endif
    if (!photon_counts(p, x, n, r, false)) {
        return 0.0;
    }
    return select(1.0, 1.0 - sqrt(d2) / r, filt == FILTER_CONE);
}

// What the sum of weighted fluxes is multiplied by.
fn filter_norm(r: f32, filt: u32) -> f32 {
    if (filt == FILTER_ADAPTIVE) {
        return 3.0 / PI;
    }
    return select(1.0, 3.0, filt == FILTER_CONE) / (PI * r * r);
}

// Irradiance from grid gi at x (normal n), radius r, by `filt`.
fn irradiance_kernel(gi: u32, x: vec3<f32>, n: vec3<f32>, r: f32, filt: u32) -> vec3<f32> {
    let g = params.grids[gi];
    let run = lookup_run(g, x, r);
    let r2 = r * r;
    var sum = vec3<f32>(0.0);
    for (var j = 0u; j < run.len; j++) {
        let k = run_item(run, j);
        let d = photon_pos(grid_items[k].a) - x;
        let d2 = dot(d, d);
        if (d2 < r2) {
            let p = photon(grid_items[k]);
            let w = filter_weight(p, x, n, d2, r, filt);
            if (w > 0.0) {
                sum += p.power * w;
            }
        }
    }
    return sum * filter_norm(r, filt);
}

// A photon counts at x (normal n) for radius r: normals agree and, for
// adaptive caustic lookups (plane), it lies near the tangent plane.
fn photon_counts(p: Photon, x: vec3<f32>, n: vec3<f32>, r: f32, plane: bool) -> bool {
    return dot(n, p.normal) >= NORMAL_COS && (!plane || abs(dot(p.pos - x, n)) <= CAUSTIC_PLANE * r);
}

fn irradiance_box(gi: u32, x: vec3<f32>, n: vec3<f32>, r: f32) -> vec3<f32> {
    return irradiance_kernel(gi, x, n, r, FILTER_BOX);
}

// Global map at r plus caustic map at its own radius (where the scene can
// have caustics): no lookup is wider than its grid's cells allow.
fn irradiance_both(x: vec3<f32>, n: vec3<f32>, r: f32) -> vec3<f32> {
#ifdef HAS_CAUSTICS
    return irradiance_box(GRID_GLOBAL, x, n, r) + irradiance_box(GRID_CAUSTIC, x, n, params.caustic_radius);
#else
    return irradiance_box(GRID_GLOBAL, x, n, r);
#endif
}

#ifdef HAS_CAUSTICS
fn irradiance_cone(gi: u32, x: vec3<f32>, n: vec3<f32>, r: f32) -> vec3<f32> {
    return irradiance_kernel(gi, x, n, r, FILTER_CONE);
}

// Caustic photons within rc of x (normal n) that count there with the
// plane test at rc: a photon's neighbour count, itself included. Twin of
// estimate.rs.
fn caustic_count(x: vec3<f32>, n: vec3<f32>, rc: f32) -> u32 {
    let g = params.grids[GRID_CAUSTIC];
    let run = lookup_run(g, x, rc);
    let r2 = rc * rc;
    var count = 0u;
    for (var j = 0u; j < run.len; j++) {
        let i = run_item(run, j);
        let d = photon_pos(grid_items[i].a) - x;
        if (dot(d, d) < r2 && photon_counts(photon(grid_items[i]), x, n, rc, true)) {
            count += 1u;
        }
    }
    return count;
}

// A caustic photon's own radius: rc*sqrt(k/count) in [rc/16, rc], rc where
// count <= k.
fn photon_radius(rc: f32, k: u32, count: u32) -> f32 {
    if (count <= k) {
        return rc;
    }
    return max(rc * sqrt(f32(k) / f32(count)), rc * CAUSTIC_MIN_RADIUS);
}

// Caustic photon p's cone filter at x (normal n, squared distance d2) with
// its own radius, not normalised: (1 - d/rp)/rp^2 where it counts (normal
// test, plane test at rp), else 0.
fn adaptive_weight(p: Photon, x: vec3<f32>, n: vec3<f32>, d2: f32, rc: f32, k: u32) -> f32 {
    let r = photon_radius(rc, k, p.neighbours);
    if (d2 >= r * r || !photon_counts(p, x, n, r, true)) {
        return 0.0;
    }
    return (1.0 - sqrt(d2) / r) / (r * r);
}

// Caustic irradiance at x: the cone filter at rc (k = 0), or the
// sample-point estimate, each photon within rc at its own radius:
// sum of power (1 - d/rp) 3/(pi rp^2).
fn caustic_irradiance(x: vec3<f32>, n: vec3<f32>, rc: f32, k: u32) -> vec3<f32> {
    return irradiance_kernel(GRID_CAUSTIC, x, n, rc, caustic_filter(k));
}

// The caustic map's filter: the cone at its radius (k = 0), else each
// photon's own.
fn caustic_filter(k: u32) -> u32 {
    return select(FILTER_ADAPTIVE, FILTER_CONE, k == 0u);
}
#endif

fn carries_record(seed: u32, pass_index: u32, id: u32, fraction: f32) -> bool {
    return rng_f32(rng_key(seed ^ STREAM_RECORD, id, pass_index), 0u) < fraction;
}

fn cached_irradiance(x: vec3<f32>, n: vec3<f32>, r: f32) -> vec3<f32> {
    let g = params.grids[GRID_RECORDS];
    let run = lookup_run(g, x, r);
    var best = F32_MAX;
    var e = vec3<f32>(0.0);
    for (var j = 0u; j < run.len; j++) {
        let k = run_item(run, j);
        let d = photon_pos(grid_items[k].a) - x;
        let d2 = dot(d, d);
        if (d2 < r * r && d2 < best) {
            let rec = photon(grid_items[k]);
            if (dot(n, rec.normal) >= NORMAL_COS) {
                best = d2;
                e = rec.power;
            }
        }
    }
    if (best < F32_MAX) {
        return e;
    }
    return irradiance_both(x, n, r);
}
