//! Small helpers for the benchmarks: naming the device a figure came from,
//! finding the shared test assets.

/// The CPU model name from /proc/cpuinfo (or "unknown CPU").
pub fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("model name")).and_then(|l| l.split(':').nth(1)).map(|s| s.trim().to_string()))
        .unwrap_or_else(|| "unknown CPU".into())
}

/// The full-resolution Stanford bunny (69 451 triangles) in
/// ../shared/assets, if it is there.
pub fn shared_bunny() -> Option<std::path::PathBuf> {
    let ply = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/assets/meshes/stanford_bunny/bun_zipper.ply");
    ply.exists().then_some(ply)
}
