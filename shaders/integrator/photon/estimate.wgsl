// Density estimates and irradiance records, twin of
// src/integrator/photon/estimate.rs (box kernel for the global map, cone
// filter for caustics, normal test; records after Christensen 1999).
#import integrator/photon/grid.wgsl
#import shared/sampling.wgsl

// Irradiance from grid gi at x (normal n), radius r: box kernel, or Jensen's
// cone filter (k = 1) when `cone`; `plane`: only photons near the tangent
// plane count (photon_counts).
fn irradiance_kernel(gi: u32, x: vec3<f32>, n: vec3<f32>, r: f32, cone: bool, plane: bool) -> vec3<f32> {
    let g = params.grids[gi];
    let bk = grid_buckets(g, grid_cells(g, x, r));
    let r2 = r * r;
    var sum = vec3<f32>(0.0);
    for (var c = 0u; c < 8u; c++) {
        let b = bucket_at(bk, c);
        if (b == NONE) {
            continue;
        }
        let range = bucket_range(g, b);
        for (var k = range.x; k < range.y; k++) {
            let d = photon_pos(grid_items[g.item_off + k].a) - x;
            let d2 = dot(d, d);
            if (d2 < r2) {
                let p = photon(grid_items[g.item_off + k]);
                if (photon_counts(p, x, n, r, plane)) {
                    sum += p.power * select(1.0, 1.0 - sqrt(d2) / r, cone);
                }
            }
        }
    }
    return sum * (select(1.0, 3.0, cone) / (PI * r * r));
}

// A photon counts at x (normal n) for radius r: normals agree and, for
// adaptive caustic lookups (plane), it lies near the tangent plane.
fn photon_counts(p: Photon, x: vec3<f32>, n: vec3<f32>, r: f32, plane: bool) -> bool {
    return dot(n, p.normal) >= NORMAL_COS && (!plane || abs(dot(p.pos - x, n)) <= CAUSTIC_PLANE * r);
}

fn irradiance_box(gi: u32, x: vec3<f32>, n: vec3<f32>, r: f32) -> vec3<f32> {
    return irradiance_kernel(gi, x, n, r, false, false);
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
    return irradiance_kernel(gi, x, n, r, true, false);
}

// The photons of an adaptive caustic lookup at x within the map's radius
// rc (normal and plane tests): their count, and their cone filter's sum at
// rc in irradiance_kernel's order (not normalised). Twin of estimate.rs.
struct CausticCount {
    sum: vec3<f32>,
    count: u32,
}

fn caustic_count(x: vec3<f32>, n: vec3<f32>, rc: f32) -> CausticCount {
    let g = params.grids[GRID_CAUSTIC];
    let bk = grid_buckets(g, grid_cells(g, x, rc));
    let r2 = rc * rc;
    var out = CausticCount(vec3<f32>(0.0), 0u);
    for (var c = 0u; c < 8u; c++) {
        let b = bucket_at(bk, c);
        if (b == NONE) {
            continue;
        }
        let range = bucket_range(g, b);
        for (var i = range.x; i < range.y; i++) {
            let d = photon_pos(grid_items[g.item_off + i].a) - x;
            let d2 = dot(d, d);
            if (d2 < r2) {
                let p = photon(grid_items[g.item_off + i]);
                if (photon_counts(p, x, n, rc, true)) {
                    out.count += 1u;
                    out.sum += p.power * (1.0 - sqrt(d2) / rc);
                }
            }
        }
    }
    return out;
}

// rc*sqrt(k/count) in [rc/8, rc]: rc where count <= k.
fn adaptive_radius(rc: f32, k: u32, count: u32) -> f32 {
    if (count <= k) {
        return rc;
    }
    return max(rc * sqrt(f32(k) / f32(count)), rc * CAUSTIC_MIN_RADIUS);
}

// The caustic lookup radius at x: rc, or with k > 0 rc*sqrt(k/n) for the n
// counting photons within rc, in [rc/8, rc] (twin of estimate.rs).
fn caustic_radius(x: vec3<f32>, n: vec3<f32>, rc: f32, k: u32) -> f32 {
    if (k == 0u) {
        return rc;
    }
    return adaptive_radius(rc, k, caustic_count(x, n, rc).count);
}

// The count that chooses the adaptive radius also sums the estimate at rc,
// the answer where the radius stays rc: only denser spots search a second
// time.
fn caustic_irradiance(x: vec3<f32>, n: vec3<f32>, rc: f32, k: u32) -> vec3<f32> {
    if (k == 0u) {
        return irradiance_kernel(GRID_CAUSTIC, x, n, rc, true, false);
    }
    let cc = caustic_count(x, n, rc);
    if (cc.count <= k) {
        return cc.sum * (3.0 / (PI * rc * rc));
    }
    return irradiance_kernel(GRID_CAUSTIC, x, n, adaptive_radius(rc, k, cc.count), true, true);
}
#endif

fn carries_record(seed: u32, pass_index: u32, id: u32, fraction: f32) -> bool {
    return rng_f32(rng_key(seed ^ STREAM_RECORD, id, pass_index), 0u) < fraction;
}

fn cached_irradiance(x: vec3<f32>, n: vec3<f32>, r: f32) -> vec3<f32> {
    let g = params.grids[GRID_RECORDS];
    let bk = grid_buckets(g, grid_cells(g, x, r));
    var best = F32_MAX;
    var e = vec3<f32>(0.0);
    for (var c = 0u; c < 8u; c++) {
        let b = bucket_at(bk, c);
        if (b == NONE) {
            continue;
        }
        let range = bucket_range(g, b);
        for (var k = range.x; k < range.y; k++) {
            let d = photon_pos(grid_items[g.item_off + k].a) - x;
            let d2 = dot(d, d);
            if (d2 < r * r && d2 < best) {
                let rec = photon(grid_items[g.item_off + k]);
                if (dot(n, rec.normal) >= NORMAL_COS) {
                    best = d2;
                    e = rec.power;
                }
            }
        }
    }
    if (best < F32_MAX) {
        return e;
    }
    return irradiance_both(x, n, r);
}
