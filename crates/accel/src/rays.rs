//! Rays for views and sensors, in the form the BVH and the shader take.
//!
//! View rays come from [`daylight_scene::view::ViewSetup`] (identical to
//! vwrays: same order, pixel centres, no jitter); pixels outside a fisheye's
//! circle have no ray. A view's aft clipping plane becomes the ray's
//! `tmax`; the fore plane is already in the origin. Sensor rays start at
//! the sensor and point along its (normalised) direction.

use crate::bvh::Ray;
use daylight_scene::sensors::Sensor;
use daylight_scene::view::{ViewRay, ViewSetup};

fn f32v(a: [f64; 3]) -> [f32; 3] {
    [a[0] as f32, a[1] as f32, a[2] as f32]
}

/// The ray of a view ray (unit direction; `tmax` from the aft plane).
pub fn from_view_ray(r: &ViewRay) -> Ray {
    Ray {
        origin: f32v(r.origin),
        dir: f32v(r.dir),
        tmin: 0.0,
        tmax: if r.max_dist > 0.0 {
            r.max_dist as f32
        } else {
            f32::INFINITY
        },
    }
}

/// Every pixel's ray, in vwrays order (top scanline first); `None` for
/// pixels outside a fisheye's circle.
pub fn view_rays(view: &ViewSetup, xres: usize, yres: usize) -> Vec<Option<Ray>> {
    view.pixel_rays(xres, yres)
        .iter()
        .map(|r| r.as_ref().map(from_view_ray))
        .collect()
}

/// One ray per sensor, along its direction normalised.
pub fn sensor_rays(sensors: &[Sensor]) -> Vec<Ray> {
    sensors
        .iter()
        .map(|s| {
            let l = (s.dir[0] * s.dir[0] + s.dir[1] * s.dir[1] + s.dir[2] * s.dir[2]).sqrt();
            Ray::new(f32v(s.pos), f32v(s.dir.map(|c| c / l)), 0.0)
        })
        .collect()
}
