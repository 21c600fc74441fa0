//! Numerical stability suite of the sky (issue 9; every test named
//! `stability_*`): the sun at and just below the horizon, DNI at night and
//! DHI = 0, polar day and night at Longyearbyen, and NaN or overflowing
//! numbers in weather files reported with their line. References are
//! independent of the crate: patch centres from the formulas of
//! docs/conventions.md ("Sky patches"), nearest patches by brute force,
//! the declination bound of the altitude.

use std::f64::consts::PI;

use daylight_sky::solar::{jdate, radiance_position, Site};
use daylight_sky::{perez, sky_matrix, sun_compact, weather, SkyOptions, Weather};

use crate::common::{assert_clean, fixture, Sky};
use crate::hard_cases::wea;

/// Patch centre directions of MF:n from docs/conventions.md, "Sky
/// patches" (row 0, the ground, is `None`): band height alpha = (pi/2) /
/// (7n + 0.5), band i has n [30,30,24,24,18,12,6][i/n] patches at altitude
/// alpha (i + 0.5), azimuth 2 pi j / count from north turning east; the
/// last is the zenith.
fn centres(n: usize) -> Vec<Option<[f64; 3]>> {
    const COUNTS: [usize; 7] = [30, 30, 24, 24, 18, 12, 6];
    let alpha = (PI / 2.) / (7. * n as f64 + 0.5);
    let mut v = vec![None];
    for i in 0..7 * n {
        let count = n * COUNTS[i / n];
        let alt = alpha * (i as f64 + 0.5);
        for j in 0..count {
            let az = 2. * PI * j as f64 / count as f64;
            v.push(Some([
                alt.cos() * az.sin(),
                alt.cos() * az.cos(),
                alt.sin(),
            ]));
        }
    }
    v.push(Some([0., 0., 1.]));
    assert_eq!(v.len(), 144 * n * n + 2);
    v
}

/// Sky patches by decreasing cosine to `d` (brute force over `centres`).
fn nearest(centres: &[Option<[f64; 3]>], d: [f64; 3]) -> Vec<(usize, f64)> {
    let mut v: Vec<(usize, f64)> = centres
        .iter()
        .enumerate()
        .filter_map(|(p, c)| c.map(|c| (p, c[0] * d[0] + c[1] * d[1] + c[2] * d[2])))
        .collect();
    v.sort_by(|a, b| b.1.total_cmp(&a.1));
    v
}

/// Solid angles from docs/conventions.md: 2 pi (sin a(i+1) - sin a i) /
/// count, the zenith 2 pi (1 - cos(alpha / 2)).
fn solid_angles(n: usize) -> Vec<f64> {
    const COUNTS: [usize; 7] = [30, 30, 24, 24, 18, 12, 6];
    let alpha = (PI / 2.) / (7. * n as f64 + 0.5);
    let mut v = vec![2. * PI];
    for i in 0..7 * n {
        let count = n * COUNTS[i / n];
        let w =
            2. * PI * ((alpha * (i + 1) as f64).sin() - (alpha * i as f64).sin()) / count as f64;
        v.extend(std::iter::repeat_n(w, count));
    }
    v.push(2. * PI * (1. - (alpha / 2.).cos()));
    v
}

