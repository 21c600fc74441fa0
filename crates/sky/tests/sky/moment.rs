//! One moment's sky against Radiance 6.0a's gensky and gendaylit
//! (fixtures/moment/make_skies.sh): for each command line, our text is
//! the program's output line for line, and our radiance in 240 directions
//! (the ground and the horizon blend included) is the value rtrace reads
//! from that sky to its printed digits.

use daylight_sky::gensky::{Brightness, CieSky, GenskyOptions, SunPlace};
use daylight_sky::solar::Site;
use daylight_sky::{Gendaylit, GendaylitOptions, Gensky, SkyFunction};

use super::common::{fixture, read_text, Sky};

struct Block {
    command: String,
    output: String,
    values: Vec<f64>,
}

fn blocks() -> Vec<Block> {
    let text = read_text(fixture(Sky, "moment/skies.txt"));
    text.split("=== ")
        .filter(|b| !b.is_empty())
        .map(|b| {
            let (command, rest) = b.split_once('\n').unwrap();
            let (output, values) = rest.split_once("--- radiance\n").unwrap();
            Block {
                command: command.to_string(),
                output: output.to_string(),
                values: values.lines().map(|l| l.trim().parse().unwrap()).collect(),
            }
        })
        .collect()
}

fn dirs() -> Vec<[f64; 3]> {
    read_text(fixture(Sky, "moment/dirs.txt"))
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            [v[0] / n, v[1] / n, v[2] / n]
        })
        .collect()
}

/// The place and the options after it, as gensky and gendaylit parse
/// their first arguments (`-ang alt azi` or `month day hour`).
fn place(args: &[&str]) -> (SunPlace, usize) {
    if args[0] == "-ang" {
        (
            SunPlace::Angles {
                altitude: args[1].parse().unwrap(),
                azimuth: args[2].parse().unwrap(),
            },
            3,
        )
    } else {
        let h = args[2];
        let solar_time = h.starts_with('+');
        let h = h.trim_start_matches('+');
        let hour = match h.split_once(':') {
            Some((a, b)) => a.parse::<f64>().unwrap() + b.parse::<f64>().unwrap() / 60.,
            None => h.parse().unwrap(),
        };
        (
            SunPlace::Time {
                month: args[0].parse().unwrap(),
                day: args[1].parse().unwrap(),
                hour,
                solar_time,
                year: None,
            },
            3,
        )
    }
}

fn site_arg(site: &mut Site, flag: &str, v: f64) -> bool {
    match flag {
        "-a" => site.latitude = v.to_radians(),
        "-o" => site.longitude_west = v.to_radians(),
        "-m" => site.meridian_west = v.to_radians(),
        _ => return false,
    }
    true
}

enum Parsed {
    Gensky(Box<Gensky>),
    Gendaylit(Box<Gendaylit>),
}

fn parse(command: &str) -> Parsed {
    let words: Vec<&str> = command.split_whitespace().collect();
    let (program, args) = (words[0], &words[1..]);
    let (mut place, mut i) = place(args);
    if program == "gensky" {
        let mut o = GenskyOptions::new(CieSky::Clear, place);
        while i < args.len() {
            let a = args[i];
            let next = |i: usize| args[i + 1].parse::<f64>().unwrap();
            match &a[1..2] {
                "s" => {
                    o.sky = CieSky::Clear;
                    o.sun = a.starts_with('+');
                }
                "i" => {
                    o.sky = CieSky::Intermediate;
                    o.sun = a.starts_with('+');
                }
                "c" => o.sky = CieSky::Overcast,
                "u" => o.sky = CieSky::Uniform,
                "b" => {
                    o.zenith = Brightness::Radiance(next(i));
                    i += 1;
                }
                "B" => {
                    o.zenith = Brightness::Irradiance(next(i));
                    i += 1;
                }
                "r" => {
                    o.solar = Brightness::Radiance(next(i));
                    i += 1;
                }
                "R" => {
                    o.solar = Brightness::Irradiance(next(i));
                    i += 1;
                }
                "t" => {
                    o.turbidity = next(i);
                    i += 1;
                }
                "g" => {
                    o.ground_reflectance = next(i);
                    i += 1;
                }
                "y" => {
                    if let SunPlace::Time { ref mut year, .. } = place {
                        *year = Some(next(i) as i32);
                    }
                    o.place = place;
                    i += 1;
                }
                _ => {
                    assert!(site_arg(&mut o.site, a, next(i)), "{a}");
                    i += 1;
                }
            }
            i += 1;
        }
        Parsed::Gensky(Box::new(Gensky::new(&o).unwrap()))
    } else {
        let mut o = GendaylitOptions {
            place,
            site: GenskyOptions::new(CieSky::Clear, place).site,
            direct_normal: 0.0,
            diffuse_horizontal: 0.0,
            dew_point: daylight_sky::gendaylit::DEFAULT_DEW_POINT,
            ground_reflectance: 0.2,
            sun: true,
            direct_horizontal: false,
        };
        while i < args.len() {
            let a = args[i];
            let next = |i: usize| args[i + 1].parse::<f64>().unwrap();
            match a {
                "-W" => {
                    o.direct_normal = next(i);
                    o.diffuse_horizontal = args[i + 2].parse().unwrap();
                    i += 2;
                }
                "-d" => {
                    o.dew_point = next(i);
                    i += 1;
                }
                "-g" => {
                    o.ground_reflectance = next(i);
                    i += 1;
                }
                "-s" => o.sun = false,
                _ => {
                    assert!(site_arg(&mut o.site, a, next(i)), "{a}");
                    i += 1;
                }
            }
            i += 1;
        }
        Parsed::Gendaylit(Box::new(Gendaylit::new(&o).unwrap()))
    }
}

#[test]
fn gensky_and_gendaylit_print_what_radiance_prints_and_rtrace_reads_the_same_sky() {
    let dirs = dirs();
    let all = blocks();
    assert_eq!(all.len(), 21);
    for b in &all {
        let parsed = parse(&b.command);
        let (text, f): (String, &dyn SkyFunction) = match &parsed {
            Parsed::Gensky(g) => (g.text(), g.as_ref()),
            Parsed::Gendaylit(g) => (g.text(), g.as_ref()),
        };
        // The program's output after its own command line.
        let theirs = b.output.split_once('\n').unwrap().1;
        assert_eq!(text.trim_end(), theirs.trim_end(), "{}", b.command);
        assert_eq!(b.values.len(), dirs.len());
        for (d, &v) in dirs.iter().zip(&b.values) {
            let ours = f.radiance(*d);
            assert!(
                (ours - v).abs() <= 2e-6 * v.abs() + 1e-9,
                "{}: toward {d:?}: ours {ours}, rtrace {v}",
                b.command
            );
        }
    }
}
