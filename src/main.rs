//! `liar-gpu` command line: `liar-gpu render SCENE.toml [options]`.

mod cli;

fn main() {
    // Before any thread exists, so setting the variable is sound.
    liar_gpu::gpu::context::quiet_headless_mesa();
    std::process::exit(cli::run());
}

