//! Render farms: shards started as a Kubernetes Indexed Job and a Slurm
//! array start them (index from the environment) merge into exactly the
//! one-process render, on the CPU and on the GPU; bad parts are refused.

use std::path::{Path, PathBuf};

use crate::common::*;
use liar_gpu::farm::merge::merge_parts;
use liar_gpu::farm::part::{decode, read_part, write_part, Part, PartHeader};
use liar_gpu::film::Accum;

/// A 32×32 Cornell box of `spp` samples in its own directory.
fn scene_dir(name: &str, spp: u32, seed: u32) -> (PathBuf, String) {
    let dir = output_dir().join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(repo().join("scenes/cornell_box.toml")).unwrap();
    let text = text
        .replace("resolution = [256, 256]", "resolution = [32, 32]")
        .replace("spp = 256", &format!("spp = {spp}"))
        .replace("seed = 0", &format!("seed = {seed}"));
    assert!(text.contains("[32, 32]"));
    let scene = dir.join("box.toml");
    std::fs::write(&scene, text).unwrap();
    (dir, scene.to_string_lossy().into_owned())
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn run_ok(args: &[&str], env: &[(&str, &str)]) -> String {
    let (code, out) = cli(args, env);
    assert_eq!(code, Some(0), "liar-gpu {args:?} failed: {out}");
    out
}

/// Renders shards 0..n as `env_for(i)` sets the environment, merges them,
/// and returns the merged EXR's bytes.
fn shards_merged(scene: &str, dir: &Path, n: u32, backend: &[&str], env_for: &dyn Fn(u32) -> Vec<(String, String)>, expect_source: &str) -> Vec<u8> {
    let parts = dir.join(format!("parts-{expect_source}"));
    std::fs::create_dir_all(&parts).unwrap();
    for i in 0..n {
        let env = env_for(i);
        let env: Vec<(&str, &str)> = env.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
        let mut args = vec!["render", scene, "--shard"];
        let spec = format!("auto/{n}");
        args.push(&spec);
        let p = s(&parts);
        args.extend(["-o", &p]);
        args.extend(backend);
        let out = run_ok(&args, &env);
        assert!(out.contains(expect_source), "the shard should say where its index came from: {out}");
        assert!(out.contains(&format!("shard {i}/{n}")), "{out}");
    }
    let mut list: Vec<String> = std::fs::read_dir(&parts).unwrap().map(|e| s(&e.unwrap().path())).collect();
    list.sort();
    assert_eq!(list.len(), n as usize, "{list:?}");
    let merged = dir.join(format!("merged-{expect_source}.exr"));
    let mut args = vec!["merge"];
    args.extend(list.iter().map(|s| s.as_str()));
    let m = s(&merged);
    args.extend(["-o", &m]);
    run_ok(&args, &[]);
    std::fs::read(&merged).unwrap()
}

fn one_process(scene: &str, dir: &Path, backend: &[&str]) -> Vec<u8> {
    let full = dir.join("full.exr");
    let f = s(&full);
    let mut args = vec!["render", scene, "-o", &f];
    args.extend(backend);
    run_ok(&args, &[]);
    std::fs::read(&full).unwrap()
}

fn k8s(i: u32) -> Vec<(String, String)> {
    vec![("JOB_COMPLETION_INDEX".into(), i.to_string())]
}

/// Slurm arrays may start at 1 (`--array=1-4`): the index is the task id
/// minus SLURM_ARRAY_TASK_MIN.
fn slurm(i: u32) -> Vec<(String, String)> {
    vec![
        ("SLURM_ARRAY_TASK_ID".into(), (i + 1).to_string()),
        ("SLURM_ARRAY_TASK_MIN".into(), "1".into()),
        ("SLURM_ARRAY_TASK_COUNT".into(), "4".into()),
        ("SLURM_ARRAY_JOB_ID".into(), "4242".into()),
    ]
}

#[test]
fn cpu_shards_from_kubernetes_and_slurm_merge_into_the_one_process_render_bit_for_bit() {
    let (dir, scene) = scene_dir("farm_cpu", 64, 3);
    let backend = ["--backend", "cpu"];
    let full = one_process(&scene, &dir, &backend);
    let a = shards_merged(&scene, &dir, 4, &backend, &k8s, "JOB_COMPLETION_INDEX");
    assert!(a == full, "4 Kubernetes shards must merge into the one-process image bit for bit");
    let b = shards_merged(&scene, &dir, 4, &backend, &slurm, "SLURM_ARRAY_TASK_ID");
    assert!(b == full, "4 Slurm shards must merge into the one-process image bit for bit");
}

#[test]
fn gpu_shards_merge_into_the_one_process_render_bit_for_bit() {
    let Some(ctx) = crate::gpu::gpu() else { return };
    let (dir, scene) = scene_dir("farm_gpu", 64, 5);
    let backend = ["--backend", "gpu", "--adapter", &ctx.info.name];
    let full = one_process(&scene, &dir, &backend);
    let a = shards_merged(&scene, &dir, 4, &backend, &k8s, "JOB_COMPLETION_INDEX");
    assert!(a == full, "4 GPU shards must merge into the one-process GPU image bit for bit");
}

/// The GPU's time-sized dispatches and the CPU's threads do not change the
/// bits: a range rendered whole equals its pieces merged, in-process.
#[test]
fn pieces_cut_at_blocks_merge_exactly_in_process() {
    let (_, data) = small(load("scenes/cornell_box.toml"), 24, 48, 11);
    let cpu = |a, n, t| liar_gpu::cpu::render_cpu_exact(&data, a, n, Some(t), &|_| {}).unwrap().0;
    let whole = cpu(0, 48, 2);
    let mut m = cpu(32, 16, 1);
    m.merge(&cpu(0, 32, 2));
    assert_eq!(m.to_film(), whole.to_film());
    if let Some(ctx) = crate::gpu::gpu() {
        use liar_gpu::gpu::{compose::Features, path_pass::render_gpu_exact};
        let f = Features::of_scene(&data);
        let gpu = |a, n| render_gpu_exact(ctx, &data, &f, a, n, &|_| {}).unwrap().0;
        let whole = gpu(0, 48);
        let mut m = gpu(16, 32);
        m.merge(&gpu(0, 16));
        assert_eq!(m.to_film(), whole.to_film(), "GPU pieces must merge exactly");
    }
}

fn header(start: u32, end: u32) -> PartHeader {
    PartHeader {
        renderer: "liar-gpu test".into(),
        scene: "t.toml".into(),
        scene_hash: "abc".into(),
        integrator: "path".into(),
        backend: "cpu (test)".into(),
        seed: 0,
        width: 3,
        height: 2,
        max_depth: 5,
        spp: 32,
        block: 16,
        shard_index: start / 16,
        shard_count: 2,
        shard_source: "--shard".into(),
        sample_start: start,
        sample_end: end,
        seconds: 0.0,
    }
}

fn part(start: u32, end: u32, value: f32) -> Part {
    let mut a = Accum::new(3, 2, start, end);
    for i in 0..6 {
        a.add_block(i, [value, 1e-30, 3e20, 5.0], [value * value, 0.0, 0.0, 0.0]);
    }
    Part { header: header(start, end), accum: a }
}

#[test]
fn part_files_round_trip_and_detect_damage() {
    let dir = output_dir().join("farm_parts");
    std::fs::create_dir_all(&dir).unwrap();
    let p = part(0, 16, 0.25);
    assert!(!p.accum.wide.is_empty(), "the test part should exercise the wide sums");
    let path = dir.join("a.part");
    write_part(&path, &p).unwrap();
    assert_eq!(read_part(&path).unwrap(), p);
    let bytes = std::fs::read(&path).unwrap();
    let mut flipped = bytes.clone();
    let k = bytes.len() - 40;
    flipped[k] ^= 1;
    assert!(decode(&flipped).unwrap_err().contains("checksum"));
    assert!(decode(&bytes[..bytes.len() - 1]).unwrap_err().contains("truncated"));
    assert!(decode(b"P6 not a part").unwrap_err().contains("not a liar-gpu part"));
    // No temporary file is left behind.
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.iter().all(|n| !n.to_string_lossy().contains(".tmp")), "{left:?}");
}

