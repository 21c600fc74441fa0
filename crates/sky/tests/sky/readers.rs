//! Weather readers.

use daylight_sky::weather::{self, DirectKind};
use daylight_sky::{ErrorKind, WarningKind, WeatherFormat};

use crate::common::*;

#[test]
fn epw_and_wea_of_oakland_agree() {
    let e = read_weather(EPW);
    let w = read_weather("oak.wea");
    assert_eq!(e.format, WeatherFormat::Epw);
    assert_eq!(w.format, WeatherFormat::Wea);
    assert_eq!(e.records.len(), 8760);
    assert_eq!(w.records.len(), 8760);
    assert_eq!(e.location.latitude, 37.72);
    assert_eq!(e.location.longitude_west, 122.22);
    assert_eq!(e.location.meridian_west, 120.);
    assert_eq!(w.location.meridian_west, 120.);
    for (a, b) in e.records.iter().zip(&w.records) {
        assert_eq!((a.month, a.day, a.hour), (b.month, b.day, b.hour));
        assert_eq!(
            (a.direct, a.diffuse),
            (b.direct, b.diffuse),
            "line {}",
            a.line
        );
    }
    assert_eq!(e.records[0].hour, 0.5);
    assert_eq!(e.records[0].dew_point, Some(7.0));
    assert_eq!(e.records[0].line, 9);
    assert!(w.records.iter().all(|r| r.dew_point.is_none()));
}

#[test]
fn tmy3_csv_from_pvlib() {
    let t = read_weather("723170TYA.CSV");
    assert_eq!(t.format, WeatherFormat::Tmy3);
    assert_eq!(t.direct_kind, DirectKind::Normal);
    assert_eq!(t.records.len(), 8760);
    assert_eq!(t.location.latitude, 36.1);
    assert_eq!(t.location.longitude_west, 79.95);
    assert_eq!(t.location.meridian_west, 75.);
    let r = &t.records[0];
    assert_eq!((r.year, r.month, r.day, r.hour), (Some(1988), 1, 1, 0.5));
    assert_eq!(r.dew_point, Some(6.1f32 as f64));
    let last = t.records.last().unwrap();
    assert_eq!((last.month, last.day, last.hour), (12, 31, 23.5));
    // a daytime sky from it is sane
    let o = daylight_sky::SkyOptions::default();
    let m = daylight_sky::sky_matrix(&t, &o).unwrap();
    assert_clean(&m);
    // pvlib's Greensboro year has direct sun with the sun down at the half hour
    let night = t
        .warnings
        .iter()
        .find(|w| w.kind == WarningKind::DirectWithSunDown)
        .expect("night sun");
    assert!(night.count > 0);
}

fn err(text: &str) -> (Option<usize>, String) {
    let e = weather::parse(text, None).unwrap_err();
    (e.line, e.to_string())
}

const WEA_HEAD: &str = "place X_Y\nlatitude 37\nlongitude 122\ntime_zone 120\nsite_elevation 0\nweather_data_file_units 1\n";

#[test]
fn wea_errors_name_line_and_field() {
    let (line, msg) = err(&format!("{WEA_HEAD}1 1 0.5 0 0\n1 1 1.5 abc 0\n"));
    assert_eq!(line, Some(8));
    assert!(
        msg.contains("field 4") && msg.contains("direct") && msg.contains("\"abc\""),
        "{msg}"
    );
    let (line, msg) = err(&format!("{WEA_HEAD}13 1 0.5 0 0\n"));
    assert_eq!(line, Some(7));
    assert!(msg.contains("month"), "{msg}");
    let (line, msg) = err(&format!("{WEA_HEAD}2 30 0.5 0 0\n"));
    assert_eq!(line, Some(7));
    assert!(msg.contains("day"), "{msg}");
    let (line, msg) = err(&format!("{WEA_HEAD}1 1 0.5 0\n"));
    assert_eq!(line, Some(7));
    assert!(msg.contains("at least 5 fields"), "{msg}");
    let (line, msg) = err("place X\nlatitud 37\n");
    assert_eq!(line, Some(2));
    assert!(msg.contains("latitude"), "{msg}");
    let (_, msg) = err(WEA_HEAD);
    assert!(msg.contains("no time steps"), "{msg}");
    let (line, _) = err(&WEA_HEAD.replace("units 1", "units 3"));
    assert_eq!(line, Some(6));
}

#[test]
fn file_errors_carry_the_path() {
    let e = weather::read("/nonexistent/x.wea").unwrap_err();
    assert!(e.to_string().starts_with("/nonexistent/x.wea: "), "{e}");
    assert!(matches!(e.kind, ErrorKind::Io(_)));
}

#[test]
fn epw_errors_and_missing_values() {
    let text = std::fs::read_to_string(fixture(Sky, EPW)).unwrap();
    let mut lines: Vec<String> = text.lines().take(8 + 48).map(String::from).collect();
    // line 20: DNI missing (9999) -> 0 with a warning; line 21: dew point missing
    let mut f: Vec<String> = lines[19].split(',').map(String::from).collect();
    f[14] = "9999".into();
    lines[19] = f.join(",");
    let mut f: Vec<String> = lines[20].split(',').map(String::from).collect();
    f[7] = "99.9".into();
    lines[20] = f.join(",");
    let w = weather::parse(&lines.join("\n"), None).unwrap();
    let miss = w
        .warnings
        .iter()
        .find(|x| x.kind == WarningKind::MissingIrradiance)
        .unwrap();
    assert_eq!((miss.count, miss.first_line), (1, 20));
    assert_eq!(w.records[11].direct, 0.);
    assert_eq!(w.records[12].dew_point, None);
    // a bad number
    let mut f: Vec<String> = lines[30].split(',').map(String::from).collect();
    f[15] = "x1".into();
    lines[30] = f.join(",");
    let e = weather::parse(&lines.join("\n"), None).unwrap_err();
    assert_eq!(e.line, Some(31));
    assert!(
        e.to_string()
            .contains("field 16 (diffuse horizontal irradiance)"),
        "{e}"
    );
}

#[test]
fn unknown_format() {
    let (line, msg) = err("hello\nworld\n");
    assert_eq!(line, Some(1));
    assert!(msg.contains("unknown weather file format"), "{msg}");
}
