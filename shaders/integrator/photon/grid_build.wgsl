// Building one photon grid (params.build_grid, from params.build_n source
// items): the GPU side of PhotonGrid::build (src/integrator/photon/grid.rs;
// host steps in src/gpu/photon_grid.rs). A counting sort:
//   grid_clear  - zero the bucket counts
//   grid_count  - each item's bucket; count per bucket (atomic adds commute),
//                 the count before its own add kept as the item's cursor
//   grid_scan_* - exclusive prefix sum of the counts into grid_start
//   grid_place  - an item's slot is its bucket start plus its cursor
//   grid_rank   - each slot's rank by photon id within its bucket (ids are
//                 unique) gives its place: its item is copied there into
//                 grid_items, for buckets of up to RANK_MAX
//   grid_sort   - a larger bucket sorted by one invocation (Shell sort),
//                 its items then copied in that order.
// The cursor order of grid_count depends on thread timing; the sort by id
// removes it, so the grid is the same, bit for bit, on every run.
#import integrator/photon/grid.wgsl

const SCAN_WG: u32 = 256u;
// Buckets each invocation of grid_scan_blocks sums in turn, and so the
// buckets of a scan block (SCAN_BLOCK = SCAN_WG * SCAN_RUN; GridPipelines
// dispatches one workgroup per block). llvmpipe pays for every workgroup
// barrier; a run per invocation pays for them once per 4096 buckets.
const SCAN_RUN: u32 = 16u;
const SCAN_BLOCK: u32 = SCAN_WG * SCAN_RUN;

fn src_item(i: u32) -> PhotonWords {
    switch params.build_grid {
        case GRID_CAUSTIC: {
            return raw_caustic[i];
        }
        case GRID_GLOBAL: {
            return raw_global[i];
        }
        default: {
            return records[i];
        }
    }
}

// Its first word alone (position and id): one vector load where
// src_item() makes three.
fn src_head(i: u32) -> vec4<u32> {
    switch params.build_grid {
        case GRID_CAUSTIC: {
            return raw_caustic[i].a;
        }
        case GRID_GLOBAL: {
            return raw_global[i].a;
        }
        default: {
            return records[i].a;
        }
    }
}

fn build_range() -> GridRange {
    return params.grids[params.build_grid];
}

// The bucket of the cell of an item (its first word) in grid g: the
// `bucket` of PhotonGrid::build.
fn item_bucket(g: GridRange, head: vec4<u32>) -> u32 {
    return cell_bucket(cell_of(photon_pos(head), g.inv_cell), g.mask);
}

fn linear_id(gid: vec3<u32>, groups: vec3<u32>, wg: u32) -> u32 {
    return gid.y * groups.x * wg + gid.x;
}

@compute @workgroup_size(256, 1, 1)
fn grid_clear(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = linear_id(gid, groups, 256u);
    if (b <= build_range().mask) {
        atomicStore(&scratch_count[b], 0u);
    }
}

@compute @workgroup_size(256, 1, 1)
fn grid_count(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = linear_id(gid, groups, 256u);
    if (i >= params.build_n) {
        return;
    }
    let head = src_head(i);
    if (head.w == NONE) {
        scratch_bucket[i] = NONE;
        return;
    }
    let g = build_range();
    let b = item_bucket(g, head);
    scratch_bucket[i] = b;
    scratch_cursor[i] = atomicAdd(&scratch_count[b], 1u);
}

var<workgroup> scan_tmp: array<u32, 256>;

// Inclusive scan of scan_tmp by the workgroup (Hillis-Steele).
fn workgroup_scan(lid: u32) {
    for (var off = 1u; off < SCAN_WG; off *= 2u) {
        workgroupBarrier();
        var v = 0u;
        if (lid >= off) {
            v = scan_tmp[lid - off];
        }
        workgroupBarrier();
        scan_tmp[lid] += v;
    }
    workgroupBarrier();
}

// Per block of SCAN_BLOCK buckets: exclusive prefix within the block, block
// total. Invocation lid sums its run of SCAN_RUN buckets, the workgroup
// scans the runs' sums, and each invocation writes its run's prefixes.
@compute @workgroup_size(256, 1, 1)
fn grid_scan_blocks(@builtin(local_invocation_id) lid3: vec3<u32>, @builtin(workgroup_id) wid3: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let lid = lid3.x;
    let block = wid3.y * groups.x + wid3.x;
    let g = build_range();
    if (block * SCAN_BLOCK > g.mask) {
        return;
    }
    let first = block * SCAN_BLOCK + lid * SCAN_RUN;
    var run = 0u;
    for (var k = 0u; k < SCAN_RUN; k++) {
        if (first + k <= g.mask) {
            run += atomicLoad(&scratch_count[first + k]);
        }
    }
    scan_tmp[lid] = run;
    workgroup_scan(lid);
    var acc = scan_tmp[lid] - run;
    for (var k = 0u; k < SCAN_RUN; k++) {
        if (first + k <= g.mask) {
            let c = atomicLoad(&scratch_count[first + k]);
            grid_start[g.start_off + first + k] = acc;
            acc += c;
        }
    }
    if (lid == SCAN_WG - 1u) {
        block_sums[block] = scan_tmp[lid];
    }
}

