//! The Radiance primitive types: which are surfaces and which modifiers,
//! which daylight simulates, and the argument counts each one takes.
//!
//! The table follows Radiance's `otypes.h` and the reference manual. Types
//! that Radiance knows but daylight does not simulate are "unsupported":
//! an error by default, a warning when the caller allows them.

/// The broad class of a primitive type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    /// Geometry: polygon, sphere, cone, ...
    Surface,
    /// A material (the end of a modifier chain for light transport).
    Material,
    /// A pattern (colour or brightness variation).
    Pattern,
    /// A texture (normal perturbation).
    Texture,
    /// A mixture of two modifiers.
    Mixture,
    /// `alias`: another name for a modifier.
    Alias,
}

impl Category {
    /// The lowercase name used in messages.
    pub fn name(self) -> &'static str {
        match self {
            Category::Surface => "surface",
            Category::Material => "material",
            Category::Pattern => "pattern",
            Category::Texture => "texture",
            Category::Mixture => "mixture",
            Category::Alias => "alias",
        }
    }

    /// Whether primitives of this category can modify others.
    pub fn is_modifier(self) -> bool {
        self != Category::Surface
    }
}

/// Static facts about one primitive type.
#[derive(Clone, Copy, Debug)]
pub struct TypeInfo {
    /// The type word as Radiance spells it.
    pub name: &'static str,
    /// Surface, material, ...
    pub category: Category,
    /// Whether daylight simulates it (geometry or material it can trace).
    pub supported: bool,
    /// Whether its string arguments name function files, so that `xform`
    /// appends its transform to them (Radiance's `addxform`).
    pub takes_transform: bool,
}

const fn t(name: &'static str, category: Category, supported: bool, xf: bool) -> TypeInfo {
    TypeInfo {
        name,
        category,
        supported,
        takes_transform: xf,
    }
}

use Category::*;

/// Every type Radiance knows.
pub const TYPES: &[TypeInfo] = &[
    t("polygon", Surface, true, false),
    t("sphere", Surface, true, false),
    t("bubble", Surface, true, false),
    t("ring", Surface, true, false),
    t("cylinder", Surface, true, false),
    t("tube", Surface, true, false),
    t("cone", Surface, true, false),
    t("cup", Surface, true, false),
    t("source", Surface, true, false),
    t("instance", Surface, false, true),
    t("mesh", Surface, false, true),
    t("plastic", Material, true, false),
    t("metal", Material, true, false),
    t("trans", Material, true, false),
    t("glass", Material, true, false),
    t("dielectric", Material, true, false),
    t("mirror", Material, true, false),
    t("glow", Material, true, false),
    t("light", Material, true, false),
    t("illum", Material, true, false),
    t("BSDF", Material, true, true),
    t("aBSDF", Material, true, true),
    t("plastic2", Material, true, true),
    t("metal2", Material, true, true),
    t("trans2", Material, true, true),
    t("antimatter", Material, true, false),
    t("spotlight", Material, false, false),
    t("interface", Material, false, false),
    t("mist", Material, false, false),
    t("prism1", Material, false, true),
    t("prism2", Material, false, true),
    t("plasfunc", Material, false, true),
    t("metfunc", Material, false, true),
    t("transfunc", Material, false, true),
    t("BRTDfunc", Material, false, true),
    t("plasdata", Material, false, true),
    t("metdata", Material, false, true),
    t("transdata", Material, false, true),
    t("ashik2", Material, false, true),
    t("WGMDfunc", Material, false, true),
    t("colorfunc", Pattern, false, true),
    t("brightfunc", Pattern, false, true),
    t("colordata", Pattern, false, true),
    t("brightdata", Pattern, false, true),
    t("colorpict", Pattern, false, true),
    t("colortext", Pattern, false, false),
    t("brighttext", Pattern, false, false),
    t("specfunc", Pattern, false, true),
    t("specdata", Pattern, false, true),
    t("specpict", Pattern, false, true),
    t("spectrum", Pattern, false, false),
    t("texfunc", Texture, false, true),
    t("texdata", Texture, false, true),
    t("mixfunc", Mixture, false, true),
    t("mixdata", Mixture, false, true),
    t("mixpict", Mixture, false, true),
    t("mixtext", Mixture, false, false),
    t("alias", Alias, true, false),
];

/// The facts about a type word, or `None` if Radiance does not know it.
pub fn type_info(name: &str) -> Option<&'static TypeInfo> {
    TYPES.iter().find(|t| t.name == name)
}

