//! Mitsuba 3 XML import (`scene::mitsuba`): Mitsuba's Cornell box as XML is
//! our Cornell box; every imported plugin maps as documented; what does not
//! map is an error at its element.

use liar_gpu::scene::{load_scene, LightDesc, MaterialDesc, SceneDesc, SkyDesc};

use crate::common::*;

/// Each shape as (geometry, material name, emission, flags): comparable
/// across files that list materials and shapes in other orders.
fn shapes_by_content(d: &SceneDesc) -> Vec<String> {
    let mut v: Vec<String> = d
        .shapes
        .iter()
        .map(|s| format!("{:?} {:?} {:?} {} {}", s.geometry, d.materials[s.material as usize], s.emission, s.flip_normals, s.two_sided))
        .collect();
    v.sort();
    v
}

#[test]
fn mitsubas_cornell_box_as_xml_is_our_cornell_box() {
    let xml = load("scenes/cornell_box.xml");
    let mut toml = load("scenes/cornell_box.toml");
    // The XML's settings: Mitsuba's 64 spp and max_depth 8.
    toml.render.spp = 64;
    toml.render.max_depth = 8;
    assert_eq!(xml.camera.position, toml.camera.position);
    assert_eq!((xml.camera.look_at - xml.camera.position).normalize(), (toml.camera.look_at - toml.camera.position).normalize());
    assert_eq!((xml.camera.up, xml.camera.fov_deg, xml.camera.width, xml.camera.height), (toml.camera.up, toml.camera.fov_deg, toml.camera.width, toml.camera.height));
    assert_eq!((xml.render.spp, xml.render.max_depth, xml.render.seed), (toml.render.spp, toml.render.max_depth, toml.render.seed));
    // The same shapes, bit for bit, in another order.
    assert_eq!(shapes_by_content(&xml), shapes_by_content(&toml));
    // So the same image: the shapes' order changes the BVH, which only
    // breaks ties on shared edges differently.
    let (_, a) = small(xml, 32, 8, 0);
    let (_, b) = small(toml, 32, 8, 0);
    let (fa, fb) = (render_cpu(&a, 8, 2), render_cpu(&b, 8, 2));
    let same = fa.sum.iter().zip(&fb.sum).filter(|(x, y)| x == y).count() as f64 / fa.sum.len() as f64;
    eprintln!("{:.4} of pixels bit-identical", same);
    assert!(same >= 0.98, "only {same:.4} of pixels are bit-identical");
    assert!(agreeing_pixels(&fa, &fb) >= 0.99);
}

#[test]
fn every_imported_plugin_maps_as_documented() {
    let d = load("tests/assets/mitsuba_features.xml");
    assert_eq!((d.camera.width, d.camera.height, d.render.spp, d.render.seed, d.render.max_depth), (40, 20, 4, 3, 1024));
    // fov_axis x (the default) on a 2:1 film: the vertical angle.
    let want = 2.0 * ((25f64).to_radians().tan() * 0.5).atan().to_degrees();
    assert!((d.camera.fov_deg as f64 - want).abs() < 1e-4, "fov {} against {want}", d.camera.fov_deg);
    let m = |name: &str| d.materials.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no material {name}")).1.clone();
    assert_eq!(m("floor"), MaterialDesc::Diffuse { albedo: [0.4, 0.5, 0.6] });
    // `$glass_ior` = bk7, ext_ior air: Mitsuba's table.
    assert_eq!(m("glass"), MaterialDesc::Dielectric { ior: 1.5046, ior_outside: 1.000277, medium: None });
    assert_eq!(m("pane"), MaterialDesc::ThinDielectric { ior: (1.5f64 / 1.000277) as f32, transmittance: [1.0; 3] });
    let gold = liar_gpu::scene::parse::CONDUCTOR_PRESETS.iter().find(|p| p.0 == "gold").unwrap();
    assert_eq!(m("gold"), MaterialDesc::Conductor { eta: gold.1, k: gold.2, alpha: [0.2, 0.2], tangent: None });
    assert_eq!(m("chrome"), MaterialDesc::Mirror { reflectance: [1.0; 3] });
    assert_eq!(m("plastic"), MaterialDesc::Plastic { albedo: [0.8, 0.1, 0.1], ior: (1.49f64 / 1.000277) as f32, alpha: 0.3 });
    assert_eq!(m("shiny"), MaterialDesc::Plastic { albedo: [0.25; 3], ior: (1.49f64 / 1.000277) as f32, alpha: 0.0 });
    assert_eq!(m("mitsuba_default"), MaterialDesc::Diffuse { albedo: [0.5; 3] });
    use liar_gpu::scene::Geometry;
    let count = |f: &dyn Fn(&Geometry) -> bool| d.shapes.iter().filter(|s| f(&s.geometry)).count();
    assert_eq!(count(&|g| matches!(g, Geometry::Instance { .. })), 2);
    assert_eq!(d.objects.len(), 1);
    assert_eq!(count(&|g| matches!(g, Geometry::Sphere { .. })), 2);
    let disk = d.shapes.iter().find_map(|s| match s.geometry {
        Geometry::Disk { center, radius, normal } => Some((center, radius, normal)),
        _ => None,
    });
    assert_eq!(disk, Some((glam::Vec3::new(1.5, 0.5, 0.0), 0.4, glam::Vec3::Z)));
    assert_eq!(d.shapes.iter().filter(|s| s.emission == Some([10.0, 9.0, 8.0])).count(), 1);
    assert!(matches!(d.lights[0], LightDesc::Point { intensity: [5.0, 5.0, 5.0], .. }));
    match d.lights[1] {
        LightDesc::Spot { cos_outer, cos_inner, linear_angle, .. } => assert!(linear_angle && cos_outer == cos_inner && (cos_outer - 25f32.to_radians().cos()).abs() < 1e-6),
        ref l => panic!("{l:?}"),
    }
    match d.lights[2] {
        LightDesc::Directional { direction, irradiance } => {
            assert!((direction - glam::Vec3::new(0.0, -1.0, -1.0).normalize()).length() < 1e-6 && irradiance == [0.5; 3]);
        }
        ref l => panic!("{l:?}"),
    }
    match &d.sky {
        Some(SkyDesc::Map { scale, map_to_world, .. }) => {
            assert_eq!(*scale, 0.5);
            assert!(map_to_world.abs_diff_eq(glam::Mat3::from_rotation_y(185f32.to_radians()), 1e-6));
        }
        s => panic!("{s:?}"),
    }
    // It renders, finite.
    let scene = liar_gpu::scene_data::build_scene(&d);
    assert!(render_cpu(&scene, 2, 2).all_finite_non_negative());
}