#[test]
fn merge_checks_coverage_and_identity() {
    let named = |v: Vec<Part>| v.into_iter().enumerate().map(|(k, p)| (format!("p{k}.part"), p)).collect::<Vec<_>>();
    assert!(merge_parts(&named(vec![part(16, 32, 1.0), part(0, 16, 2.0)])).is_ok());
    let e = merge_parts(&named(vec![part(0, 16, 1.0)])).unwrap_err();
    assert!(e.contains("16 .. 32") && e.contains("missing") && e.contains("shard 1/2"), "{e}");
    let e = merge_parts(&named(vec![part(0, 16, 1.0), part(0, 16, 1.0), part(16, 32, 1.0)])).unwrap_err();
    assert!(e.contains("duplicates") && e.contains("p0.part") && e.contains("p1.part"), "{e}");
    let e = merge_parts(&named(vec![part(0, 32, 1.0), part(16, 32, 1.0)])).unwrap_err();
    assert!(e.contains("overlaps") || e.contains("duplicates"), "{e}");
    let mut other = part(16, 32, 1.0);
    other.header.seed = 7;
    let e = merge_parts(&named(vec![part(0, 16, 1.0), other])).unwrap_err();
    assert!(e.contains("p1.part") && e.contains("seed"), "{e}");
    let mut nan = part(16, 32, 1.0);
    nan.accum.add_block(4, [f32::NAN, 0.0, 0.0, 0.0], [0.0; 4]);
    let e = merge_parts(&named(vec![part(0, 16, 1.0), nan])).unwrap_err();
    assert!(e.contains("NaN") && e.contains("x = 1, y = 1"), "{e}");
}

