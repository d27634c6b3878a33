//! Photon mapping, CPU and GPU rows in one run, every figure labelled with
//! its device:
//! 1. pass rates on `scenes/cornell_glass.toml`: photon paths traced per
//!    second, grid build rate (stored photons per second, caustic + global
//!    grids), irradiance records per second, and grid lookups per second
//!    (box estimates at random photon positions);
//! 2. equal-error time on the same scene at 64×64 against the Mitsuba
//!    reference (tests/references/cornell_glass_64.exr, 16 384 spp): the
//!    photon mapper's and the path tracer's relMSE against seconds, for the
//!    whole image and for the caustic under the glass sphere, and the time
//!    each needs to reach the path tracer's error at its largest budget.
//!    GPU times leave out shader compilation and upload (both methods).
//!
//! `cargo bench --bench photon [-- PHOTONS] [rates]` (`rates`: part 1 only)

use std::path::Path;
use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

use liar_gpu::cpu::photon::{build_maps, pass_params, render_photon_cpu, trace_photons, PassStats, PhotonDriver};
use liar_gpu::cpu::{render_cpu, thread_pool};
use liar_gpu::gpu::photon_pass::{render_photon_gpu, GpuPhotonMapper};
use liar_gpu::gpu::{render_gpu, GpuContext};
use liar_gpu::integrator::photon::estimate::irradiance_box;
use liar_gpu::integrator::photon::PhotonSettings;
use liar_gpu::layout::{tags, Photon};
use liar_gpu::scene_data::{build_scene, SceneData};
use liar_gpu::stats::{rel_mse, rel_mse_where};

/// The caustic under the glass sphere in the 64×64 image (pixels).
const CAUSTIC: (u32, u32, u32, u32) = (38, 50, 55, 63);

fn load(root: &Path, size: u32) -> SceneData {
    let mut d = liar_gpu::scene::load_scene(&root.join("scenes/cornell_glass.toml")).expect("cornell_glass");
    d.camera.width = size;
    d.camera.height = size;
    build_scene(&d)
}

/// One device's row (one pass, cold: the first in the process).
fn rates(device: &str, traced: u32, rays: u64, st: &PassStats, lookups: Option<(u64, f64)>) {
    let stored = (st.caustic_photons + st.global_photons) as f64;
    let rays_per_s = rays as f64 / st.trace_seconds;
    print!(
        "{device:<44} {:>10.2} M paths/s ({:.2} M rays/s) {:>10.2} M photons/s grid {:>8.3} M records/s",
        traced as f64 / st.trace_seconds / 1e6,
        rays_per_s / 1e6,
        stored / st.grid_seconds / 1e6,
        st.records as f64 / st.record_seconds / 1e6,
    );
    match lookups {
        Some((n, s)) => println!(" {:>8.2} M lookups/s", n as f64 / s / 1e6),
        None => println!(),
    }
}

/// Rebuilds of the global grid timed for its row (the best is printed).
const GRID_ROUNDS: usize = 5;

/// Alternated rounds of the CPU's two photon drivers.
const DRIVER_ROUNDS: usize = 3;

