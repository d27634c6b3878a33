// Photon hash grid lookups, twin of src/integrator/photon/grid.rs: a cell is
// floor(p * inv_cell), hashed into one of mask + 1 buckets; a lookup of
// radius r (cells 2.002 r wide) visits the at most 8 cells it touches, each
// bucket once.
#import integrator/photon/bindings.wgsl
#import shared/rng.wgsl

fn cell_of(p: vec3<f32>, inv_cell: f32) -> vec3<i32> {
    return vec3<i32>(floor(p * inv_cell));
}

fn cell_bucket(c: vec3<i32>, mask: u32) -> u32 {
    return pcg_hash(u32(c.x) + pcg_hash(u32(c.y) + pcg_hash(u32(c.z)))) & mask;
}

// The cells a lookup sphere of radius r around x touches: the corner cell
// `lo` and the span (0 or 1 per axis). Cell c = dx + 2 dy + 4 dz, c < 8.
struct Cells {
    lo: vec3<i32>,
    span: vec3<i32>,
}

fn grid_cells(g: GridRange, x: vec3<f32>, r: f32) -> Cells {
    let lo = cell_of(x - vec3<f32>(r), g.inv_cell);
    let hi = cell_of(x + vec3<f32>(r), g.inv_cell);
    return Cells(lo, min(hi - lo, vec3<i32>(1)));
}

fn cell_offset(c: u32) -> vec3<i32> {
    return vec3<i32>(i32(c & 1u), i32((c >> 1u) & 1u), i32((c >> 2u) & 1u));
}

// The bucket of cell c, or NONE when c is outside the span or its bucket
// was already visited by an earlier cell (no private arrays: recomputing a
// few hashes is cheaper than dynamically indexed local memory).
fn cell_bucket_at(g: GridRange, cells: Cells, c: u32) -> u32 {
    let o = cell_offset(c);
    if (any(o > cells.span)) {
        return NONE;
    }
    let b = cell_bucket(cells.lo + o, g.mask);
    for (var e = 0u; e < c; e++) {
        let oe = cell_offset(e);
        if (all(oe <= cells.span) && cell_bucket(cells.lo + oe, g.mask) == b) {
            return NONE;
        }
    }
    return b;
}

// Items of bucket b of grid g: grid_items[item_off + range.x .. item_off + range.y].
fn bucket_range(g: GridRange, b: u32) -> vec2<u32> {
    return vec2<u32>(grid_start[g.start_off + b], grid_start[g.start_off + b + 1u]);
}