#[test]
fn bad_parts_are_refused_with_exit_code_2_and_the_merge_never_overwrites_its_inputs() {
    let (dir, scene) = scene_dir("farm_faults", 64, 1);
    let parts = dir.join("parts");
    std::fs::create_dir_all(&parts).unwrap();
    let shard = |i: u32, extra: &[&str]| -> PathBuf {
        let path = parts.join(format!("s{i}{}.part", extra.join("").replace('-', "")));
        let (spec, p) = (format!("{i}/4"), s(&path));
        let mut args = vec!["render", &scene, "--backend", "cpu", "--shard", &spec, "-o", &p];
        args.extend(extra);
        run_ok(&args, &[]);
        path
    };
    let all: Vec<PathBuf> = (0..4).map(|i| shard(i, &[])).collect();
    let out = s(&dir.join("m.exr"));
    let merge = |list: &[&Path]| -> (Option<i32>, String) {
        let mut args = vec!["merge".to_string()];
        args.extend(list.iter().map(|p| s(p)));
        args.extend(["-o".to_string(), out.clone()]);
        cli(&args.iter().map(|s| s.as_str()).collect::<Vec<_>>(), &[])
    };
    let p: Vec<&Path> = all.iter().map(|p| p.as_path()).collect();
    let refused = |list: &[&Path], want: &[&str]| {
        let (code, err) = merge(list);
        assert_eq!(code, Some(2), "{err}");
        for w in want {
            assert!(err.contains(w), "no `{w}` in: {err}");
        }
    };
    // Missing, duplicated.
    refused(&[p[0], p[1], p[3]], &["32 .. 48", "missing", "shard 2/4"]);
    refused(&[p[0], p[1], p[1], p[2], p[3]], &["duplicates", "s1.part"]);
    // Truncated.
    let t = parts.join("truncated.part");
    let bytes = std::fs::read(p[2]).unwrap();
    std::fs::write(&t, &bytes[..bytes.len() / 2]).unwrap();
    refused(&[p[0], p[1], &t, p[3]], &["truncated.part", "truncated"]);
    // Another scene, another seed, another setting.
    let other = shard(2, &["--seed", "9"]);
    refused(&[p[0], p[1], &other, p[3]], &["seed", "9"]);
    let furnace = parts.join("furnace.part");
    run_ok(&["render", &s(&repo().join("scenes/furnace.toml")), "--backend", "cpu", "--spp", "64", "--shard", "2/4", "-o", &s(&furnace)], &[]);
    refused(&[p[0], p[1], &furnace, p[3]], &["not a part of the same render", "furnace.toml"]);
    // The same scene with one albedo changed: only the content hash tells.
    let edited = dir.join("edited.toml");
    std::fs::write(&edited, std::fs::read_to_string(&scene).unwrap().replace("albedo = [0.570068,", "albedo = [0.57,")).unwrap();
    let changed = parts.join("changed.part");
    run_ok(&["render", &s(&edited), "--backend", "cpu", "--shard", "2/4", "-o", &s(&changed)], &[]);
    refused(&[p[0], p[1], &changed, p[3]], &["scene_hash", "another scene", "edited.toml"]);
    let spp = shard(2, &["--spp", "128"]);
    refused(&[p[0], p[1], &spp, p[3]], &["spp"]);
    // A part with NaNs (written through the library: the renderer makes none).
    let mut nan = read_part(p[2]).unwrap();
    nan.accum.add_block(0, [f32::NAN; 4], [0.0; 4]);
    let nan_path = parts.join("nan.part");
    write_part(&nan_path, &nan).unwrap();
    refused(&[p[0], p[1], &nan_path, p[3]], &["NaN", "x = 0, y = 0"]);
    // The merge never overwrites an input, even one named like an image.
    let disguised = parts.join("disguised.exr");
    std::fs::copy(p[0], &disguised).unwrap();
    let before = std::fs::read(&disguised).unwrap();
    let (code, err) = cli(&["merge", &s(&disguised), &s(p[1]), &s(p[2]), &s(p[3]), "-o", &s(&disguised)], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("never overwrites"), "{err}");
    assert_eq!(std::fs::read(&disguised).unwrap(), before);
    // A shard re-run alone gives the same part and replaces nothing else.
    let others: Vec<Vec<u8>> = [0, 1, 3].iter().map(|&k| std::fs::read(p[k]).unwrap()).collect();
    let first = read_part(p[2]).unwrap();
    std::fs::remove_file(p[2]).unwrap();
    shard(2, &[]);
    let again = read_part(p[2]).unwrap();
    assert!(again.accum == first.accum, "a re-run shard must hold the same sums");
    assert_eq!(PartHeader { seconds: 0.0, ..again.header }, PartHeader { seconds: 0.0, ..first.header });
    for (k, b) in [0, 1, 3].iter().zip(&others) {
        assert!(&std::fs::read(p[*k]).unwrap() == b, "a re-run shard must leave the other parts alone");
    }
    let (code, err) = merge(&p);
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn shard_options_are_checked_before_rendering() {
    let (_, scene) = scene_dir("farm_options", 64, 1);
    let refused = |args: &[&str], env: &[(&str, &str)], want: &str| {
        let mut a = vec!["render", &scene, "--backend", "cpu"];
        a.extend(args);
        let (code, err) = cli(&a, env);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains(want) && !err.contains("samples/s"), "no `{want}` in: {err}");
    };
    refused(&["--shard", "auto/4"], &[], "JOB_COMPLETION_INDEX");
    refused(&["--shard", "auto/4"], &[("JOB_COMPLETION_INDEX", "4")], "not below the shard count 4");
    refused(&["--shard", "0/5"], &[], "at most 4 shard");
    refused(&["--shard", "1-4"], &[], "expected I/N");
    refused(&["--shard", "0/4", "-o", "x.exr"], &[], "must end in .part");
    refused(&["--shard", "0/2", "--integrator", "photon"], &[], "photon integrator cannot be sharded");
}