// One workgroup: exclusive prefix of the block sums; the grand total ends
// the grid's starts.
@compute @workgroup_size(256, 1, 1)
fn grid_scan_top(@builtin(local_invocation_id) lid3: vec3<u32>) {
    let lid = lid3.x;
    let g = build_range();
    let blocks = (g.mask + 1u + SCAN_BLOCK - 1u) / SCAN_BLOCK;
    let per = (blocks + SCAN_WG - 1u) / SCAN_WG;
    let first = lid * per;
    var total = 0u;
    for (var k = 0u; k < per; k++) {
        if (first + k < blocks) {
            total += block_sums[first + k];
        }
    }
    scan_tmp[lid] = total;
    workgroup_scan(lid);
    var acc = scan_tmp[lid] - total;
    for (var k = 0u; k < per; k++) {
        if (first + k < blocks) {
            let v = block_sums[first + k];
            block_sums[first + k] = acc;
            acc += v;
        }
    }
    if (lid == SCAN_WG - 1u) {
        grid_start[g.start_off + g.mask + 1u] = scan_tmp[lid];
    }
}

@compute @workgroup_size(256, 1, 1)
fn grid_scan_add(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = linear_id(gid, groups, 256u);
    let g = build_range();
    if (b <= g.mask) {
        grid_start[g.start_off + b] += block_sums[b / SCAN_BLOCK];
    }
}

@compute @workgroup_size(256, 1, 1)
fn grid_place(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = linear_id(gid, groups, 256u);
    if (i >= params.build_n) {
        return;
    }
    let b = scratch_bucket[i];
    if (b == NONE) {
        return;
    }
    let g = build_range();
    let slot = grid_start[g.start_off + b] + scratch_cursor[i];
    scratch_idx[slot] = i;
    set_key(slot, src_head(i).w);
}

// Buckets of at most RANK_MAX items are put in id order by grid_rank, one
// invocation per item; larger ones (a caustic's focus) by grid_sort.
const RANK_MAX: u32 = 512u;

// One invocation per slot: the slot's rank among its bucket's ids is where
// its item goes, copied from its source.
@compute @workgroup_size(256, 1, 1)
fn grid_rank(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let slot = linear_id(gid, groups, 256u);
    let g = build_range();
    if (slot >= grid_start[g.start_off + g.mask + 1u]) {
        return;
    }
    // The item, its bucket and its id from its own words (no loads of
    // scratch_bucket at a scattered index or of the slot's key).
    let item = src_item(scratch_idx[slot]);
    let range = bucket_range(g, item_bucket(g, item.a));
    if (range.y - range.x > RANK_MAX) {
        return;
    }
    let key = photon_id(item);
    // Four keys per load (llvmpipe pays per load, not per byte), the lanes
    // outside the bucket masked off.
    var rank = 0u;
    for (var q = range.x / 4u; q < (range.y + 3u) / 4u; q++) {
        let k = scratch_key[q];
        let j = vec4<u32>(4u * q) + vec4<u32>(0u, 1u, 2u, 3u);
        let smaller = (k < vec4<u32>(key)) & (j >= vec4<u32>(range.x)) & (j < vec4<u32>(range.y));
        rank += dot(select(vec4<u32>(0u), vec4<u32>(1u), smaller), vec4<u32>(1u));
    }
    grid_items[g.item_off + range.x + rank] = item;
}

fn key_at(slot: u32) -> u32 {
    return scratch_key[slot / 4u][slot % 4u];
}

fn set_key(slot: u32, key: u32) {
    scratch_key[slot / 4u][slot % 4u] = key;
}

// Insertion sort with stride `gap` of a bucket's slots by id.
fn sort_slots(first: u32, n: u32, gap: u32) {
    for (var i = gap; i < n; i++) {
        let key = key_at(first + i);
        let idx = scratch_idx[first + i];
        var j = i;
        loop {
            if (j < gap) {
                break;
            }
            let k = key_at(first + j - gap);
            if (k <= key) {
                break;
            }
            set_key(first + j, k);
            scratch_idx[first + j] = scratch_idx[first + j - gap];
            j -= gap;
        }
        set_key(first + j, key);
        scratch_idx[first + j] = idx;
    }
}

// One invocation per bucket larger than RANK_MAX: Shell sort (gaps
// h -> 4h/9) of its slots by id, then its items copied in that order.
@compute @workgroup_size(64, 1, 1)
fn grid_sort(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = linear_id(gid, groups, 64u);
    let g = build_range();
    if (b > g.mask) {
        return;
    }
    let range = bucket_range(g, b);
    let n = range.y - range.x;
    if (n <= RANK_MAX) {
        return;
    }
    if (n > 16u) {
        var gap = 1u;
        while (gap * 9u / 4u + 1u < n / 2u) {
            gap = gap * 9u / 4u + 1u;
        }
        while (gap > 1u) {
            sort_slots(range.x, n, gap);
            gap = gap * 4u / 9u;
        }
    }
    sort_slots(range.x, n, 1u);
    for (var k = range.x; k < range.y; k++) {
        grid_items[g.item_off + k] = src_item(scratch_idx[k]);
    }
}
