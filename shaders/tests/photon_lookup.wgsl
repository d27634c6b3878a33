// Test kernel: grid lookups on the GPU. Query i is records[i] (position,
// normal, and in power[0] the radius; id selects the grid); the result,
// film[i] = (neighbours found, wrapping sum of their ids as bits, the box
// estimate's red channel, 0), is compared with a brute-force search on the
// host (tests/suite/photon.rs).
#import integrator/photon/estimate.wgsl

@compute @workgroup_size(64, 1, 1)
fn photon_lookup(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.build_n) {
        return;
    }
    let q = photon(records[i]);
    let x = q.pos;
    let r = q.power.x;
    let g = params.grids[q.id];
    let run = lookup_run(g, x, r);
    var count = 0u;
    var ids = 0u;
    for (var j = 0u; j < run.len; j++) {
        let k = run_item(run, j);
        let p = photon(grid_items[k]);
        let d = p.pos - x;
        if (dot(d, d) < r * r) {
            count++;
            ids += p.id;
        }
    }
    let e = irradiance_box(q.id, x, q.normal, r);
    film[i] = vec4<f32>(f32(count), bitcast<f32>(ids), e.x, 0.0);
}
