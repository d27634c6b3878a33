//! `liar-gpu` command line: `liar-gpu render SCENE.toml [options]`.

mod cli;

fn main() {
    std::process::exit(cli::run());
}
