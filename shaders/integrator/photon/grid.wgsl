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

// The buckets of a lookup's cells, each once: the bucket of cell c
// (c < 4: lo[c], else hi[c - 4]), NONE where c is outside the span or an
// earlier cell has the same bucket (the `seen` list of the CPU's
// PhotonGrid::for_each_near). Eight hashes a lookup, held in registers
// (no private array: llvmpipe indexes one lane by lane).
struct Buckets {
    lo: vec4<u32>,
    hi: vec4<u32>,
}

fn cell_bucket_raw(g: GridRange, cells: Cells, c: u32) -> u32 {
    let o = cell_offset(c);
    if (any(o > cells.span)) {
        return NONE;
    }
    return cell_bucket(cells.lo + o, g.mask);
}

fn grid_buckets(g: GridRange, cells: Cells) -> Buckets {
    let b0 = cell_bucket_raw(g, cells, 0u);
    let b1 = cell_bucket_raw(g, cells, 1u);
    let b2 = cell_bucket_raw(g, cells, 2u);
    let b3 = cell_bucket_raw(g, cells, 3u);
    let b4 = cell_bucket_raw(g, cells, 4u);
    let b5 = cell_bucket_raw(g, cells, 5u);
    let b6 = cell_bucket_raw(g, cells, 6u);
    let b7 = cell_bucket_raw(g, cells, 7u);
    // A bucket is never NONE, so an outside cell's NONE never drops one.
    let lo = vec4<u32>(b0, b1, b2, b3);
    var out: Buckets;
    out.lo = vec4<u32>(b0, select(b1, NONE, b1 == b0), select(b2, NONE, b2 == b0 || b2 == b1), select(b3, NONE, b3 == b0 || b3 == b1 || b3 == b2));
    out.hi = vec4<u32>(
        select(b4, NONE, any(lo == vec4<u32>(b4))),
        select(b5, NONE, any(lo == vec4<u32>(b5)) || b5 == b4),
        select(b6, NONE, any(lo == vec4<u32>(b6)) || b6 == b4 || b6 == b5),
        select(b7, NONE, any(lo == vec4<u32>(b7)) || b7 == b4 || b7 == b5 || b7 == b6),
    );
    return out;
}

// Cell c's entry of grid_buckets (by selects: c is the loop's counter, the
// same in every lane).
fn bucket_at(bk: Buckets, c: u32) -> u32 {
    let v = select(bk.lo, bk.hi, c >= 4u);
    let i = c & 3u;
    return select(select(v.x, v.y, i == 1u), select(v.z, v.w, i == 3u), i >= 2u);
}

// Items of bucket b of grid g: grid_items[item_off + range.x .. item_off + range.y].
fn bucket_range(g: GridRange, b: u32) -> vec2<u32> {
    return vec2<u32>(grid_start[g.start_off + b], grid_start[g.start_off + b + 1u]);
}
