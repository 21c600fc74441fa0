//! Token-for-token comparisons with gendaymtx (fixtures made by
//! tests/fixtures/make_fixtures.sh with Radiance 6.0a).

use daylight_sky::{sky_matrix, sun_compact, write_matrix, OutputFormat, Quantity, SkyOptions};

use crate::common::*;

fn golden_options(sine_table: bool) -> SkyOptions {
    SkyOptions {
        subdivision: 1,
        rotation_deg: 90.,
        ground_reflectance: [0.3, 0.2, 0.1],
        sky_color: [0.9, 0.9, 1.2],
        sine_table,
        ..SkyOptions::default()
    }
}

fn data_of(m: &daylight_sky::SkyMatrix) -> String {
    let out = write_matrix(Vec::new(), m, None, OutputFormat::Ascii).unwrap();
    String::from_utf8(out).unwrap()
}

fn reference_data(name: &str) -> String {
    let t = read_text(fixture(Sky, name));
    t.split_once("\n\n").unwrap().1.to_string()
}

#[test]
fn golden_test_smx_with_sine_table_token_for_token() {
    let w = read_weather("test.wea");
    let m = sky_matrix(&w, &golden_options(true)).unwrap();
    assert_eq!((m.patches(), m.steps()), (146, 56));
    assert_eq!(data_of(&m), reference_data("test.smx"));
}

#[test]
fn gendaymtx_60a_on_test_wea_token_for_token() {
    let w = read_weather("test.wea");
    let m = sky_matrix(&w, &golden_options(false)).unwrap();
    assert_eq!(data_of(&m), reference_data("test_60a.smx"));
    // and the two builds really differ, so the option matters
    assert_ne!(reference_data("test.smx"), reference_data("test_60a.smx"));
}

#[test]
fn header_matches_gendaymtx() {
    let w = read_weather("test.wea");
    let m = sky_matrix(&w, &golden_options(false)).unwrap();
    let cmd = "gendaymtx -r 90 -m 1 -g .3 .2 .1 -c .9 .9 1.2 test.wea";
    let out = write_matrix(Vec::new(), &m, Some(cmd), OutputFormat::Ascii).unwrap();
    let out = String::from_utf8(out).unwrap();
    let golden = read_text(fixture(Sky, "test.smx"));
    let head = |s: &str| s.split_once("\n\n").unwrap().0.to_string();
    assert_eq!(head(&out), head(&golden));
}

fn check_selected(weather: &str, name: &str, o: &SkyOptions, max_off: usize) {
    let w = read_weather(weather);
    let m = sky_matrix(&w, o).unwrap();
    assert_clean(&m);
    let cols = read_cols(&format!("{name}.cols"));
    let reference = read_text(fixture(Sky, &format!("{name}.smx")));
    let ncols: usize = reference
        .lines()
        .find_map(|l| l.strip_prefix("NCOLS="))
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(m.steps(), ncols, "{name}: columns");
    let a = compare_columns(&m, &reference, &cols);
    eprintln!("{name}: {} exact, {} one unit off", a.exact, a.one_unit);
    a.assert_ok(name, max_off);
}

fn opts(n: usize) -> SkyOptions {
    SkyOptions {
        subdivision: n,
        ..SkyOptions::default()
    }
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn oakland_wea_m1() {
    check_selected("oak.wea", "oak_m1", &opts(1), 0);
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn oakland_epw_m1_with_dew_point() {
    check_selected(EPW, "epw_m1", &opts(1), 0);
}

#[test]
fn oakland_epw_m1_sky_only() {
    check_selected(EPW, "epw_m1_sky", &opts(1).sky_only(), 0);
}

#[test]
fn oakland_wea_m1_sun_only() {
    check_selected("oak.wea", "oak_m1_sun", &opts(1).sun_only(), 0);
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn oakland_epw_m4() {
    check_selected(EPW, "epw_m4", &opts(4), 0);
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn oakland_wea_m4() {
    check_selected("oak.wea", "oak_m4", &opts(4), 0);
}

#[test]
fn oakland_rotated_solar_sun_hours_coloured_ground() {
    let o = SkyOptions {
        rotation_deg: 30.,
        quantity: Quantity::Solar,
        sun_hours_only: true,
        ground_reflectance: [0.1, 0.2, 0.3],
        ..opts(1)
    };
    check_selected("oak.wea", "oak_m1_rot_solar_u", &o, 0);
}

fn check_sun(weather: &str, name: &str) {
    let w = read_weather(weather);
    let o = opts(6).sun_only().five_phase(0.533).unwrap();
    let sun = sun_compact(&w, &o).unwrap();
    let reference = read_text(fixture(Sky, &format!("{name}.sun")));
    // the fixture runs patch by patch; the compact form hour by hour
    let mut lines: Vec<&str> = reference.lines().collect();
    lines.sort_by_key(|l| {
        l.split_whitespace()
            .next()
            .unwrap()
            .parse::<usize>()
            .unwrap()
    });
    assert_eq!(sun.len(), lines.len(), "{name}: sun hours");
    let mut a = Agreement::default();
    for (e, l) in sun.iter().zip(&lines) {
        let t: Vec<&str> = l.split_whitespace().collect();
        assert_eq!(e.record, t[0].parse::<usize>().unwrap(), "{l}");
        assert_eq!(e.patch, t[1].parse::<usize>().unwrap(), "{l}");
        for k in 0..3 {
            a.add(e.rgb[k], t[2 + k], l);
        }
    }
    a.assert_ok(name, 0);
}

#[test]
fn oakland_epw_five_phase_sun_m6() {
    check_sun(EPW, "epw_m6_5");
}

#[test]
fn oakland_wea_five_phase_sun_m6() {
    check_sun("oak.wea", "oak_m6_5");
}

#[test]
fn compact_sun_equals_dense_sun_matrix() {
    let mut w = read_weather("oak.wea");
    w.records.truncate(24 * 40); // 40 days keep the dense MF:6 matrix small
    let o = opts(6).sun_only().five_phase(0.533).unwrap();
    let dense = sky_matrix(&w, &o).unwrap();
    let sun = sun_compact(&w, &o).unwrap();
    let mut nonzero = 0;
    for s in 0..dense.steps() {
        for p in 0..dense.patches() {
            let v = dense.value(p, s);
            if v != [0.; 3] {
                nonzero += 1;
                let e = sun.iter().find(|e| e.record == s).expect("compact entry");
                assert_eq!((e.patch, e.rgb), (p, v));
            }
        }
    }
    assert_eq!(nonzero, sun.len());
    assert!(nonzero > 100);
}

#[test]
fn leap_year_wea_matches_gendaymtx() {
    let w = read_weather("leap.wea");
    let leap = w
        .warnings
        .iter()
        .find(|x| x.kind == daylight_sky::WarningKind::LeapDay)
        .unwrap();
    assert_eq!(leap.count, 24);
    check_selected("leap.wea", "leap_m1", &opts(1), 0);
}
