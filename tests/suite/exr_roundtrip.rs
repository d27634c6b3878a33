//! EXR and PNG output.

use liar_gpu::film::Film;
use liar_gpu::image_io::{read_exr, srgb_encode, write_exr, write_output};

use crate::common::output_dir;

#[test]
fn exr_round_trip_preserves_mean_and_variance() {
    let mut film = Film::new(5, 3);
    film.spp = 4;
    for (i, (s, q)) in film.sum.iter_mut().zip(film.sum_sq.iter_mut()).enumerate() {
        let x = i as f32 * 0.37 + 1e-3;
        *s = [x, 2.0 * x, 1e6 * x, 0.0];
        *q = [x * x, 4.0 * x * x + 1.0, 1e12 * x * x, 0.0];
    }
    let path = output_dir().join("roundtrip.exr");
    write_exr(&path, &film).unwrap();
    let (w, h, mean, var) = read_exr(&path).unwrap();
    assert_eq!((w, h), (5, 3));
    assert_eq!(mean, film.mean(), "row 0 stays at the top, floats are exact");
    assert_eq!(var.unwrap(), film.variance_of_mean());
}

#[test]
fn png_is_srgb_encoded_and_clamped() {
    assert_eq!(srgb_encode(0.0), 0.0);
    assert!((srgb_encode(2.0) - 1.0).abs() < 1e-6);
    assert!((srgb_encode(0.5) - 0.7354).abs() < 1e-3);
    let mut film = Film::new(2, 1);
    film.spp = 1;
    film.sum = vec![[0.5, 0.0, 7.0, 0.0], [-1.0, 0.2159, 1.0, 0.0]];
    let path = output_dir().join("srgb.png");
    write_output(&path, &film).unwrap();
    let img = image::open(&path).unwrap().to_rgb8();
    assert_eq!(img.get_pixel(0, 0).0, [188, 0, 255]);
    assert_eq!(img.get_pixel(1, 0).0, [0, 128, 255]);
}
