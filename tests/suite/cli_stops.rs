//! Progressive renders from the command line (`--time`, `--until-error`,
//! Ctrl-C) and the refusals a new user met (issue 21, items 2 and 6).

use std::path::PathBuf;

use liar_gpu::converge::reference_floor;
use liar_gpu::image_io::{read_exr, read_exr_spp};
use liar_gpu::stats::Estimate;

use crate::common::*;

/// The Cornell box at 32 × 32, written where the tests write.
fn small_box(name: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("scenes/cornell_box.toml")).unwrap().replace("resolution = [256, 256]", "resolution = [32, 32]");
    assert!(text.contains("[32, 32]"));
    let path = output_dir().join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn s(p: &std::path::Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn until_error_stops_at_the_image_of_the_spp_it_reached() {
    let scene = small_box("until_error");
    let (a, b) = (output_dir().join("until_error.exr"), output_dir().join("until_error_spp.exr"));
    let (code, err) = cli(&["render", s(&scene), "--backend", "cpu", "--until-error", "0.01", "-o", s(&a)], &[]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("stopped by the error target"), "{err}");
    let spp = read_exr_spp(&a).unwrap();
    assert!((16..1 << 20).contains(&spp), "{spp}");
    // Its own estimate, recomputed from the file, is below the target.
    let (_, _, mean, var) = read_exr(&a).unwrap();
    let var = var.unwrap();
    let e: f64 = mean.iter().zip(&var).map(|(m, v)| (0..3).map(|c| v[c] as f64 / (m[c] as f64 * m[c] as f64 + 0.01)).sum::<f64>()).sum::<f64>() / (3 * mean.len()) as f64;
    assert!(e <= 0.01, "estimated relMSE {e}");
    let (code, err) = cli(&["render", s(&scene), "--backend", "cpu", "--spp", &spp.to_string(), "-o", s(&b)], &[]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap(), "--until-error's image is not --spp {spp}'s");
    // The same on the GPU, through its reusable PathRenderer.
    if crate::gpu::gpu().is_some() {
        let (a, b) = (output_dir().join("until_error_gpu.exr"), output_dir().join("until_error_gpu_spp.exr"));
        let (code, err) = cli(&["render", s(&scene), "--backend", "gpu", "--until-error", "0.01", "-o", s(&a)], &[]);
        assert_eq!(code, Some(0), "{err}");
        let spp = read_exr_spp(&a).unwrap();
        let (code, err) = cli(&["render", s(&scene), "--backend", "gpu", "--spp", &spp.to_string(), "-o", s(&b)], &[]);
        assert_eq!(code, Some(0), "{err}");
        assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap(), "GPU: --until-error's image is not --spp {spp}'s");
    }
}

#[test]
fn a_time_budget_stops_the_render_near_it() {
    let scene = small_box("time_budget");
    let out = output_dir().join("time_budget.exr");
    let t = std::time::Instant::now();
    let (code, err) = cli(&["render", s(&scene), "--backend", "cpu", "--time", "1.5", "-o", s(&out)], &[]);
    let wall = t.elapsed().as_secs_f64();
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("stopped by the time budget"), "{err}");
    assert!(read_exr_spp(&out).unwrap().is_multiple_of(16));
    // Generous: the process also builds the scene and writes the files.
    assert!(wall < 1.5 + 5.0, "took {wall} s");
}

#[cfg(target_os = "linux")]
#[test]
fn ctrl_c_writes_the_image_reached_and_exits_130() {
    let scene = small_box("interrupted");
    let out = output_dir().join("interrupted.exr");
    let _ = std::fs::remove_file(&out);
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_liar-gpu"))
        .args(["render", s(&scene), "--backend", "cpu", "--spp", "1048576", "-o", s(&out)])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(2500));
    // SAFETY: kill(2) on our own child's pid.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGINT) }, 0);
    let status = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&status.stderr);
    assert_eq!(status.status.code(), Some(130), "{err}");
    assert!(err.contains("stopped by an interrupt"), "{err}");
    let spp = read_exr_spp(&out).expect("the partial image was written");
    assert!(spp > 0 && spp < 1048576 && spp.is_multiple_of(16), "spp {spp}");
    assert!(err.contains(&format!("{spp} spp")), "{err}");
}

