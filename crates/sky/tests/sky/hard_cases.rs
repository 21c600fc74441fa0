//! Hard cases: every value finite and non-negative, and the physics right.

use daylight_sky::solar::{jdate, radiance_position, Site};
use daylight_sky::{sky_matrix, sun_compact, weather, SkyOptions, WarningKind, Weather};

use crate::common::assert_clean;

/// A `.wea` with the given site and `(month, day, hour, dni, dhi)` lines.
pub fn wea(lat: f64, lon_west: f64, tz_west: f64, steps: &[(u32, u32, f64, f64, f64)]) -> Weather {
    let mut t = format!(
        "place Test_Site\nlatitude {lat}\nlongitude {lon_west}\ntime_zone {tz_west}\nsite_elevation 0\nweather_data_file_units 1\n"
    );
    for (m, d, h, dn, dh) in steps {
        t.push_str(&format!("{m} {d} {h:.3} {dn} {dh}\n"));
    }
    weather::parse(&t, None).unwrap()
}

fn full_year(lat: f64, lon: f64, tz: f64, dni: f64, dhi: f64) -> Vec<(u32, u32, f64, f64, f64)> {
    let days = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    let mut v = Vec::new();
    let site = Site::from_degrees(lat, lon, tz);
    for (m, &n) in days.iter().enumerate() {
        for d in 1..=n {
            for h in 0..24 {
                let hour = h as f64 + 0.5;
                let up = radiance_position(&site, jdate(m as u32 + 1, d), hour).altitude > 0.;
                let (dn, dh) = if up { (dni, dhi) } else { (0., 0.) };
                v.push((m as u32 + 1, d, hour, dn, dh));
            }
        }
    }
    v
}

fn all_kinds(w: &Weather) {
    for n in [1, 2] {
        let base = SkyOptions {
            subdivision: n,
            ..SkyOptions::default()
        };
        for o in [
            base.clone(),
            base.clone().sky_only(),
            base.clone().sun_only(),
            base.clone().sun_only().five_phase(0.533).unwrap(),
        ] {
            let m = sky_matrix(w, &o).unwrap();
            assert_clean(&m);
        }
    }
}

#[test]
fn sun_at_the_horizon() {
    // find clock times on 3/21 at 37.7N where the sun is between -0.3 and +0.5 degrees
    let site = Site::from_degrees(37.72, 122.22, 120.);
    let mut steps = Vec::new();
    for k in 0..24 * 600 {
        let hour = k as f64 / 600.;
        let alt = radiance_position(&site, jdate(3, 21), hour)
            .altitude
            .to_degrees();
        if (-0.3..=0.5).contains(&alt) {
            steps.push((3, 21, hour, 600., 20.)); // clear: the direct efficacy stays > 0
        }
    }
    assert!(steps.len() > 20, "{}", steps.len());
    let w = wea(37.72, 122.22, 120., &steps);
    all_kinds(&w);
    // the sun, even a hair below the horizon, lands in the lowest band
    let m = sky_matrix(&w, &SkyOptions::default().sun_only()).unwrap();
    let mut lit = 0;
    for s in 0..m.steps() {
        if m.column(s).iter().all(|&v| v == 0.) {
            continue; // no direct illuminance left at this sun zenith
        }
        lit += 1;
        let peak = (1..m.patches())
            .max_by(|&a, &b| m.value(a, s)[1].total_cmp(&m.value(b, s)[1]))
            .unwrap();
        assert!(peak <= 30, "step {s}: sun in patch {peak}");
    }
    assert!(lit > 10, "{lit} steps with a sun");
}

#[test]
fn diffuse_zero_with_direct() {
    let w = wea(
        37.72,
        122.22,
        120.,
        &[(6, 21, 12.5, 800., 0.), (6, 21, 9.5, 300., 0.)],
    );
    all_kinds(&w);
    let m = sky_matrix(&w, &SkyOptions::default()).unwrap();
    for s in 0..2 {
        let sky: f32 = (1..m.patches()).map(|p| m.value(p, s)[1]).sum();
        assert!(sky > 0., "the sun is there");
        assert!(m.value(0, s)[1] > 0., "the ground sees the sun");
    }
    let skyonly = sky_matrix(&w, &SkyOptions::default().sky_only()).unwrap();
    assert!((1..skyonly.patches()).all(|p| skyonly.value(p, 0) == [0.; 3]));
}

#[test]
fn direct_at_night_is_warned_and_finite() {
    let w = wea(
        37.72,
        122.22,
        120.,
        &[
            (1, 1, 0.5, 500., 20.),
            (1, 1, 1.5, 0., 10.),
            (1, 1, 2.5, 10., 0.),
        ],
    );
    let warn = w
        .warnings
        .iter()
        .find(|x| x.kind == WarningKind::DirectWithSunDown)
        .expect("night sun warning");
    assert_eq!(warn.count, 2);
    assert_eq!(warn.first_line, 7);
    all_kinds(&w);
}

