//! The diffuse sky integrated over the hemisphere (cosine-weighted) gives
//! back the diffuse horizontal irradiance of the weather.

use daylight_sky::solar::{jdate, radiance_position};
use daylight_sky::{perez, sky_matrix, Quantity, ReinhartSky, SkyOptions};
use proptest::prelude::*;

use crate::hard_cases::wea;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn property_sky_integral_is_the_diffuse(
        lat in -66.0f64..66.0,
        month in 1u32..=12,
        day in 1u32..=28,
        hour in 0.5f64..23.5,
        dni in 0.0f64..1000.0,
        dhi in 1.0f64..500.0,
        n in 1usize..=3,
    ) {
        let lon = -lat; // any longitude; meridian close to it
        let w = wea(lat, lon, (lon / 15.).round() * 15., &[(month, day, hour, dni, dhi)]);
        let o = SkyOptions {
            subdivision: n,
            quantity: Quantity::Solar,
            sky_color: [1., 1., 1.],
            ..SkyOptions::default()
        }
        .sky_only();
        let m = sky_matrix(&w, &o).unwrap();
        let sky = ReinhartSky::new(n).unwrap();
        let mut e = 0.0f64;
        for p in 1..sky.len() {
            let v = m.value(p, 0);
            prop_assert!(v.iter().all(|x| x.is_finite() && *x >= 0.));
            e += v[1] as f64 * (sky.altitude(p) as f64).sin() * sky.solid_angle(p) as f64;
        }
        // radiance is W sr-1 m-2 of "visible" units: x 179 / 179 for solar output
        let dh = w.records[0].diffuse;
        prop_assert!((e - dh).abs() <= 0.01 * dh, "integral {} vs diffuse {}", e, dh);

        // visible radiance: 179 x the integral is the Perez diffuse illuminance (lux)
        let vis = sky_matrix(&w, &SkyOptions { quantity: Quantity::Visible, ..o }).unwrap();
        let ev: f64 = (1..sky.len())
            .map(|p| {
                vis.value(p, 0)[1] as f64 * (sky.altitude(p) as f64).sin() * sky.solid_angle(p) as f64
            })
            .sum::<f64>()
            * 179.;
        let r = &w.records[0];
        let jd = jdate(r.month, r.day);
        let alt = radiance_position(&w.location.site(), jd, r.hour).altitude;
        let lux = perez::condition(alt, jd, 11.0, r.direct, r.diffuse, false).diffuse_illuminance;
        prop_assert!((ev - lux).abs() <= 0.01 * lux, "integral {} lux vs {} lux", ev, lux);
        // Perez 1990 diffuse efficacies stay within 30..250 lm/W
        prop_assert!(lux > 30. * dh && lux < 250. * dh, "efficacy {}", lux / dh);
    }
}
