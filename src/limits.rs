//! What the host can hold: scenes and films that would not fit are refused
//! before anything is allocated for them, with what they need and what
//! the machine has.

/// MemAvailable from /proc/meminfo, bytes.
pub fn host_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The memory a render may plan on, bytes: `LIAR_MEMORY_LIMIT` when set
/// (tests and the fuzz targets use a small one), else the host's
/// available memory; `None` when neither is known.
pub fn memory_limit() -> Option<u64> {
    if let Some(v) = LIMIT.with(|l| l.get()) {
        return Some(v);
    }
    if let Some(v) = std::env::var("LIAR_MEMORY_LIMIT").ok().and_then(|v| v.parse::<u64>().ok()) {
        return Some(v);
    }
    host_available()
}

thread_local! {
    static LIMIT: std::cell::Cell<Option<u64>> = const { std::cell::Cell::new(None) };
}

/// Runs `f` with [`memory_limit`] at `bytes` on this thread (the fuzz
/// targets' budget, without changing the process's environment).
pub fn with_memory_limit<R>(bytes: u64, f: impl FnOnce() -> R) -> R {
    let old = LIMIT.with(|l| l.replace(Some(bytes)));
    let r = f();
    LIMIT.with(|l| l.set(old));
    r
}

/// Host bytes per triangle of a built scene: the triangle (80 B), its
/// BVH2 share and reference, the CPU's wide BVH and the build's scratch.
pub const BYTES_PER_TRIANGLE: u64 = 320;

/// Host bytes per pixel of a render: the exact accumulator (104 B) and the
/// f32 film and image copies written out.
pub const BYTES_PER_PIXEL: u64 = 200;

/// Refuses `need` bytes of `what` when they exceed [`memory_limit`].
pub fn check(what: &str, need: u64) -> Result<(), String> {
    match memory_limit() {
        Some(have) if need > have => Err(format!("{what} needs about {} of memory; this machine has {} available", human(need), human(have))),
        _ => Ok(()),
    }
}

pub fn human(bytes: u64) -> String {
    if bytes >= 1 << 30 {
        format!("{:.2} GiB", bytes as f64 / (1u64 << 30) as f64)
    } else if bytes >= 1 << 20 {
        format!("{:.2} MiB", bytes as f64 / (1u64 << 20) as f64)
    } else if bytes >= 1 << 10 {
        format!("{:.1} KiB", bytes as f64 / 1024.0)
    } else {
        format!("{bytes} B")
    }
}
