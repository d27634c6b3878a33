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

// (A select, not a branch, like cell_items.)
fn cell_bucket_raw(g: GridRange, cells: Cells, c: u32) -> u32 {
    let o = cell_offset(c);
    return select(cell_bucket(cells.lo + o, g.mask), NONE, any(o > cells.span));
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

// Cell c's entry of grid_buckets (or of any Buckets), by selects: c may
// differ between the lanes of a SIMD group (run_item), and a private array
// indexed per lane would be read lane by lane.
fn bucket_at(bk: Buckets, c: u32) -> u32 {
    let v = select(bk.lo, bk.hi, c >= 4u);
    let i = c & 3u;
    return select(select(v.x, v.y, i == 1u), select(v.z, v.w, i == 3u), i >= 2u);
}

// Items of bucket b of grid g: grid_items[item_off + range.x .. item_off + range.y].
fn bucket_range(g: GridRange, b: u32) -> vec2<u32> {
    return vec2<u32>(grid_start[g.start_off + b], grid_start[g.start_off + b + 1u]);
}

// A lookup's items as one run: its buckets' items in cell order, each
// bucket's in grid order, so item j of the run is the j-th item that the
// loop over cells and then items (the CPU's PhotonGrid::for_each_near)
// visits, and every sum keeps its bits. A scan is then one loop, not eight:
// a SIMD group takes as many turns as its longest run, where the loop per
// cell took as many as its fullest bucket in every cell (on llvmpipe every
// lane turns as often as the group's busiest; docs/performance.md,
// fourteenth session: the lavapipe gather about 10 % faster).
struct ItemRun {
    // Cell c's items are run items ends[c - 1] .. ends[c] (ends[-1] = 0).
    ends: Buckets,
    // Run item j of cell c is grid_items[base[c] + j].
    base: Buckets,
    len: u32,
}

// Bucket b's items as indices into grid_items, none for NONE (bucket 0's
// range read and dropped: a select, not a branch).
fn cell_items(g: GridRange, b: u32) -> vec2<u32> {
    let range = bucket_range(g, select(b, 0u, b == NONE)) + vec2<u32>(g.item_off);
    return select(range, vec2<u32>(0u), b == NONE);
}

// The run of the buckets bk of grid g.
fn item_run(g: GridRange, bk: Buckets) -> ItemRun {
    let r0 = cell_items(g, bk.lo.x);
    let r1 = cell_items(g, bk.lo.y);
    let r2 = cell_items(g, bk.lo.z);
    let r3 = cell_items(g, bk.lo.w);
    let r4 = cell_items(g, bk.hi.x);
    let r5 = cell_items(g, bk.hi.y);
    let r6 = cell_items(g, bk.hi.z);
    let r7 = cell_items(g, bk.hi.w);
    let first_lo = vec4<u32>(r0.x, r1.x, r2.x, r3.x);
    let first_hi = vec4<u32>(r4.x, r5.x, r6.x, r7.x);
    let n_lo = vec4<u32>(r0.y, r1.y, r2.y, r3.y) - first_lo;
    let n_hi = vec4<u32>(r4.y, r5.y, r6.y, r7.y) - first_hi;
    let ends_lo = vec4<u32>(n_lo.x, n_lo.x + n_lo.y, n_lo.x + n_lo.y + n_lo.z, n_lo.x + n_lo.y + n_lo.z + n_lo.w);
    let ends_hi = vec4<u32>(ends_lo.w) + vec4<u32>(n_hi.x, n_hi.x + n_hi.y, n_hi.x + n_hi.y + n_hi.z, n_hi.x + n_hi.y + n_hi.z + n_hi.w);
    // A cell's first item less the run items before it (wrapping).
    let base = Buckets(first_lo - (ends_lo - n_lo), first_hi - (ends_hi - n_hi));
    return ItemRun(Buckets(ends_lo, ends_hi), base, ends_hi.w);
}

// The run of a lookup of radius r at x in grid g.
fn lookup_run(g: GridRange, x: vec3<f32>, r: f32) -> ItemRun {
    return item_run(g, grid_buckets(g, grid_cells(g, x, r)));
}

// The index into grid_items of run item j (j < run.len): its cell is the
// number of cells that end at or before j (compares, no inner loop).
fn run_item(run: ItemRun, j: u32) -> u32 {
    let past = vec4<u32>(j) >= run.ends.lo;
    let past_hi = vec4<u32>(j) >= run.ends.hi;
    let c = dot(select(vec4<u32>(0u), vec4<u32>(1u), past), vec4<u32>(1u)) + dot(select(vec4<u32>(0u), vec4<u32>(1u), past_hi), vec4<u32>(1u));
    return bucket_at(run.base, c) + j;
}
