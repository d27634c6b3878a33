// Irradiance records (Christensen 1999): one invocation per global photon
// in grid order; a selected photon's record holds E from both maps. Twin of
// make_record in src/integrator/photon/estimate.rs.
#import integrator/photon/estimate.wgsl

@compute @workgroup_size(64, 1, 1)
fn make_records(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let slot = gid.y * groups.x * 64u + gid.x;
    if (slot >= params.num_global) {
        return;
    }
    let p = photon(grid_items[params.grids[GRID_GLOBAL].item_off + slot]);
    var rec = Photon(p.pos, NONE, vec3<f32>(0.0), 0u, p.normal, 0u);
    if (carries_record(frame.seed, params.pass_index, p.id, params.record_fraction)) {
        let x = p.pos;
        let n = p.normal;
        let r = params.radius;
        let e = irradiance_both(x, n, r);
        rec.id = slot;
        rec.power = e;
    }
    records[slot] = words(rec);
}

// The caustic photons' neighbour counts (`caustic_neighbours` > 0), twin of
// count_caustic_neighbours in estimate.rs, in two dispatches so that no
// invocation writes a photon another one reads: first each caustic photon
// in grid order counts its neighbours into the grid-build scratch, then
// the counts go into the photons' last word.
@compute @workgroup_size(64, 1, 1)
fn caustic_neighbours(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let slot = gid.y * groups.x * 64u + gid.x;
    if (slot >= params.num_caustic) {
        return;
    }
#ifdef HAS_CAUSTICS
    let p = photon(grid_items[params.grids[GRID_CAUSTIC].item_off + slot]);
    scratch_idx[slot] = caustic_count(p.pos, p.normal, params.caustic_radius);
#endif
}

@compute @workgroup_size(64, 1, 1)
fn store_caustic_neighbours(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let slot = gid.y * groups.x * 64u + gid.x;
    if (slot >= params.num_caustic) {
        return;
    }
    grid_items[params.grids[GRID_CAUSTIC].item_off + slot].c.w = scratch_idx[slot];
}
