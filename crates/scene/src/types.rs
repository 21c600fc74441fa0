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
