//! Small helpers for the benchmarks: naming the device a figure came from,
//! finding the shared test assets.

/// The median of `v` (the mean of the middle two for an even count), for
/// the benches' rounds: a slow phase of the machine moves it less than the
/// mean. `v` is sorted in place.
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 { v[m] } else { 0.5 * (v[m - 1] + v[m]) }
}

/// The CPU model name from /proc/cpuinfo (or "unknown CPU").
pub fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("model name")).and_then(|l| l.split(':').nth(1)).map(|s| s.trim().to_string()))
        .unwrap_or_else(|| "unknown CPU".into())
}

/// A sky-lit scene of `side`³ instances of the bunny at `ply` on a grid
/// (`spacing` apart from `origin`, each scaled by `scale` and turned by its
/// own angle), for the instancing benches.
pub fn bunny_grid_toml(ply: &std::path::Path, side: u32, scale: f32, spacing: f32, origin: [f32; 3]) -> String {
    let mut toml = format!(
        "[camera]\nposition = [0.6, 0.9, 2.6]\nlook_at = [0, 0, 0]\nfov = 40\nresolution = [128, 128]\n[sky]\nradiance = [1, 1, 1]\n[materials.m]\ntype = \"diffuse\"\n[[objects.bunny.shapes]]\ntype = \"mesh\"\nfile = \"{}\"\nmaterial = \"m\"\n",
        ply.display()
    );
    for k in 0..side * side * side {
        let (i, j, l) = (k % side, (k / side) % side, k / (side * side));
        toml += &format!(
            "[[shapes]]\ntype = \"instance\"\nobject = \"bunny\"\ntransform = {{ scale = {scale}, rotate = {{ axis = [0, 1, 0], angle = {} }}, translate = [{}, {}, {}] }}\n",
            (k * 37) % 360,
            i as f32 * spacing + origin[0],
            j as f32 * spacing + origin[1],
            l as f32 * spacing + origin[2]
        );
    }
    toml
}

/// The full-resolution Stanford bunny (69 451 triangles) in
/// ../shared/assets, if it is there.
pub fn shared_bunny() -> Option<std::path::PathBuf> {
    let ply = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/assets/meshes/stanford_bunny/bun_zipper.ply");
    ply.exists().then_some(ply)
}

/// The benches' bunny scene: `scenes/cornell_box.toml` with the
/// full-resolution Stanford bunny for its two boxes, if ../shared/assets
/// has the bunny.
pub fn bunny_in_cornell_box() -> Option<crate::scene_data::SceneData> {
    let ply = shared_bunny()?;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let cornell = std::fs::read_to_string(root.join("scenes/cornell_box.toml")).ok()?;
    let cut = cornell.find("[[shapes]] # small box")?;
    let toml = format!(
        "{}[[shapes]]\ntype = \"mesh\"\nfile = \"{}\"\nmaterial = \"white\"\ntransform = {{ scale = 9, translate = [0.1, -1.3, 0] }}\n",
        &cornell[..cut],
        ply.display()
    );
    let desc = crate::scene::parse_scene(std::path::Path::new("bunny.toml"), &toml).ok()?;
    Some(crate::scene_data::build_scene(&desc))
}
