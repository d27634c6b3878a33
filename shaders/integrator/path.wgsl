// The path-tracing megakernel: one invocation per pixel of rows
// frame.row_start .. + frame.row_count runs frame.sample_count samples
// starting at frame.sample_start, each a loop of
// path_step, and adds them in sample order to the pixel's running sums:
// film[2 p] = (sum r, g, b, rays), film[2 p + 1] = (sum of squares r, g, b, 0).
#import integrator/path_step.wgsl

@group(0) @binding(8) var<storage, read_write> film: array<vec4<f32>>;

@compute @workgroup_size(PATH_WG_X, PATH_WG_Y, 1)
fn render_path(@builtin(global_invocation_id) gid: vec3<u32>) {
    let y = frame.row_start + gid.y;
    if (gid.x >= frame.width || gid.y >= frame.row_count || y >= frame.height) {
        return;
    }
    // The film buffer holds rows frame.film_row ..
    let pixel = (y - frame.film_row) * frame.width + gid.x;
    var sum = film[2u * pixel];
    var sq = film[2u * pixel + 1u];
    // One loop over bounces of consecutive samples: a lane whose path ends
    // starts its next sample at once instead of idling until the longest
    // path of its SIMD group is done. Samples still add up in order.
    var k = 0u;
    var st = path_start(gid.x, y, frame.sample_start);
    loop {
        path_step(&st);
        if (st.done) {
            sum += vec4<f32>(st.radiance, f32(st.rays));
            sq += vec4<f32>(st.radiance * st.radiance, 0.0);
            k++;
            if (k >= frame.sample_count) {
                break;
            }
            st = path_start(gid.x, y, frame.sample_start + k);
        }
    }
    film[2u * pixel] = sum;
    film[2u * pixel + 1u] = sq;
}
