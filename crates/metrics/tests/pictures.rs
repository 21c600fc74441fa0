//! The pictures decoded again: size, legend (colour bar ends and labels)
//! and the colours at known values, against the colour scale.

use daylight_metrics::hdr::HdrImage;
use daylight_metrics::plot::{
    grid_map, luminance_map, ramp, temporal_cell_centre, temporal_map, ColorScale, Layout,
};

fn decode(path: &std::path::Path) -> image::RgbImage {
    image::open(path).unwrap().to_rgb8()
}

fn px(img: &image::RgbImage, (x, y): (u32, u32)) -> [u8; 3] {
    img.get_pixel(x, y).0
}

/// The colour bar runs from the min colour (bottom) to the max (top), and
/// dark label text sits to its right.
fn check_legend(img: &image::RgbImage, l: &Layout) {
    let (x0, y0, x1, y1) = l.legend;
    let xm = (x0 + x1) / 2;
    assert_eq!(px(img, (xm, y1)), ramp(0.0));
    assert_eq!(px(img, (xm, y0)), ramp(1.0));
    let dark = (x1 + 6..(x1 + 60).min(img.width()))
        .flat_map(|x| (y0.saturating_sub(10)..y1 + 6).map(move |y| (x, y)))
        .filter(|&p| px(img, p).iter().all(|&c| c < 100))
        .count();
    assert!(dark > 40, "no legend labels drawn ({dark} dark pixels)");
}

#[test]
fn grid_map_colours_each_sensor_by_its_value() {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("da.png");
    // A 4 x 3 grid, 0.5 m apart, values 0..=110 (clamped above 100).
    let pts: Vec<(f64, f64)> = (0..12)
        .map(|i| ((i % 4) as f64 * 0.5, (i / 4) as f64 * 0.5))
        .collect();
    let vals: Vec<f64> = (0..12).map(|i| i as f64 * 10.0).collect();
    let scale = ColorScale::linear(0.0, 100.0);
    let l = grid_map(&path, &pts, &vals, &scale, "DA 300 lux", "%").unwrap();
    let img = decode(&path);
    assert_eq!((img.width(), img.height()), (l.width, l.height));
    for (i, &c) in l.points.iter().enumerate() {
        assert_eq!(px(&img, c), scale.color(vals[i]), "sensor {i}");
    }
    // Sensor 0 (x 0, y 0) is bottom left of sensor 11 (x 1.5, y 1).
    assert!(l.points[0].0 < l.points[11].0 && l.points[0].1 > l.points[11].1);
    assert_eq!(px(&img, l.points[11]), ramp(1.0));
    check_legend(&img, &l);
    assert!(grid_map(&path, &pts, &vals[..3], &scale, "", "").is_err());
}

#[test]
fn temporal_map_cells_follow_day_and_hour() {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("t.png");
    let series: Vec<f64> = (0..8760)
        .map(|i| if i % 24 == 12 { (i / 24) as f64 } else { 0.0 })
        .collect();
    let scale = ColorScale::linear(0.0, 364.0);
    let l = temporal_map(&path, &series, &scale, "sensor 3", "lux").unwrap();
    let img = decode(&path);
    assert_eq!((img.width(), img.height()), (l.width, l.height));
    assert_eq!(px(&img, temporal_cell_centre(0, 12)), ramp(0.0));
    assert_eq!(px(&img, temporal_cell_centre(182, 12)), scale.color(182.0));
    assert_eq!(px(&img, temporal_cell_centre(364, 12)), ramp(1.0));
    assert_eq!(px(&img, temporal_cell_centre(364, 3)), ramp(0.0));
    check_legend(&img, &l);
    assert!(temporal_map(&path, &series[..100], &scale, "", "").is_err());
}

#[test]
fn luminance_map_of_the_test_picture() {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("lum.png");
    let img = HdrImage::new(16, 8, None);
    let mut lum = vec![10.0; 128];
    lum[4 * 16 + 8] = 10000.0; // the centre pixel
    let mask: Vec<bool> = (0..128).map(|i| i != 0).collect();
    let scale = ColorScale::log(10.0, 10000.0);
    let l = luminance_map(
        &path,
        img.width,
        img.height,
        &lum,
        Some(&mask),
        &scale,
        "hour 12",
    )
    .unwrap();
    let png = decode(&path);
    assert_eq!((png.width(), png.height()), (l.width, l.height));
    assert_eq!(px(&png, l.points[0]), ramp(1.0));
    // The masked corner is black; the rest is the bottom of the scale.
    let (x0, y0, _, _) = l.plot;
    assert_eq!(px(&png, (x0 + 1, y0 + 1)), [0, 0, 0]);
    assert_eq!(px(&png, (l.plot.2 - 2, l.plot.3 - 2)), ramp(0.0));
    check_legend(&png, &l);
}