/// Checks the argument counts of a supported type; the message says what
/// the type needs.
pub(crate) fn check_counts(
    kind: &str,
    nstr: usize,
    nint: usize,
    nreal: usize,
) -> Result<(), String> {
    let exact = |s: usize, r: usize| -> Result<(), String> {
        if nstr != s || nint != 0 || nreal != r {
            Err(format!(
                "needs {s} string, 0 integer and {r} real arguments, found {nstr}, {nint} and {nreal}"
            ))
        } else {
            Ok(())
        }
    };
    match kind {
        "polygon" => {
            if nstr != 0 || nint != 0 {
                Err(format!(
                    "takes no string or integer arguments, found {nstr} and {nint}"
                ))
            } else if !nreal.is_multiple_of(3) {
                Err(format!("{nreal} real arguments is not a multiple of 3"))
            } else if nreal < 9 {
                Err(format!("needs at least 3 vertices, found {}", nreal / 3))
            } else {
                Ok(())
            }
        }
        "sphere" | "bubble" | "source" | "glow" => exact(0, 4),
        "ring" | "cone" | "cup" => exact(0, 8),
        "cylinder" | "tube" | "trans" => exact(0, 7),
        "plastic" | "metal" | "dielectric" => exact(0, 5),
        "light" => exact(0, 3),
        "glass" => {
            if nstr != 0 || nint != 0 || (nreal != 3 && nreal != 4) {
                Err(format!(
                    "needs 0 string, 0 integer and 3 or 4 real arguments, found {nstr}, {nint} and {nreal}"
                ))
            } else {
                Ok(())
            }
        }
        "mirror" | "illum" => {
            if nstr > 1 || nint != 0 || nreal != 3 {
                Err(format!(
                    "needs 0 or 1 string, 0 integer and 3 real arguments, found {nstr}, {nint} and {nreal}"
                ))
            } else {
                Ok(())
            }
        }
        "BSDF" | "aBSDF" => {
            let min = if kind == "BSDF" { 6 } else { 5 };
            if nstr < min || nint != 0 || !matches!(nreal, 0 | 3 | 6 | 9) {
                Err(format!(
                    "needs at least {min} string, 0 integer and 0, 3, 6 or 9 real arguments, found {nstr}, {nint} and {nreal}"
                ))
            } else {
                Ok(())
            }
        }
        "plastic2" | "metal2" | "trans2" => {
            let r = if kind == "trans2" { 8 } else { 6 };
            if nstr < 4 || nint != 0 || nreal != r {
                Err(format!(
                    "needs at least 4 string, 0 integer and {r} real arguments, found {nstr}, {nint} and {nreal}"
                ))
            } else {
                Ok(())
            }
        }
        "antimatter" => {
            if nstr < 1 || nint != 0 || nreal != 0 {
                Err(format!(
                    "needs at least 1 string (modifier) argument and no others, found {nstr}, {nint} and {nreal}"
                ))
            } else {
                Ok(())
            }
        }
        _ => Ok(()),
    }
}

/// What is wrong with a material's reflectances, by how much: `Err` for
/// values no surface can have (negative colours, a specularity or
/// transmission fraction outside 0..1, a negative roughness), `Ok(Some)`
/// for colours above 1, which Radiance accepts but which make a surface
/// reflect more light than reaches it (a warning), `Ok(None)` when the
/// values are physical. Light sources and patterns are not checked.
pub(crate) fn check_reflectances(kind: &str, reals: &[f64]) -> Result<Option<String>, String> {
    // (indices of colours, of fractions in 0..=1, of roughnesses >= 0)
    let (colours, fractions, roughs): (&[usize], &[usize], &[usize]) = match kind {
        "plastic" | "metal" => (&[0, 1, 2], &[3], &[4]),
        "trans" => (&[0, 1, 2], &[3, 5, 6], &[4]),
        "plastic2" | "metal2" => (&[0, 1, 2], &[3], &[4, 5]),
        "trans2" => (&[0, 1, 2], &[3, 6, 7], &[4, 5]),
        "mirror" | "glass" => (&[0, 1, 2], &[], &[]),
        _ => return Ok(None),
    };
    const NAMES: [&str; 3] = ["red", "green", "blue"];
    for (k, &i) in colours.iter().enumerate() {
        match reals.get(i) {
            Some(&v) if v < 0.0 => {
                return Err(format!("{} reflectance {v} is negative", NAMES[k]));
            }
            _ => {}
        }
    }
    for &i in fractions {
        match reals.get(i) {
            Some(&v) if !(0.0..=1.0).contains(&v) => {
                return Err(format!("real argument {} = {v} is outside 0..1", i + 1));
            }
            _ => {}
        }
    }
    for &i in roughs {
        match reals.get(i) {
            Some(&v) if v < 0.0 => {
                return Err(format!(
                    "roughness (real argument {}) = {v} is negative",
                    i + 1
                ));
            }
            _ => {}
        }
    }
    let over = colours
        .iter()
        .zip(NAMES)
        .find_map(|(&i, n)| reals.get(i).filter(|v| **v > 1.0).map(|v| (n, *v)));
    Ok(over.map(|(n, v)| {
        format!("{n} reflectance {v} is above 1: the surface gives back more light than reaches it")
    }))
}

#[cfg(test)]
mod reflectance_tests {
    use super::check_reflectances;

    #[test]
    fn negative_colours_and_fractions_outside_0_1_are_errors() {
        assert!(check_reflectances("plastic", &[-1.0, 0.5, 0.5, 0.0, 0.0])
            .unwrap_err()
            .contains("red reflectance -1 is negative"));
        assert!(
            check_reflectances("trans", &[0.5, 0.5, 0.5, 0.0, 0.0, 1.5, 0.0])
                .unwrap_err()
                .contains("real argument 6 = 1.5")
        );
        assert!(check_reflectances("metal", &[0.5, 0.5, 0.5, 0.9, -0.1])
            .unwrap_err()
            .contains("roughness"));
    }

    #[test]
    fn colours_above_1_warn_and_physical_ones_pass() {
        let w = check_reflectances("plastic", &[5.0, 0.5, 0.5, 0.0, 0.0]).unwrap();
        assert!(w.unwrap().contains("red reflectance 5 is above 1"));
        assert_eq!(
            check_reflectances("plastic", &[0.5, 0.5, 0.5, 0.0, 0.0]).unwrap(),
            None
        );
        // Light sources are radiances, not reflectances.
        assert_eq!(
            check_reflectances("light", &[100.0, 100.0, 100.0]).unwrap(),
            None
        );
    }
}
