//! Hard cases that must stay finite and unbiased (issue 21, item 4). So
//! far: the Cornell box at extreme scales, in the path tracer (CPU and
//! GPU) and the photon mapper (CPU), whose radius "auto" must follow the
//! scale. A scene scaled by s renders the same image as at scale 1.

use liar_gpu::cpu::photon::render_photon_cpu;
use liar_gpu::film::Film;
use liar_gpu::gpu::render_gpu;
use liar_gpu::integrator::photon::PhotonSettings;
use liar_gpu::scene::parse_scene;
use liar_gpu::stats::{compare, Estimate};

use crate::common::*;
use crate::gpu::gpu;

/// `toml` with every length multiplied by `s`: quad vertices, the camera's
/// position and target, and every transform's scale and translation.
fn scaled_toml(toml: &str, s: f64) -> String {
    fn mul(v: &mut toml::Value, s: f64) {
        match v {
            toml::Value::Float(f) => *f *= s,
            toml::Value::Integer(i) => *v = toml::Value::Float(*i as f64 * s),
            toml::Value::Array(a) => a.iter_mut().for_each(|x| mul(x, s)),
            _ => {}
        }
    }
    fn walk(v: &mut toml::Value, s: f64) {
        match v {
            toml::Value::Table(t) => {
                for (k, x) in t.iter_mut() {
                    match k.as_str() {
                        "vertices" | "position" | "look_at" | "translate" => mul(x, s),
                        "scale" if x.is_array() => mul(x, s),
                        _ => walk(x, s),
                    }
                }
            }
            toml::Value::Array(a) => a.iter_mut().for_each(|x| walk(x, s)),
            _ => {}
        }
    }
    let mut v: toml::Value = toml::from_str(toml).unwrap();
    walk(&mut v, s);
    toml::to_string(&v).unwrap()
}

fn cornell_at(scale: f64, size: u32, spp: u32, seed: u32) -> (liar_gpu::scene::SceneDesc, liar_gpu::scene_data::SceneData) {
    let text = std::fs::read_to_string(repo().join("scenes/cornell_box.toml")).unwrap();
    let desc = parse_scene(&repo().join("scenes/cornell_box.toml"), &scaled_toml(&text, scale)).unwrap_or_else(|e| panic!("{e}"));
    small(desc, size, spp, seed)
}

fn check_same(what: &str, scaled: &Film, unit: &Film) {
    let (a, b) = (mean_luminance(scaled), mean_luminance(unit));
    let c = compare(&Estimate::from_film(scaled), &Estimate::from_film(unit), 8);
    eprintln!("{what}: mean {a:.5} vs {b:.5} at scale 1; {c}");
    assert!(scaled.all_finite_non_negative(), "{what}: non-finite or negative pixels");
    if !c.pass() {
        dump(&format!("hard_{}", what.replace([' ', '.'], "_")), scaled);
    }
    assert!(c.pass(), "{what} differs from scale 1: {c}");
}

#[test]
fn the_scaler_scales_every_length() {
    let (_, unit) = cornell_at(1.0, 8, 1, 0);
    let (_, tiny) = cornell_at(1e-2, 8, 1, 0);
    let (a, b) = (unit.bvh.bounds_radius(), tiny.bvh.bounds_radius());
    assert!((b / a - 1e-2).abs() < 1e-4, "bounds radius {a} -> {b}");
    let cam = |d: &liar_gpu::scene_data::SceneData| glam::Vec4::from(d.frame.cam_pos).truncate().length();
    assert!((cam(&tiny) / cam(&unit) - 1e-2).abs() < 1e-4);
}

/// The regression: at 1e-2 the shadow rays' fixed near-origin offset
/// outgrew their relative margin and they hit their own light (13 %
/// darker); 1e4 checks the other end.
#[test]
fn the_cornell_box_renders_the_same_at_any_scale_on_the_cpu() {
    let (_, unit) = cornell_at(1.0, 32, 256, 1);
    let unit = render_cpu(&unit, 256, 2);
    for s in [1e-4, 1e-2, 1e4] {
        let (_, scene) = cornell_at(s, 32, 256, 2);
        check_same(&format!("path tracer, cpu, scale {s:e}"), &render_cpu(&scene, 256, 2), &unit);
    }
}

#[test]
fn the_cornell_box_renders_the_same_at_any_scale_on_the_gpu() {
    let Some(ctx) = gpu() else { return };
    let (_, unit) = cornell_at(1.0, 32, 256, 1);
    let unit = render_cpu(&unit, 256, 2);
    for s in [1e-4, 1e4] {
        let (_, scene) = cornell_at(s, 32, 256, 2);
        let film = render_gpu(ctx, &scene, 0, 256, &|_| {}).unwrap().0;
        check_same(&format!("path tracer, gpu, scale {s:e}"), &film, &unit);
    }
}

/// The photon mapper's radius "auto" follows the scene's size, so the
/// image (bias included) is the same at every scale: compared with the
/// unit-scale photon render of another seed.
#[test]
fn the_photon_mapper_renders_the_same_at_any_scale() {
    let settings = PhotonSettings { count: 20_000, passes: 2, gather_rays: 16, ..Default::default() };
    let (_, unit) = cornell_at(1.0, 32, 1, 1);
    let unit = render_photon_cpu(&unit, &settings, Some(2), &|_| {}).unwrap().0;
    for s in [1e-4, 1e-2, 1e4] {
        let (_, scene) = cornell_at(s, 32, 1, 2);
        let film = render_photon_cpu(&scene, &settings, Some(2), &|_| {}).unwrap().0;
        let (a, b) = (mean_luminance(&film), mean_luminance(&unit));
        eprintln!("photon mapper, scale {s:e}: mean {a:.5} vs {b:.5}");
        assert!(film.all_finite_non_negative());
        assert!(((a - b) / b).abs() < 0.03, "photon mapper at scale {s:e}: mean {a:.5} vs {b:.5} at scale 1");
    }
}
