// The photon passes' bindings after the scene's (src/gpu/photon_buffers.rs
// creates them in this order). One layout and one bind group serve every
// photon kernel; each declares the bindings it uses.
#import shared/bindings.wgsl

// A uniform, not a storage buffer: llvmpipe reads a uniform member with one
// scalar load, a storage one with a loop over the SIMD lanes.
@group(0) @binding(8) var<uniform> params: PhotonParams;
// The photon arrays hold PhotonWords (shared/types.wgsl): a photon is three
// vector loads or stores, which llvmpipe does in three loops over the SIMD
// lanes instead of six; photon() and words() convert.
// [0] caustic photons stored, [1] global photons stored, [2] photon rays.
@group(0) @binding(9) var<storage, read_write> counters: array<atomic<u32>>;
@group(0) @binding(10) var<storage, read_write> raw_caustic: array<PhotonWords>;
@group(0) @binding(11) var<storage, read_write> raw_global: array<PhotonWords>;
// Every grid's bucket starts and items, at the offsets of params.grids.
@group(0) @binding(12) var<storage, read_write> grid_start: array<u32>;
@group(0) @binding(13) var<storage, read_write> grid_items: array<PhotonWords>;
// One slot per global photon in grid order (id = NONE: no record).
@group(0) @binding(14) var<storage, read_write> records: array<PhotonWords>;
@group(0) @binding(15) var<storage, read_write> film: array<vec4<f32>>;
// Grid-build scratch: each item's bucket, per-bucket counts and cursors,
// the bucket-ordered item indices and their ids, block sums of the scan.
@group(0) @binding(16) var<storage, read_write> scratch_bucket: array<u32>;
@group(0) @binding(17) var<storage, read_write> scratch_count: array<atomic<u32>>;
@group(0) @binding(18) var<storage, read_write> scratch_idx: array<u32>;
// (The keys four to an element: grid_rank reads a bucket's keys with a
// quarter of the loads; key_at and set_key address them one by one.)
@group(0) @binding(19) var<storage, read_write> scratch_key: array<vec4<u32>>;
@group(0) @binding(20) var<storage, read_write> block_sums: array<u32>;
// Each item's cursor in its bucket (grid_count to grid_place).
@group(0) @binding(21) var<storage, read_write> scratch_cursor: array<u32>;