/// The clock hour on 3/21 (Oakland) at which the Radiance sun altitude is
/// `target_deg`, in the evening, by bisection.
fn evening_hour_at(site: &Site, target_deg: f64) -> f64 {
    let alt = |h: f64| {
        radiance_position(site, jdate(3, 21), h)
            .altitude
            .to_degrees()
    };
    let (mut lo, mut hi) = (14.0, 22.0); // alt(lo) > target > alt(hi)
    assert!(alt(lo) > target_deg && alt(hi) < target_deg);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if alt(mid) > target_deg {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn stability_sun_at_the_horizon_and_a_tenth_below() {
    let site = Site::from_degrees(37.72, 122.22, 120.);
    for target in [0.0, -0.1] {
        let hour = evening_hour_at(&site, target);
        let pos = radiance_position(&site, jdate(3, 21), hour);
        assert!((pos.altitude.to_degrees() - target).abs() < 1e-9);
        let (dni, dhi) = (600., 20.);
        let w = wea(37.72, 122.22, 120., &[(3, 21, hour, dni, dhi)]);
        // the .wea stores the hour with 3 decimals: take the sun of the record
        let pos = radiance_position(&site, jdate(3, 21), w.records[0].hour);
        let dir = pos.direction();
        let direct =
            perez::condition(pos.altitude, jdate(3, 21), 11.0, dni, dhi, false).direct_illuminance;
        assert!(
            direct > 0.,
            "{target} deg: a clear sun still has direct light"
        );
        for n in [1, 6] {
            let base = SkyOptions {
                subdivision: n,
                ..SkyOptions::default()
            };
            let full = sky_matrix(&w, &base).unwrap();
            assert_clean(&full);
            // 4-patch sun: the 4 nearest centres, weights 1 / (1.002 - cos)
            let sun = sky_matrix(&w, &base.clone().sun_only()).unwrap();
            assert_clean(&sun);
            let near = nearest(&centres(n), dir);
            let wt: Vec<f64> = near[..4].iter().map(|&(_, c)| 1. / (1.002 - c)).collect();
            let wsum: f64 = wt.iter().sum();
            let dom = solid_angles(n);
            assert!(
                near[0].0 <= 30 * n,
                "{target} deg MF:{n}: sun in patch {}",
                near[0].0
            );
            for (k, &(p, _)) in near[..4].iter().enumerate() {
                let want = wt[k] / wsum * direct / 179. / dom[p];
                let got = sun.value(p, 0)[1] as f64;
                assert!(
                    (got - want).abs() <= 1e-4 * want,
                    "{target} deg MF:{n} patch {p}: {got} vs {want}"
                );
            }
            let lit = (0..sun.patches())
                .filter(|&p| sun.value(p, 0) != [0.; 3])
                .count();
            assert_eq!(lit, 4, "{target} deg MF:{n}: only the 4 nearest patches");
            // five-phase: the one nearest patch, over the 0.533 degree disk
            let o5 = base.sun_only().five_phase(0.533).unwrap();
            let disk = PI * (0.533 * PI / 360.0f64).powi(2);
            let five = sky_matrix(&w, &o5).unwrap();
            assert_clean(&five);
            let compact = sun_compact(&w, &o5).unwrap();
            assert_eq!(compact.len(), 1);
            assert_eq!(compact[0].patch, near[0].0, "{target} deg MF:{n}");
            let want = direct / 179. / disk;
            let got = five.value(near[0].0, 0)[1] as f64;
            assert!((got - want).abs() <= 1e-4 * want, "{got} vs {want}");
            assert!((compact[0].rgb[1] as f64 - want).abs() <= 1e-4 * want);
        }
    }
}

#[test]
fn stability_dhi_zero_keeps_the_sun_and_zeroes_the_sky() {
    // noon and a low morning sun, clear with no diffuse at all
    let w = wea(
        37.72,
        122.22,
        120.,
        &[(6, 21, 12.5, 800., 0.), (6, 21, 6.5, 150., 0.)],
    );
    let site = w.location.site();
    for n in [1, 2] {
        let o = SkyOptions {
            subdivision: n,
            ..SkyOptions::default()
        };
        let m = sky_matrix(&w, &o).unwrap();
        assert_clean(&m);
        for (s, r) in w.records.iter().enumerate() {
            let pos = radiance_position(&site, jdate(r.month, r.day), r.hour);
            let c = perez::condition(pos.altitude, jdate(6, 21), 11.0, r.direct, 0., false);
            assert_eq!(c.diffuse_illuminance, 0.);
            // ground: E_direct sin(alt) / pi / 179 x 0.2, nothing diffuse
            let g = c.direct_illuminance * pos.altitude.sin() / PI / 179. * 0.2;
            let got = m.value(0, s)[1] as f64;
            assert!((got - g).abs() <= 1e-5 * g, "ground {got} vs {g}");
            // the sky without the sun is exactly zero
            let sky = sky_matrix(&w, &o.clone().sky_only()).unwrap();
            assert!((1..sky.patches()).all(|p| sky.value(p, s) == [0.; 3]));
            // and the sun patches hold the whole direct illuminance
            let e: f64 = (1..m.patches())
                .map(|p| m.value(p, s)[1] as f64 * solid_angles(n)[p])
                .sum::<f64>()
                * 179.;
            let want = c.direct_illuminance;
            assert!((e - want).abs() <= 1e-4 * want, "{e} vs {want}");
        }
    }
}

#[test]
fn stability_dni_at_night_is_warned_and_stays_finite() {
    // 2 a.m. in January with a (bogus) clear direct beam
    let w = wea(
        37.72,
        122.22,
        120.,
        &[(1, 1, 2.5, 700., 0.), (1, 1, 3.5, 700., 30.)],
    );
    let warn = w
        .warnings
        .iter()
        .find(|x| x.kind == daylight_sky::WarningKind::DirectWithSunDown)
        .expect("direct irradiance with the sun down is warned");
    assert_eq!((warn.count, warn.first_line), (2, 7));
    for n in [1, 6] {
        let o = SkyOptions {
            subdivision: n,
            ..SkyOptions::default()
        };
        for o in [
            o.clone(),
            o.clone().sun_only(),
            o.sun_only().five_phase(0.533).unwrap(),
        ] {
            assert_clean(&sky_matrix(&w, &o).unwrap());
        }
    }
    // -u drops both steps: the sun is far below the horizon
    let u = SkyOptions {
        sun_hours_only: true,
        ..SkyOptions::default()
    };
    assert_eq!(sky_matrix(&w, &u).unwrap().steps(), 0);
}

/// Longyearbyen, Svalbard: 78.22 N 15.63 E, CET. Every hour of a year with
/// the same (bogus at night) irradiance, so that only the sun decides.
fn longyearbyen() -> Weather {
    let days = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    let mut steps = Vec::new();
    for (m, &nd) in days.iter().enumerate() {
        for d in 1..=nd {
            for h in 0..24 {
                steps.push((m as u32 + 1, d, h as f64 + 0.5, 300., 60.));
            }
        }
    }
    wea(78.22, -15.63, -15., &steps)
}

#[test]
fn stability_polar_day_and_night_at_78_north() {
    let w = longyearbyen();
    assert_eq!(w.records.len(), 8760);
    let site = w.location.site();
    let lat = 78.22f64;
    // Radiance's declination (docs/conventions.md, "Solar position"); over
    // a day the altitude stays within [lat + dec - 90, 90 - |lat - dec|]
    let dec = |jd: i32| (0.4093 * (2. * PI * (jd - 81) as f64 / 365.).sin()).to_degrees();
    let (mut night, mut day) = (Vec::new(), Vec::new());
    for (i, r) in w.records.iter().enumerate() {
        let jd = jdate(r.month, r.day);
        let alt = radiance_position(&site, jd, r.hour).altitude.to_degrees();
        let (lo, hi) = (lat + dec(jd) - 90., 90. - (lat - dec(jd)).abs());
        assert!(
            alt >= lo - 1e-6 && alt <= hi + 1e-6,
            "{}/{} {}: {alt} not in [{lo}, {hi}]",
            r.month,
            r.day,
            r.hour
        );
        if hi < -1. {
            night.push(i);
            assert!(
                alt < -0.2665,
                "polar night {}/{} {}: sun at {alt}",
                r.month,
                r.day,
                r.hour
            );
        }
        if lo > 1. {
            day.push(i);
            assert!(
                alt > 0.,
                "polar day {}/{} {}: sun at {alt}",
                r.month,
                r.day,
                r.hour
            );
        }
    }
    // about Nov 1 .. Feb 10 and Apr 25 .. Aug 15
    assert!(
        night.len() > 80 * 24 && day.len() > 90 * 24,
        "{} {}",
        night.len(),
        day.len()
    );
    for n in [1, 2] {
        let o = SkyOptions {
            subdivision: n,
            ..SkyOptions::default()
        };
        let m = sky_matrix(&w, &o).unwrap();
        assert_clean(&m);
        let sun = sky_matrix(&w, &o.clone().sun_only()).unwrap();
        assert_clean(&sun);
        // polar day: a sun in the sky every hour, where the brute force puts
        // it (every 5th hour: the brute force is slow in a debug build)
        let c = centres(n);
        for &i in day.iter().step_by(5) {
            let r = &w.records[i];
            let d = radiance_position(&site, jdate(r.month, r.day), r.hour).direction();
            let near = nearest(&c, d);
            let p = near[0].0;
            let peak = (1..sun.patches())
                .max_by(|&a, &b| sun.value(a, i)[1].total_cmp(&sun.value(b, i)[1]))
                .unwrap();
            assert!(
                sun.value(p, i)[1] > 0.,
                "{}/{} {}: no sun",
                r.month,
                r.day,
                r.hour
            );
            // the largest value is the nearest patch or a smaller neighbour
            // of it (the weights favour the nearest, the solid angles vary)
            assert!(
                sun.value(peak, i)[1] > 0. && near[..4].iter().any(|x| x.0 == peak),
                "{}/{} {}: peak {peak}",
                r.month,
                r.day,
                r.hour
            );
        }
        // polar night: the (bogus) direct beam puts no sun anywhere
        for &i in &night {
            assert!((0..sun.patches()).all(|p| sun.value(p, i) == [0.; 3]));
        }
        // -u keeps every polar-day hour and no polar-night hour
        let u = sky_matrix(
            &w,
            &SkyOptions {
                sun_hours_only: true,
                ..o
            },
        )
        .unwrap();
        assert_clean(&u);
        for i in &day {
            assert!(u.records.binary_search(i).is_ok());
        }
        for i in &night {
            assert!(u.records.binary_search(i).is_err());
        }
    }
    // five-phase: a sun entry every polar-day hour, none in polar night
    let o5 = SkyOptions {
        subdivision: 6,
        ..SkyOptions::default()
    }
    .sun_only()
    .five_phase(0.533)
    .unwrap();
    let suns = sun_compact(&w, &o5).unwrap();
    for s in &suns {
        assert!(s.rgb.iter().all(|v| v.is_finite() && *v >= 0.));
    }
    let c6 = centres(6);
    for i in day.iter().step_by(5) {
        let s = suns
            .iter()
            .find(|s| s.record == *i)
            .expect("a sun every polar-day hour");
        let r = &w.records[*i];
        let d = radiance_position(&site, jdate(r.month, r.day), r.hour).direction();
        assert_eq!(s.patch, nearest(&c6, d)[0].0);
    }
}

/// A `.wea` text with one data line replaced.
fn wea_text(line: &str) -> String {
    format!(
        "place Test\nlatitude 37.72\nlongitude 122.22\ntime_zone 120\nsite_elevation 0\nweather_data_file_units 1\n6 21 12.5 500 100\n{line}\n6 21 14.5 500 100\n"
    )
}

#[test]
fn stability_non_finite_weather_is_reported_with_its_line() {
    // .wea: line 8 holds the bad number
    for (line, field) in [
        ("6 21 13.5 nan 100", "field 4"),
        ("6 21 13.5 500 NaN", "field 5"),
        ("6 21 13.5 inf 100", "field 4"),
        ("6 21 13.5 500 -inf", "field 5"),
        ("6 21 13.5 1e39 100", "field 4"), // finite text, infinite as f32
        ("6 21 nan 500 100", "field 3"),
        // finite, but the sky of 3e38 W/m2 overflows f32
        ("6 21 13.5 3e38 100", "field 4"),
        ("6 21 13.5 500 2e6", "field 5"),
    ] {
        let e = weather::parse(&wea_text(line), None)
            .expect_err(line)
            .to_string();
        assert!(e.contains("line 8"), "{line}: {e}");
        assert!(e.contains(field), "{line}: {e}");
    }
    // up to 1e6 W/m2 is read (and warned about), and the sky stays finite
    let w = weather::parse(&wea_text("6 21 13.5 1e6 1e6"), None).unwrap();
    assert!(w
        .warnings
        .iter()
        .any(|x| x.kind == daylight_sky::WarningKind::AboveExtraterrestrial));
    for o in [
        SkyOptions::default(),
        SkyOptions::default().sun_only().five_phase(0.533).unwrap(),
    ] {
        assert_clean(&sky_matrix(&w, &o).unwrap());
    }
    // .wea header: longitude, time zone, elevation
    for (k, bad) in [
        (2, "longitude nan"),
        (3, "time_zone inf"),
        (4, "site_elevation nan"),
    ] {
        let mut lines: Vec<String> = wea_text("6 21 13.5 500 100")
            .lines()
            .map(String::from)
            .collect();
        lines[k] = bad.to_string();
        let e = weather::parse(&lines.join("\n"), None)
            .expect_err(bad)
            .to_string();
        assert!(e.contains(&format!("line {}", k + 1)), "{bad}: {e}");
    }
}

#[test]
fn stability_non_finite_epw_and_tmy3_fields_are_reported() {
    let epw = std::fs::read_to_string(fixture(Sky, crate::common::EPW)).unwrap();
    let lines: Vec<&str> = epw.lines().collect();
    // data line 20 of the file (line 20), DNI is field 15, DHI 16, dew point 8
    for (field, value) in [(14, "nan"), (15, "NaN"), (7, "inf"), (14, "1e400")] {
        let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        let mut f: Vec<String> = l[19].split(',').map(String::from).collect();
        f[field] = value.to_string();
        l[19] = f.join(",");
        let e = weather::parse(&l.join("\n"), None)
            .expect_err(value)
            .to_string();
        assert!(e.contains("line 20"), "{value}: {e}");
        assert!(e.contains(&format!("field {}", field + 1)), "{value}: {e}");
    }
    let tmy = daylight_testkit::read_text(fixture(Sky, "723170TYA.CSV"));
    let lines: Vec<&str> = tmy.lines().collect();
    let names: Vec<&str> = lines[1].split(',').collect();
    let dni = names
        .iter()
        .position(|n| n.starts_with("DNI (W/m^2)"))
        .unwrap();
    for value in ["nan", "1e39", "3e38"] {
        let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        let mut f: Vec<String> = l[12].split(',').map(String::from).collect();
        f[dni] = value.to_string();
        l[12] = f.join(",");
        let e = weather::parse(&l.join("\n"), None)
            .expect_err(value)
            .to_string();
        assert!(e.contains("line 13"), "{value}: {e}");
        assert!(e.contains(&format!("field {}", dni + 1)), "{value}: {e}");
    }
}
