//! `liar-gpu` command line: `liar-gpu render SCENE.toml [options]`.

mod cli;

fn main() {
    quiet_headless_mesa();
    std::process::exit(cli::run());
}

/// Mesa's Vulkan drivers (lavapipe included) print "XDG_RUNTIME_DIR is
/// invalid or not set" on headless machines without a session directory.
/// Give them a private one (mode 0700) when it is unset; nothing of ours uses
/// it. Runs before any thread exists, so setting the variable is sound.
fn quiet_headless_mesa() {
    #[cfg(unix)]
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
        let uid = std::fs::metadata("/proc/self").map(|m| m.uid()).unwrap_or(0);
        let dir = std::env::temp_dir().join(format!("liar-gpu-runtime-{uid}"));
        let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
        let ok = std::fs::metadata(&dir).is_ok_and(|m| m.is_dir() && m.uid() == uid && m.permissions().mode() & 0o777 == 0o700);
        if ok {
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    }
}