fn main() {
    let count: u32 = std::env::args().skip(1).find_map(|a| a.parse().ok()).unwrap_or(1_000_000);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cpu = format!("CPU {} ({} threads)", liar_gpu::bench_util::cpu_name(), rayon::current_num_threads());
    let ctx = GpuContext::new(None).map_err(|e| println!("(GPU rows skipped: {e})")).ok();
    let gpu = ctx.as_ref().map(|c| format!("GPU {}", c.device_label()));

    println!("== pass rates, cornell_glass, {count} photon paths ==");
    let scene = load(root, 64);
    let s = PhotonSettings { count, passes: 1, gather_rays: 1, ..Default::default() };
    let params = pass_params(&scene, &s, 0);
    let pool = thread_pool(None).unwrap();
    let mut st = PassStats::default();
    let (maps, rays) = build_maps(&scene, &params, &[], &pool, &mut st);
    // How full the global grid's buckets are, seen from its items: the
    // GPU build's rank compares each item with every other in its bucket.
    let sizes = maps.global.start.windows(2).map(|w| (w[1] - w[0]) as u64);
    let (sum_sq, max) = sizes.fold((0u64, 0u64), |(s, m), n| (s + n * n, m.max(n)));
    println!("global grid: {} photons in {} buckets; an item's bucket holds {:.1} items on average, the fullest {max}", maps.global.items.len(), maps.global.info.buckets(), sum_sq as f64 / maps.global.items.len().max(1) as f64);
    let queries: Vec<&Photon> = maps.global.items.iter().step_by(7).collect();
    let t = Instant::now();
    let _sum: f32 = pool.install(|| queries.par_iter().map(|p| irradiance_box(&maps.global, Vec3::from(p.pos), Vec3::from(p.normal), maps.radius).x).sum());
    rates(&cpu, count, rays, &st, Some((queries.len() as u64, t.elapsed().as_secs_f64())));
    // The CPU's two photon drivers (the same photons) and the same scene
    // path-traced on the same device (camera, bounce and shadow rays),
    // alternated, warm: the photon pass's tracing per ray against the
    // path tracer's.
    let mut best = [0f64; 3];
    for _ in 0..DRIVER_ROUNDS {
        for (k, driver) in [PhotonDriver::OneByOne, PhotonDriver::Packets].into_iter().enumerate() {
            let t = Instant::now();
            let (_, _, rays) = trace_photons(&scene, &params, &[], &pool, driver);
            best[k] = best[k].max(rays as f64 / t.elapsed().as_secs_f64());
        }
        let (_, ps) = render_cpu(&scene, 0, 64, None, &|_| {}).unwrap();
        best[2] = best[2].max(ps.rays as f64 / ps.seconds);
    }
    println!("{cpu:<44} photon tracing, best of {DRIVER_ROUNDS}: one path at a time {:.2} M rays/s, packets {:.2} M rays/s ({:.2}x)", best[0] / 1e6, best[1] / 1e6, best[1] / best[0]);
    println!("{cpu:<44} path tracer, same scene, 64 spp, best of {DRIVER_ROUNDS}: {:.2} M rays/s; photon tracing (packets) per ray {:.2}x its speed", best[2] / 1e6, best[1] / best[2]);
    if let (Some(ctx), Some(gpu)) = (&ctx, &gpu) {
        let mut m = GpuPhotonMapper::new(ctx, &scene, &s).unwrap();
        let mut p = params;
        let mut st = PassStats::default();
        m.build_maps(&mut p, &mut PassStats::default()).unwrap(); // warm-up
        let mut p2 = params;
        let rays = m.build_maps(&mut p2, &mut st).unwrap();
        p = p2;
        let qs: Vec<Photon> = queries.iter().map(|q| Photon { id: tags::GRID_GLOBAL, power: [maps.radius, 0.0, 0.0], ..**q }).collect();
        let _ = m.lookup_test(&p, &qs[..qs.len().min(1024)]).unwrap(); // compile
        let t = Instant::now();
        let _ = m.lookup_test(&p, &qs).unwrap();
        // Each test query walks its neighbours twice (count, box estimate).
        rates(gpu, count, rays, &st, Some((2 * qs.len() as u64, t.elapsed().as_secs_f64())));
        // Best of GRID_ROUNDS rebuilds (this machine is shared and noisy):
        // per step, one dispatch per submission; and whole, one submission.
        let mut steps = m.profile_global_grid(&p).unwrap();
        let mut whole = m.time_global_grid(&p).unwrap();
        for _ in 1..GRID_ROUNDS {
            for (best, (_, t)) in steps.iter_mut().zip(m.profile_global_grid(&p).unwrap()) {
                best.1 = best.1.min(t);
            }
            whole = whole.min(m.time_global_grid(&p).unwrap());
        }
        let total: f64 = steps.iter().map(|s| s.1).sum();
        let list: Vec<String> = steps.iter().map(|(n, t)| format!("{n} {:.1} ms", t * 1e3)).collect();
        let n = p.num_global as f64;
        println!("{gpu}: global grid of {} photons, best of {GRID_ROUNDS}: one submission {:.1} ms ({:.2} M photons/s); one dispatch per submission: {} (total {:.1} ms)", p.num_global, whole * 1e3, n / whole / 1e6, list.join(", "), total * 1e3);
    }

    if std::env::args().any(|a| a == "rates") {
        return;
    }
    println!("\n== equal-error time, cornell_glass 64x64, against Mitsuba 16384 spp ==");
    let (w, h, reference, _) = liar_gpu::image_io::read_exr(&root.join("tests/references/cornell_glass_64.exr")).expect("reference");
    let scene = load(root, w);
    let caustic = |i: usize| {
        let (x, y) = (i as u32 % w, i as u32 / w);
        (CAUSTIC.0..CAUSTIC.2).contains(&x) && (CAUSTIC.1..CAUSTIC.3).contains(&y)
    };
    let _ = h;
    type Run<'a> = Box<dyn Fn(u32) -> (f64, Vec<[f32; 3]>) + 'a>;
    let mut backends: Vec<(String, Run, Run)> = Vec::new();
    let sc = &scene;
    backends.push((
        cpu.clone(),
        Box::new(move |spp| {
            let t = Instant::now();
            let f = render_cpu(sc, 0, spp, None, &|_| {}).unwrap().0;
            (t.elapsed().as_secs_f64(), f.mean())
        }),
        Box::new(move |passes| {
            let t = Instant::now();
            let f = render_photon_cpu(sc, &PhotonSettings { passes, gather_rays: 16, ..Default::default() }, None, &|_| {}).unwrap().0;
            (t.elapsed().as_secs_f64(), f.mean())
        }),
    ));
    if let (Some(ctx), Some(gpu)) = (&ctx, &gpu) {
        backends.push((
            gpu.clone(),
            // Both GPU rows leave out shader compilation and upload.
            Box::new(move |spp| {
                let (f, st) = render_gpu(ctx, sc, 0, spp, &|_| {}).unwrap();
                (st.seconds, f.mean())
            }),
            Box::new(move |passes| {
                let (f, st) = render_photon_gpu(ctx, sc, &PhotonSettings { passes, gather_rays: 16, ..Default::default() }, &|_| {}).unwrap();
                (st.seconds, f.mean())
            }),
        ));
    }
    println!("{:<44} {:<8} {:>9} {:>9} {:>12} {:>12}", "device", "method", "budget", "seconds", "relMSE", "caustic");
    for (device, path, photon) in &backends {
        let _ = path(1);
        let mut curves: Vec<(&str, Vec<(f64, f64, f64)>)> = Vec::new();
        for (name, run, budgets) in [("path", path, [64u32, 256, 1024]), ("photon", photon, [1u32, 2, 4])] {
            let mut c = Vec::new();
            for b in budgets {
                let (secs, img) = run(b);
                let (e, ec) = (rel_mse(&img, &reference), rel_mse_where(&img, &reference, caustic));
                let unit = if name == "path" { "spp" } else { "passes" };
                println!("{device:<44} {name:<8} {:>9} {secs:>9.2} {e:>12.4e} {ec:>12.4e}", format!("{b} {unit}"));
                c.push((secs, e, ec));
            }
            curves.push((name, c));
        }
        // Time for the photon mapper to reach the path tracer's error at its
        // largest budget, interpolated log-log along the photon curve.
        let (pt, pm) = (&curves[0].1, &curves[1].1);
        let target = *pt.last().unwrap();
        for (what, idx) in [("whole image", 1usize), ("caustic", 2)] {
            let get = |p: &(f64, f64, f64)| if idx == 1 { p.1 } else { p.2 };
            let goal = get(&target);
            let t = pm.windows(2).find_map(|ab| {
                let (a, b) = (ab[0], ab[1]);
                (get(&b) <= goal).then(|| {
                    if get(&a) <= goal {
                        return a.0;
                    }
                    let f = (goal.ln() - get(&a).ln()) / (get(&b).ln() - get(&a).ln());
                    (a.0.ln() + f * (b.0.ln() - a.0.ln())).exp()
                })
            });
            let t = t.or_else(|| (get(&pm[0]) <= goal).then_some(pm[0].0));
            match t {
                Some(t) => println!("{device:<44} {what}: photon reaches the path tracer's relMSE {goal:.3e} in {t:.2} s vs {:.2} s: {:.2}x the time", target.0, t / target.0),
                None => println!("{device:<44} {what}: photon does not reach the path tracer's relMSE {goal:.3e} within its budget"),
            }
        }
    }
}
