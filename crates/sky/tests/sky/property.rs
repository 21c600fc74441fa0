//! Property tests of the sun's energy (issue 9; `property_*`): for random
//! sites, times and irradiances, the sun-only matrix holds exactly the
//! weather's direct normal irradiance, and the ground row the global
//! horizontal. (The diffuse sky's hemispherical integral is
//! `integral::property_sky_integral_is_the_diffuse`.)

use std::f64::consts::PI;

use daylight_sky::solar::{jdate, radiance_position};
use daylight_sky::{sky_matrix, Quantity, ReinhartSky, SkyOptions};
use proptest::prelude::*;

use crate::hard_cases::wea;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn property_sun_energy_is_the_direct_normal(
        lat in -80.0f64..80.0,
        month in 1u32..=12,
        day in 1u32..=28,
        hour in 0.5f64..23.5,
        dni in 1.0f64..1100.0,
        dhi in 0.0f64..500.0,
        n in 1usize..=4,
    ) {
        let lon = 3. * lat; // any longitude, meridian near it
        let w = wea(lat, lon, (lon / 15.).round() * 15., &[(month, day, hour, dni, dhi)]);
        let r = &w.records[0];
        let alt = radiance_position(&w.location.site(), jdate(r.month, r.day), r.hour).altitude;
        prop_assume!(alt > 0.);
        // solar units: radiance in W sr-1 m-2, efficacy 179 both ways
        let base = SkyOptions { subdivision: n, quantity: Quantity::Solar, ..SkyOptions::default() };
        let sky = ReinhartSky::new(n).unwrap();
        let sun = sky_matrix(&w, &base.clone().sun_only()).unwrap();
        let mut e = 0.0f64;
        for p in 0..sky.len() {
            let v = sun.value(p, 0);
            prop_assert!(v.iter().all(|x| x.is_finite() && *x >= 0.));
            e += v[1] as f64 * sky.solid_angle(p) as f64;
        }
        prop_assert!((e - r.direct).abs() <= 1e-4 * r.direct, "sun {} vs DNI {}", e, r.direct);
        // five-phase: one patch, the radiance of a 0.533 degree disk
        let five = sky_matrix(&w, &base.clone().sun_only().five_phase(0.533).unwrap()).unwrap();
        let disk = PI * (0.533 * PI / 360.0f64).powi(2);
        let e5: f64 = (0..sky.len()).map(|p| five.value(p, 0)[1] as f64).sum::<f64>() * disk;
        prop_assert!((e5 - r.direct).abs() <= 1e-4 * r.direct, "five-phase {} vs DNI {}", e5, r.direct);
        // ground: (E_diffuse + E_direct sin(alt)) / pi x reflectance 0.2
        let full = sky_matrix(&w, &base).unwrap();
        let g = (r.diffuse + r.direct * alt.sin()) / PI * 0.2;
        let got = full.value(0, 0)[1] as f64;
        prop_assert!((got - g).abs() <= 1e-5 * g.max(1e-3), "ground {} vs {}", got, g);
    }
}