#[test]
fn a_scene_without_emitters_is_refused() {
    let text = "[camera]\nposition = [0, 0, 3]\nlook_at = [0, 0, 0]\nresolution = [8, 8]\n[materials.w]\ntype = \"diffuse\"\nalbedo = [0.5, 0.5, 0.5]\n[[shapes]]\ntype = \"sphere\"\nmaterial = \"w\"\n";
    let scene = output_dir().join("dark.toml");
    std::fs::write(&scene, text).unwrap();
    let (code, err) = cli(&["render", s(&scene), "--backend", "cpu", "-o", s(&output_dir().join("dark.exr"))], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no emitter and no sky"), "{err}");
}

#[test]
fn a_missing_directory_in_the_scenes_output_is_located() {
    let text = std::fs::read_to_string(repo().join("scenes/furnace.toml")).unwrap();
    let text = text.lines().map(|l| if l.starts_with("output") { "output = [\"no_such_dir/f.exr\"]" } else { l }).collect::<Vec<_>>().join("\n");
    assert!(text.contains("no_such_dir"));
    let scene = output_dir().join("bad_output_dir.toml");
    std::fs::write(&scene, &text).unwrap();
    let line = text.lines().position(|l| l.contains("no_such_dir")).unwrap() + 1;
    let (code, err) = cli(&["render", s(&scene), "--backend", "cpu"], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains(&format!("bad_output_dir.toml:{line}:")) && err.contains("does not exist"), "{err}");
}

#[test]
fn a_shard_directory_is_created() {
    let scene = small_box("shard_dir");
    let dir = output_dir().join("parts_made_here");
    let _ = std::fs::remove_dir_all(&dir);
    let arg = format!("{}/", dir.display());
    let (code, err) = cli(&["render", s(&scene), "--backend", "cpu", "--spp", "32", "--shard", "0/2", "-o", &arg], &[]);
    assert_eq!(code, Some(0), "{err}");
    assert!(dir.join("shard_dir.shard-0-of-2.part").exists(), "{err}");
}

#[test]
fn ranges_are_printed_as_the_docs_write_them() {
    let text = std::fs::read_to_string(repo().join("scenes/cornell_box.toml")).unwrap() + "\n[photons]\nradius = -1\n";
    let scene = output_dir().join("radius.toml");
    std::fs::write(&scene, text).unwrap();
    let (code, err) = cli(&["render", s(&scene), "--backend", "cpu"], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("[1e-30, 1e18]") && !err.contains("0.00000000"), "{err}");
}

#[test]
fn compare_says_it_reads_exr_and_refuses_unknown_noise() {
    let png = output_dir().join("cmp_a.png");
    let exr = output_dir().join("cmp_b.exr");
    let scene = small_box("cmp");
    let (code, err) = cli(&["render", s(&scene), "--backend", "cpu", "--spp", "16", "-o", s(&png), "-o", s(&exr)], &[]);
    assert_eq!(code, Some(0), "{err}");
    let (code, err) = cli(&["compare", s(&png), s(&exr)], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("compare reads EXR files") && err.contains("is not an EXR"), "{err}");
    // An EXR without variance channels: refused, not compared as exact.
    let film = liar_gpu::film::Film::new(32, 32);
    let plain = output_dir().join("cmp_plain.exr");
    write_plain_exr(&plain, &film);
    let (code, err) = cli(&["compare", s(&plain), s(&exr)], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no variance channels"), "{err}");
}

/// `compare A B` with B a reference: the plain relMSE holds both images'
/// noise; with B's variance removed what is left is A's own error, here
/// (an unbiased A) its variance, about a sixteenth of the reference's noise
/// above it. The wrong order (A's values normalising, B's noise kept) once
/// made scripts/importance_ab.sh report 5–15× too much error.
#[test]
fn compare_takes_the_references_noise_out() {
    let scene = small_box("cmp_noise");
    let (a, b) = (output_dir().join("cmp_noise_a.exr"), output_dir().join("cmp_noise_b.exr"));
    // Independent samples, whose s²/n is the variance of the mean (with
    // Sobol's it overstates it, and A's error would be below it).
    for (out, spp, seed) in [(&a, "16", "1"), (&b, "256", "2")] {
        let (code, err) = cli(&["render", s(&scene), "--backend", "cpu", "--spp", spp, "--seed", seed, "--sampler", "independent", "-o", s(out)], &[]);
        assert_eq!(code, Some(0), "{err}");
    }
    let (_, text) = cli(&["compare", s(&a), s(&b)], &[]);
    let figure = |label: &str| -> f64 {
        let line = text.lines().find(|l| l.starts_with(label)).unwrap_or_else(|| panic!("no `{label}` in {text}"));
        line[label.len()..].trim().parse().unwrap()
    };
    let (raw, removed) = (figure("relMSE of A against B:"), figure("relMSE of A against B, B's variance removed:"));
    let (ea, eb) = (liar_gpu::image_io::read_estimate(&a).unwrap(), liar_gpu::image_io::read_estimate(&b).unwrap());
    // A's variance and B's, each normalised by B's values.
    let everywhere = |_: u32, _: u32| true;
    let own = reference_floor(&Estimate { var_of_mean: ea.var_of_mean, ..eb.clone() }, everywhere);
    let reference = reference_floor(&eb, everywhere);
    assert!((raw - removed - reference).abs() <= 1e-3 * raw, "raw {raw:e} − removed {removed:e} is the reference's noise {reference:e}");
    assert!(removed > 0.7 * own && removed < 1.4 * own, "A's error {removed:e} is its variance {own:e} (raw {raw:e})");
}

/// An RGB-only EXR, as another tool would write it.
fn write_plain_exr(path: &std::path::Path, film: &liar_gpu::film::Film) {
    use exr::prelude::*;
    let (w, h) = (film.width as usize, film.height as usize);
    write_rgb_file(path, w, h, |_, _| (0.5f32, 0.5f32, 0.5f32)).unwrap();
}

/// The photon integrator stops after whole passes, at the image of
/// `--passes N` for the N reached, on both backends.
#[test]
fn the_photon_mapper_stops_on_error_or_time_at_the_image_of_its_passes() {
    let scene = small_box("photon_stop");
    let common = ["--integrator", "photon", "--photons", "20000", "--gather-rays", "4"];
    let passes_of = |err: &str| -> u32 {
        let at = err.find(" passes (").unwrap_or_else(|| panic!("{err}"));
        err[..at].rsplit(' ').next().unwrap().parse().unwrap()
    };
    let mut backends = vec![("cpu", "--until-error", "0.01")];
    if crate::gpu::gpu().is_some() {
        // Many passes allowed, so that the budget stops it; 4 s leave room
        // for a set-up slowed by a loaded machine (the budget counts it).
        backends.push(("gpu", "--time", "4"));
    }
    for (backend, flag, value) in backends {
        let (a, b) = (output_dir().join(format!("photon_stop_{backend}.exr")), output_dir().join(format!("photon_stop_{backend}_n.exr")));
        if backend == "gpu" {
            // A cold shader cache would spend the 2 s compiling the kernels
            // (llvmpipe compiles them at first use): warm it first.
            let mut args = vec!["render", s(&scene), "--backend", backend, "--passes", "1", "-o", s(&b)];
            args.extend(common);
            let (code, err) = cli(&args, &[]);
            assert_eq!(code, Some(0), "{err}");
        }
        let mut args = vec!["render", s(&scene), "--backend", backend, flag, value, "-o", s(&a)];
        args.extend(common);
        if backend == "gpu" {
            args.extend(["--passes", "1000"]);
        }
        let (code, err) = cli(&args, &[]);
        assert_eq!(code, Some(0), "{err}");
        assert!(err.contains("stopped by the") && err.contains("spread between passes"), "{err}");
        let n = passes_of(&err);
        let ns = n.to_string();
        let mut args = vec!["render", s(&scene), "--backend", backend, "--passes", &ns, "-o", s(&b)];
        args.extend(common);
        let (code, err) = cli(&args, &[]);
        assert_eq!(code, Some(0), "{err}");
        assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap(), "{backend}: stopped after {n} passes is not --passes {n}");
    }
}

#[test]
fn converge_writes_the_csv_and_the_plot_with_path_and_photon_rows() {
    let scene = small_box("converge");
    let dir = output_dir().join("converge_cli");
    let _ = std::fs::remove_dir_all(&dir);
    let (code, out) = cli(&["converge", s(&scene), "--backend", "cpu", "--budget", "8", "--crop", "8:24,8:24", "-o", s(&dir)], &[]);
    assert_eq!(code, Some(0), "{out}");
    let csv = std::fs::read_to_string(dir.join("converge.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert!(rows.iter().any(|r| r.starts_with("path,cpu,")) && rows.iter().any(|r| r.starts_with("photon,cpu,")), "{csv}");
    assert!(rows.iter().any(|r| r.contains("4x photons")), "{csv}");
    assert_eq!(csv.lines().next().unwrap(), liar_gpu::converge::CSV_HEADER);
    let svg = std::fs::read_to_string(dir.join("converge.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("relMSE") && svg.contains("seconds"), "not the plot");
    assert!(dir.join("reference.exr").exists());
    assert!(out.contains("slope of path tracer, cpu") && out.contains("relMSE 0.1:"), "{out}");
    // The path tracer's error falls with its samples.
    let rel: Vec<f64> = rows.iter().filter(|r| r.starts_with("path,")).map(|r| r.split(',').nth(16).unwrap().parse().unwrap()).collect();
    assert!(rel.len() >= 2 && rel.windows(2).all(|w| w[1] < w[0]), "{rel:?}");
}

#[test]
fn a_scene_the_host_cannot_hold_is_refused_with_the_numbers() {
    let scene = small_box("too_big");
    let (code, err) = cli(&["render", s(&scene), "--backend", "cpu"], &[("LIAR_MEMORY_LIMIT", "100000")]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("needs about") && err.contains("available") && err.contains("97.7 KiB"), "{err}");
    // Subdivision is refused before it subdivides.
    let sub = "[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\nresolution = [8, 8]\n[sky]\nradiance = [1, 1, 1]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"cube\"\nmaterial = \"m\"\n[[shapes]]\ntype = \"mesh\"\nmaterial = \"m\"\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]\nindices = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]\nsubdivision = { levels = 10 }\n";
    let path = output_dir().join("too_many_levels.toml");
    std::fs::write(&path, sub).unwrap();
    let (code, err) = cli(&["render", s(&path), "--backend", "cpu"], &[("LIAR_MEMORY_LIMIT", "100000000")]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("10 levels of subdivision (4194304 triangles) needs about") && err.contains("too_many_levels.toml:"), "{err}");
}

/// `--until-error E` stops where the image's error against an independent
/// reference (Mitsuba 3, 16 384 spp) is close to E: the estimate is the
/// variance, and the path tracer's bias is nil.
#[test]
fn until_error_reaches_about_that_error_against_an_independent_reference() {
    let text = std::fs::read_to_string(repo().join("scenes/cornell_box.toml")).unwrap().replace("resolution = [256, 256]", "resolution = [64, 64]");
    let scene = output_dir().join("until_error_64.toml");
    std::fs::write(&scene, text).unwrap();
    let out = output_dir().join("until_error_64.exr");
    let (code, err) = cli(&["render", s(&scene), "--backend", "cpu", "--until-error", "0.002", "-o", s(&out)], &[]);
    assert_eq!(code, Some(0), "{err}");
    let (_, _, mean, _) = read_exr(&out).unwrap();
    let reference = liar_gpu::image_io::read_estimate(&repo().join("tests/references/cornell_box_64.exr")).unwrap();
    let m = liar_gpu::converge::metrics(&mean, &reference, None);
    eprintln!("--until-error 0.002: relMSE {:.4} against the reference ({err})", m.rel_mse);
    assert!((0.001..0.003).contains(&m.rel_mse), "relMSE {} against the reference, asked for 0.002", m.rel_mse);
}
