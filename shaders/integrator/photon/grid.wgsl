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

// The distinct buckets a lookup sphere touches.
struct Cells {
    bucket: array<u32, 8>,
    count: u32,
}

fn grid_cells(g: GridRange, x: vec3<f32>, r: f32) -> Cells {
    var cells: Cells;
    cells.count = 0u;
    let lo = cell_of(x - vec3<f32>(r), g.inv_cell);
    let hi = cell_of(x + vec3<f32>(r), g.inv_cell);
    let span = min(hi - lo, vec3<i32>(1));
    for (var dz = 0; dz <= span.z; dz++) {
        for (var dy = 0; dy <= span.y; dy++) {
            for (var dx = 0; dx <= span.x; dx++) {
                let b = cell_bucket(lo + vec3<i32>(dx, dy, dz), g.mask);
                var seen = false;
                for (var k = 0u; k < cells.count; k++) {
                    seen = seen || cells.bucket[k] == b;
                }
                if (!seen) {
                    cells.bucket[cells.count] = b;
                    cells.count++;
                }
            }
        }
    }
    return cells;
}

// Items of bucket b of grid g: grid_items[item_off + range.x .. item_off + range.y].
fn bucket_range(g: GridRange, b: u32) -> vec2<u32> {
    return vec2<u32>(grid_start[g.start_off + b], grid_start[g.start_off + b + 1u]);
}