#[test]
fn all_zero_year_is_all_zero() {
    let steps: Vec<_> = full_year(37.72, 122.22, 120., 0., 0.);
    let w = wea(37.72, 122.22, 120., &steps);
    let m = sky_matrix(&w, &SkyOptions::default()).unwrap();
    assert_eq!(m.steps(), 8760);
    assert!(m.data().iter().all(|&v| v == 0.));
    let o = SkyOptions::default().sun_only().five_phase(0.533).unwrap();
    assert!(sun_compact(&w, &o).unwrap().is_empty());
}

#[test]
fn polar_day_and_night() {
    for lat in [70., -70.] {
        let steps = full_year(lat, -20., -15., 400., 120.);
        let w = wea(lat, -20., -15., &steps);
        let m = sky_matrix(&w, &SkyOptions::default()).unwrap();
        assert_clean(&m);
        // midnight sun: some hours at 0:30 have the sun up, and some noons have it down
        let col = |m: u32, d: u32, h: f64| {
            w.records
                .iter()
                .position(|r| r.month == m && r.day == d && r.hour == h)
                .unwrap()
        };
        let (summer, winter) = if lat > 0. {
            ((6, 21), (12, 21))
        } else {
            ((12, 21), (6, 21))
        };
        let lit = |s: usize| (1..m.patches()).any(|p| m.value(p, s)[1] > 0.);
        assert!(lit(col(summer.0, summer.1, 0.5)), "lat {lat}: midnight sun");
        assert!(
            !lit(col(winter.0, winter.1, 12.5)),
            "lat {lat}: polar night"
        );
    }
}

#[test]
fn sun_at_the_zenith() {
    // 23.4 N near the June solstice, around solar noon
    let mut steps = Vec::new();
    for k in 0..40 {
        steps.push((6, 21, 11.5 + k as f64 * 0.05, 900., 80.));
    }
    let w = wea(23.4, 0., 0., &steps);
    all_kinds(&w);
    let m = sky_matrix(&w, &SkyOptions::default().sun_only()).unwrap();
    let top = m.patches() - 1;
    let best = (0..m.steps()).max_by(|&a, &b| m.value(top, a)[1].total_cmp(&m.value(top, b)[1]));
    assert!(
        m.value(top, best.unwrap())[1] > 0.,
        "some step puts the sun in the zenith patch"
    );
}

#[test]
fn leap_year_shifts_days_after_feb_29() {
    let mut steps = vec![(2, 28, 12.5, 500., 100.), (2, 29, 12.5, 500., 100.)];
    steps.push((3, 1, 12.5, 500., 100.));
    let w = wea(37.72, 122.22, 120., &steps);
    let leap = w
        .warnings
        .iter()
        .find(|x| x.kind == WarningKind::LeapDay)
        .unwrap();
    assert_eq!((leap.count, leap.first_line), (1, 8));
    let m = sky_matrix(&w, &SkyOptions::default()).unwrap();
    assert_eq!(m.steps(), 3);
    assert_clean(&m);
    // gendaymtx counts Feb 29 as day 60 and every later day one more:
    // 3/1 is day 61, so it differs from a non-leap 3/1 (day 60)
    let plain = wea(37.72, 122.22, 120., &[(3, 1, 12.5, 500., 100.)]);
    let p = sky_matrix(&plain, &SkyOptions::default()).unwrap();
    assert_ne!(m.column(2), p.column(0));
    // and Feb 29 itself equals a non-leap 3/1 (both day 60)
    assert_eq!(m.column(1), p.column(0));
}

#[test]
fn swapped_sign_conventions_are_warned() {
    // longitude given east-positive in a .wea (Oakland as -122.22) with a west meridian
    let w = wea(37.72, -122.22, 120., &[(6, 21, 12.5, 500., 100.)]);
    assert!(w
        .warnings
        .iter()
        .any(|x| x.kind == WarningKind::MeridianFarFromLongitude));
    let ok = wea(37.72, 122.22, 120., &[(6, 21, 12.5, 500., 100.)]);
    assert!(!ok
        .warnings
        .iter()
        .any(|x| x.kind == WarningKind::MeridianFarFromLongitude));
    all_kinds(&w);
}

#[test]
fn negative_and_huge_inputs_stay_finite() {
    let w = wea(
        37.72,
        122.22,
        120.,
        &[(6, 21, 12.5, -50., 100.), (6, 21, 13.5, 5000., 2000.)],
    );
    assert!(w
        .warnings
        .iter()
        .any(|x| x.kind == WarningKind::NegativeIrradiance));
    assert!(w
        .warnings
        .iter()
        .any(|x| x.kind == WarningKind::AboveExtraterrestrial));
    all_kinds(&w);
}
