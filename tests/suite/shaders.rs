//! Shader composition and layout, with naga only (no GPU needed).

use std::collections::BTreeSet;

use liar_gpu::gpu::compose::{compose, validate, Features};
use liar_gpu::gpu::kernels::{ALL, SOURCES};

use crate::common::repo;

#[test]
fn every_composed_variant_validates() {
    let mut count = 0;
    for (kernel, entry) in ALL {
        for f in Features::all_variants() {
            let wgsl = compose(kernel, &f).unwrap_or_else(|e| panic!("{kernel} {:?}: {e}", f.names()));
            let module = validate(&wgsl).unwrap_or_else(|e| panic!("{kernel} with {:?}:\n{e}", f.names()));
            assert!(module.entry_points.iter().any(|e| e.name == *entry), "{kernel}: no entry point {entry}");
            count += 1;
        }
    }
    assert_eq!(count, ALL.len() * Features::all_variants().len());
}

#[test]
fn every_shader_file_is_embedded() {
    let root = repo().join("shaders");
    let mut on_disk = BTreeSet::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "wgsl") {
                on_disk.insert(p.strip_prefix(&root).unwrap().to_string_lossy().replace('\\', "/"));
            }
        }
    }
    let embedded: BTreeSet<String> = SOURCES.iter().map(|(p, _)| p.to_string()).collect();
    assert_eq!(on_disk, embedded, "src/gpu/kernels.rs must list exactly the files under shaders/");
}

#[test]
fn features_switch_code_in_and_out() {
    let none = compose("integrator/path.wgsl", &Features::default()).unwrap();
    let all = compose("integrator/path.wgsl", &Features::all()).unwrap();
    assert!(!none.contains("fn intersect_sphere") && all.contains("fn intersect_sphere"));
    assert!(!none.contains("fn diffuse_eval") && all.contains("fn diffuse_eval"));
    assert!(!none.contains("LIGHT_SKY)") && all.contains("LIGHT_SKY)"));
    // The Cornell box has no spheres and no sky.
    let cb = liar_gpu::scene_data::build_scene(&crate::common::load("scenes/cornell_box.toml"));
    assert_eq!(Features::of_scene(&cb).names(), vec!["BVH_CWBVH", "MAT_DIFFUSE"]);
}

/// With `LEAF_WORDS` the CWBVH tests the primitives stored beside its
/// references (leaf words); without, it reads each reference's triangle.
#[test]
fn leaf_words_switch_the_leaf_test() {
    let leaf = |names: &[&'static str]| {
        let f = Features(names.iter().copied().chain(["BVH_CWBVH"]).collect());
        compose("integrator/path.wgsl", &f).unwrap().contains("leaf_word(3u * i + 1u)")
    };
    assert!(leaf(&["LEAF_WORDS"]) && leaf(&["LEAF_WORDS", "HOT_GEOMETRY"]));
    assert!(!leaf(&[]) && !leaf(&["HOT_GEOMETRY"]) && !leaf(&["SPLIT_GEOMETRY"]));
}

#[test]
fn composer_reports_bad_directives() {
    // Unknown files and unbalanced conditionals are errors, not silent output.
    assert!(compose("no/such.wgsl", &Features::default()).is_err());
}

/// The chunk bindings that `SPLIT_GEOMETRY` declares in
/// shared/bindings.wgsl are the ones the upload creates
/// (`gpu::upload`: `GEOMETRY_CHUNKS` chunks per array, the first at the
/// array's own binding), for both node layouts.
#[test]
fn split_geometry_bindings_match_the_upload() {
    use liar_gpu::gpu::upload::{GEOMETRY_CHUNKS, NODE_CHUNK_BINDING, OUTPUT_BINDING, TRIANGLE_CHUNK_BINDING};
    for cwbvh in [false, true] {
        let mut f = Features(["SPLIT_GEOMETRY"].into_iter().collect());
        if cwbvh {
            f.0.insert("BVH_CWBVH");
        }
        let module = validate(&compose("integrator/path.wgsl", &f).unwrap()).unwrap();
        let got: BTreeSet<u32> = module.global_variables.iter().filter_map(|(_, g)| g.binding.as_ref().map(|b| b.binding)).collect();
        let mut want: BTreeSet<u32> = (0..=OUTPUT_BINDING).collect();
        want.extend((1..GEOMETRY_CHUNKS).map(|k| TRIANGLE_CHUNK_BINDING + k - 1));
        want.extend((1..GEOMETRY_CHUNKS).map(|k| NODE_CHUNK_BINDING + k - 1));
        assert_eq!(got, want, "CWBVH {cwbvh}");
    }
}

/// The ray-query probe's kernel (`benches/ray_query_probe.wgsl`) parses
/// and validates with ray queries allowed, and declares its ray queries
/// outside every loop: lavapipe (Mesa 25.0.7) fails to create a pipeline
/// whose ray query is declared in a loop body, where naga zero-initialises
/// it with a store, and wgpu then loses the device.
#[test]
fn ray_query_probe_validates_with_its_queries_at_function_scope() {
    let src = std::fs::read_to_string(repo().join("benches/ray_query_probe.wgsl")).unwrap();
    let module = naga::front::wgsl::parse_str(&src).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&src)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::RAY_QUERY)
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&src)));
    let mut depth = 0i32;
    let mut queries = 0;
    for line in src.lines().map(str::trim).filter(|l| !l.starts_with("//")) {
        if line.contains(": ray_query;") {
            assert_eq!(depth, 1, "a ray query declared inside a block of main: {line}");
            queries += 1;
        }
        depth += line.matches('{').count() as i32 - line.matches('}').count() as i32;
    }
    assert_eq!(queries, 2, "the probe's two ray queries (path and shadow)");
}