#[test]
fn convert_writes_the_toml_that_renders_the_same_scene() {
    let dir = output_dir().join("convert");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("features.toml");
    let (code, err) = cli(&["convert", "tests/assets/mitsuba_features.xml", "-o", out.to_str().unwrap()], &[]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("note:") && err.contains("one-sided"), "{err}");
    // Written elsewhere, its file names still find the mesh and the map.
    let toml = load_scene(&out).unwrap_or_else(|e| panic!("{e}"));
    let mut xml = load("tests/assets/mitsuba_features.xml");
    xml.path = toml.path.clone();
    assert_eq!(shapes_by_content(&toml), shapes_by_content(&xml));
    assert_eq!((&toml.camera, &toml.lights, &toml.render.spp), (&xml.camera, &xml.lights, &xml.render.spp));
    // Printed to stdout without -o.
    let (code, text) = cli(&["convert", "scenes/cornell_box.xml"], &[]);
    assert_eq!(code, Some(0));
    assert!(text.contains("[materials.\"green-wall\"]") || text.contains("material = \"green\""), "{text}");
}

/// Imports `body` inside a minimal scene and returns the error.
fn import_error(body: &str) -> String {
    let text = format!(
        "<scene version=\"3.0.0\">\n<sensor type=\"perspective\"><float name=\"fov\" value=\"40\"/><film type=\"hdrfilm\"><integer name=\"width\" value=\"8\"/><integer name=\"height\" value=\"8\"/></film></sensor>\n{body}\n</scene>\n"
    );
    let path = output_dir().join("bad_mitsuba.xml");
    std::fs::write(&path, text).unwrap();
    match load_scene(&path) {
        Ok(_) => panic!("accepted: {body}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn what_does_not_map_is_an_error_at_its_element() {
    for (body, says) in [
        ("<bsdf type=\"roughdielectric\" id=\"g\"/>", "BSDF `roughdielectric` is not imported"),
        ("<bsdf type=\"diffuse\" id=\"g\"><float name=\"glow\" value=\"1\"/></bsdf>", "`glow` of the diffuse BSDF is not imported"),
        ("<bsdf type=\"roughconductor\" id=\"g\"><string name=\"material\" value=\"Au\"/></bsdf>", "Beckmann"),
        ("<bsdf type=\"diffuse\" id=\"g\"><texture type=\"bitmap\" name=\"reflectance\"/></bsdf>", "a texture inside a diffuse BSDF is not imported"),
        ("<bsdf type=\"diffuse\" id=\"g\"><rgb name=\"reflectance\" value=\"$colour\"/></bsdf>", "`$colour` has no value"),
        ("<shape type=\"serpentine\"/>", "shape `serpentine` is not imported"),
        ("<shape type=\"sphere\"><transform name=\"to_world\"><scale x=\"2\"/></transform></shape>", "a sphere's to_world must keep it a sphere"),
        ("<shape type=\"cube\"><ref id=\"nowhere\"/></shape>", "no <bsdf id=\"nowhere\">"),
        ("<emitter type=\"spot\"><float name=\"beam_width\" value=\"30\"/></emitter>", "beam_width = 30° with cutoff_angle 20°"),
        ("<emitter type=\"skysun\"/>", "emitter `skysun` is not imported"),
        ("<integrator type=\"volpath\"/>", "integrator `volpath` is not imported"),
        ("<medium type=\"homogeneous\"/>", "<medium> is not imported"),
    ] {
        let e = import_error(body);
        assert!(e.contains(says), "{body}: {e}");
        // Located: the element's line (3) in the file.
        assert!(e.contains("bad_mitsuba.xml:3:"), "{body}: not located: {e}");
    }
    let path = output_dir().join("broken.xml");
    std::fs::write(&path, "<scene version=\"3.0.0\">\n<shape type=\"cube\">\n</scene>\n").unwrap();
    let e = load_scene(&path).unwrap_err().to_string();
    assert!(e.contains("not well-formed XML") && e.contains("broken.xml:3:"), "{e}");
}
