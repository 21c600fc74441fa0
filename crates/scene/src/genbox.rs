//! Radiance's `genbox`, run natively: a parallelepiped as six polygons, or
//! with `-b` bevelled edges and corners, or with `-r` rounded ones
//! (cylinders and spheres). Names, vertex order and output order follow
//! genbox.c exactly, so that `!genbox` lines give the same primitives as
//! the real command.

use crate::Primitive;

const LET: &[u8] = b"0123456789._ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz";

struct Gen<'a> {
    mat: &'a str,
    name: &'a str,
    size: [f64; 3],
    bevel: f64,
    reverse: bool,
    out: Vec<Primitive>,
    proto: &'a Primitive,
}

impl Gen<'_> {
    fn vertex(&self, mut v: u32) -> [f64; 3] {
        let mut p = [0.0; 3];
        for (i, c) in p.iter_mut().enumerate() {
            *c = if v & 0o10 != 0 {
                if v & 1 != 0 {
                    self.size[i] - self.bevel
                } else {
                    self.bevel
                }
            } else if v & 1 != 0 {
                self.size[i]
            } else {
                0.0
            };
            v >>= 1;
        }
        p
    }

    fn push(&mut self, kind: &str, name: String, reals: Vec<f64>) {
        let mut p = self.proto.clone();
        p.modifier = self.mat.to_string();
        p.kind = kind.to_string();
        p.name = name;
        p.reals = reals;
        self.out.push(p);
    }

    fn face(&mut self, vs: &[u32]) {
        let name = format!(
            "{}.{}",
            self.name,
            vs.iter()
                .map(|&v| LET[v as usize] as char)
                .collect::<String>()
        );
        // Radiance 6 genbox turns a box inside out by taking each face's
        // opposite corners (v ^ 7): the faces keep their names and order
        // and their normals point inward.
        let flip = if self.reverse { 0o7 } else { 0 };
        let reals = vs.iter().flat_map(|&v| self.vertex(v ^ flip)).collect();
        self.push("polygon", name, reals);
    }

    fn cylinder(&mut self, v0: u32, v1: u32) {
        let name = format!(
            "{}.{}{}",
            self.name, LET[v0 as usize] as char, LET[v1 as usize] as char
        );
        let mut r: Vec<f64> = self.vertex(v0).into_iter().chain(self.vertex(v1)).collect();
        r.push(self.bevel);
        self.push("cylinder", name, r);
    }

    fn sphere(&mut self, v0: u32) {
        let name = format!("{}.{}", self.name, LET[v0 as usize] as char);
        let mut r: Vec<f64> = self.vertex(v0).to_vec();
        r.push(self.bevel);
        self.push("sphere", name, r);
    }
}

/// Runs `genbox` with `args` (without the program name). `proto` supplies
/// the source location of the generated primitives.
pub(crate) fn genbox(args: &[String], proto: &Primitive) -> Result<Vec<Primitive>, String> {
    const USAGE: &str = "usage: genbox material name xsize ysize zsize [-i] [-b bevel | -r round]";
    if args.len() < 5 {
        return Err(USAGE.into());
    }
    let num = |s: &str| -> Result<f64, String> {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("not a number: \"{s}\""))
    };
    let size = [num(&args[2])?, num(&args[3])?, num(&args[4])?];
    let mut bevel = 0.0;
    let mut round = false;
    let mut reverse = false;
    let mut i = 5;
    while i < args.len() {
        match args[i].as_str() {
            "-r" | "-b" => {
                round = args[i] == "-r";
                i += 1;
                bevel = num(args.get(i).ok_or(USAGE)?)?;
            }
            "-i" => reverse = true,
            "-n" | "-s" | "-o" => {
                return Err(format!(
                    "option {} is not implemented (only -i, -b and -r)",
                    args[i]
                ))
            }
            _ => return Err(USAGE.into()),
        }
        i += 1;
    }
    if round && reverse && bevel > 0.0 {
        // Radiance 6 tessellates inward rounded boxes into polygons; that
        // mesh is not reproduced here.
        return Err("-r with -i is not implemented".into());
    }
    let mut g = Gen {
        mat: &args[0],
        name: &args[1],
        size,
        bevel,
        reverse,
        out: Vec::new(),
        proto,
    };
    if bevel > 0.0 {
        for f in [
            [0o51, 0o55, 0o54, 0o50],
            [0o64, 0o66, 0o62, 0o60],
            [0o32, 0o33, 0o31, 0o30],
            [0o53, 0o52, 0o56, 0o57],
            [0o65, 0o61, 0o63, 0o67],
            [0o36, 0o34, 0o35, 0o37],
        ] {
            g.face(&f);
        }
    }
    if bevel > 0.0 && !round {
        for f in [
            [0o31, 0o51, 0o50, 0o30],
            [0o60, 0o62, 0o32, 0o30],
            [0o50, 0o54, 0o64, 0o60],
            [0o34, 0o36, 0o66, 0o64],
            [0o37, 0o57, 0o56, 0o36],
            [0o52, 0o62, 0o66, 0o56],
            [0o52, 0o53, 0o33, 0o32],
            [0o57, 0o67, 0o63, 0o53],
            [0o61, 0o31, 0o33, 0o63],
            [0o65, 0o67, 0o37, 0o35],
            [0o55, 0o51, 0o61, 0o65],
            [0o34, 0o54, 0o55, 0o35],
        ] {
            g.face(&f);
        }
        for c in [
            [0o30, 0o50, 0o60],
            [0o51, 0o31, 0o61],
            [0o32, 0o62, 0o52],
            [0o64, 0o54, 0o34],
            [0o36, 0o56, 0o66],
            [0o65, 0o35, 0o55],
            [0o53, 0o63, 0o33],
            [0o37, 0o67, 0o57],
        ] {
            g.face(&c);
        }
    }
    if bevel > 0.0 && round {
        for (a, b) in [
            (0o70, 0o71),
            (0o70, 0o74),
            (0o70, 0o72),
            (0o73, 0o71),
            (0o73, 0o72),
            (0o73, 0o77),
            (0o75, 0o71),
            (0o75, 0o74),
            (0o75, 0o77),
            (0o76, 0o72),
            (0o76, 0o74),
            (0o76, 0o77),
        ] {
            g.cylinder(a, b);
        }
        for v in 0o70..=0o77 {
            g.sphere(v);
        }
    }
    if bevel == 0.0 {
        for f in [
            [1, 5, 4, 0],
            [4, 6, 2, 0],
            [2, 3, 1, 0],
            [3, 2, 6, 7],
            [5, 1, 3, 7],
            [6, 4, 5, 7],
        ] {
            g.face(&f);
        }
    }
    Ok(g.out)
}