/// A shard killed while rendering leaves no part file behind (parts are
/// written to a temporary name and renamed when complete), so a merge can
/// never pick up half a shard; the shard is simply run again.
#[test]
fn a_killed_shard_leaves_no_part() {
    let (dir, scene) = scene_dir("farm_killed", 4096, 1);
    let path = dir.join("killed.part");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_liar-gpu"))
        .args(["render", &scene, "--backend", "cpu", "--shard", "0/2", "-o", &s(&path)])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    let finished = child.try_wait().unwrap().is_some();
    child.kill().ok();
    child.wait().unwrap();
    if !finished {
        assert!(!path.exists(), "a killed shard must not leave a part");
    }
}

/// The commands of deploy/kubernetes/render-job.yaml and deploy/slurm/*.sbatch,
/// run here as the schedulers would run them (their environment variables
/// set, liar-gpu on PATH), merge into the one-process image bit for bit.
#[test]
fn the_deploy_recipes_render_and_merge_as_the_schedulers_run_them() {
    let (dir, scene) = scene_dir("farm_deploy", 64, 2);
    let full = one_process(&scene, &dir, &["--backend", "cpu"]);
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_liar-gpu"));
    let path = format!("{}:{}", bin.parent().unwrap().display(), std::env::var("PATH").unwrap_or_default());

    // Kubernetes: the render container's args (a YAML flow list, which is
    // JSON), once per completion index, then the merge container's shell line.
    let yaml = std::fs::read_to_string(repo().join("deploy/kubernetes/render-job.yaml")).unwrap();
    let line = |prefix: &str| yaml.lines().map(str::trim).find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("no `{prefix}` in the manifest")).to_string();
    let completions: u32 = line("completions:").split_whitespace().nth(1).unwrap().parse().unwrap();
    let args: Vec<String> = serde_json::from_str(line("args: [\"render\"").trim_start_matches("args:").trim()).unwrap();
    assert!(args.contains(&format!("auto/{completions}")), "--shard auto/N must match completions: {args:?}");
    let k8s_parts = dir.join("k8s");
    std::fs::create_dir_all(&k8s_parts).unwrap();
    let args: Vec<String> = args.iter().map(|a| a.replace("/scene/scene.toml", &scene).replace("/parts/", &format!("{}/", k8s_parts.display()))).collect();
    for i in 0..completions {
        let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        run_ok(&a, &[("JOB_COMPLETION_INDEX", &i.to_string())]);
    }
    let merge: Vec<String> = serde_json::from_str(line("args: [\"liar-gpu merge").trim_start_matches("args:").trim()).unwrap();
    let merge = merge[0].replace("/parts", &s(&k8s_parts));
    let out = std::process::Command::new("/bin/sh").args(["-c", &merge]).env("PATH", &path).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::read(k8s_parts.join("image.exr")).unwrap() == full, "the Kubernetes recipe must give the one-process image");
    assert!(k8s_parts.join("image.png").exists());

    // Slurm: render.sbatch per array task (ids 1..4, as --array=1-4 gives),
    // then merge.sbatch.
    let slurm_parts = s(&dir.join("slurm"));
    let out_exr = s(&dir.join("slurm.exr"));
    let sbatch = |script: &str, env: &[(&str, String)]| {
        let mut cmd = std::process::Command::new("bash");
        cmd.arg(repo().join("deploy/slurm").join(script)).env("PATH", &path).env("SCENE", &scene).env("PARTS", &slurm_parts).env("OUT", &out_exr);
        for (k, v) in env {
            cmd.env(k, v);
        }
        let out = cmd.output().unwrap();
        assert!(out.status.success(), "{script}: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    for id in 1..=4u32 {
        let err = sbatch(
            "render.sbatch",
            &[("SLURM_ARRAY_TASK_ID", id.to_string()), ("SLURM_ARRAY_TASK_MIN", "1".into()), ("SLURM_ARRAY_TASK_COUNT", "4".into()), ("SLURM_CPUS_PER_TASK", "2".into())],
        );
        assert!(err.contains("SLURM_ARRAY_TASK_ID") && err.contains(&format!("shard {}/4", id - 1)), "{err}");
    }
    sbatch("merge.sbatch", &[]);
    assert!(std::fs::read(&out_exr).unwrap() == full, "the Slurm recipe must give the one-process image");
}
