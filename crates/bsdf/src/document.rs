//! Plain records of a WINDOW XML BSDF file, with their byte offsets.
//!
//! This stage only reads the structure (WindowElement / Optical / Layer,
//! Material, DataDefinition, WavelengthData, WavelengthDataBlock) and checks
//! its shape; numbers inside `<ScatteringData>` are parsed later, when the
//! BSDF is built ([`crate::Bsdf`]), because their meaning depends on the
//! bases and the data structure.

use std::path::{Path, PathBuf};

use crate::error::{BsdfError, ErrorKind};
use crate::xml::{self, Element};

/// A length with its unit as written in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Length {
    /// The number as written.
    pub value: f64,
    /// The unit attribute (`meter`, `millimeter`, `centimeter`, `inch`...).
    pub unit: String,
}

impl Length {
    /// The length in metres, when the unit is known.
    pub fn meters(&self) -> Option<f64> {
        let f = match self.unit.to_ascii_lowercase().as_str() {
            "meter" | "meters" | "m" => 1.0,
            "millimeter" | "millimeters" | "mm" => 1e-3,
            "centimeter" | "centimeters" | "cm" => 1e-2,
            "inch" | "inches" | "in" => 0.0254,
            "foot" | "feet" | "ft" => 0.3048,
            _ => return None,
        };
        Some(self.value * f)
    }
}

/// `<Material>`: the name and dimensions of the fenestration system.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Material {
    /// `<Name>`.
    pub name: Option<String>,
    /// `<Manufacturer>`.
    pub manufacturer: Option<String>,
    /// `<Thickness unit=...>`.
    pub thickness: Option<Length>,
    /// `<Width unit=...>`.
    pub width: Option<Length>,
    /// `<Height unit=...>`.
    pub height: Option<Length>,
}

/// `<IncidentDataStructure>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataStructure {
    /// Matrix, one column per incident patch (`bsdf[out * ninc + inc]`).
    Columns,
    /// Matrix, one row per incident patch (the transpose).
    Rows,
    /// Isotropic tensor tree (3 coordinates).
    TensorTree3,
    /// Anisotropic tensor tree (4 coordinates).
    TensorTree4,
}

/// One `<AngleBasisBlock>` of a custom angle basis.
#[derive(Debug, Clone, PartialEq)]
pub struct AngleBasisBlock {
    /// `<ThetaBounds><LowerTheta>` in degrees.
    pub lower_theta: f64,
    /// `<ThetaBounds><UpperTheta>` in degrees.
    pub upper_theta: f64,
    /// `<nPhis>`.
    pub nphis: u32,
    /// Byte offset of the block.
    pub offset: u64,
}

/// `<AngleBasis>` inside `<DataDefinition>`: a named basis and its rings.
#[derive(Debug, Clone, PartialEq)]
pub struct AngleBasisRecord {
    /// `<AngleBasisName>`.
    pub name: String,
    /// The rings, from normal incidence outwards.
    pub blocks: Vec<AngleBasisBlock>,
    /// Byte offset of `<AngleBasis>`.
    pub offset: u64,
}

/// `<Wavelength>`: which spectral channel a `<WavelengthData>` holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Wavelength {
    /// Photopic (CIE Y): the channel Radiance uses.
    Visible,
    /// CIE X colour channel.
    CieX,
    /// CIE Z colour channel.
    CieZ,
    /// CIE u' (tensor-tree colour).
    CieU,
    /// CIE v' (tensor-tree colour).
    CieV,
    /// Solar (energy), not used for daylight.
    Solar,
    /// Anything else, as written.
    Other(String),
}

impl Wavelength {
    fn parse(s: &str) -> Self {
        match s.to_ascii_lowercase().as_str() {
            "visible" => Self::Visible,
            "cie-x" => Self::CieX,
            "cie-z" => Self::CieZ,
            "cie-u" => Self::CieU,
            "cie-v" => Self::CieV,
            "solar" => Self::Solar,
            _ => Self::Other(s.to_string()),
        }
    }
}

/// Transmission or reflection.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Scattering {
    /// Light passes through.
    Transmission,
    /// Light comes back on the incident side.
    Reflection,
}

/// A side of a BSDF (of the fenestration it describes): the room or the
/// outside. One enum for both conventions that name them, which name them
/// oppositely: Radiance's front (+Z of the BSDF frame) is the interior and
/// its back (-Z) the exterior; WINDOW's (and the XML's
/// `<WavelengthDataDirection>`) "Front" is the exterior and "Back" the
/// interior.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The room: +Z of the BSDF frame, Radiance's front, WINDOW's back.
    Interior,
    /// The outside: -Z, Radiance's back, WINDOW's front.
    Exterior,
}

impl Side {
    /// +1 for the interior (+Z), -1 for the exterior.
    pub(crate) fn sign(self) -> f64 {
        match self {
            Side::Interior => 1.0,
            Side::Exterior => -1.0,
        }
    }

    /// The side a vector (BSDF frame, pointing away from the surface)
    /// lies on: interior for z > 0.
    pub fn of(v: [f64; 3]) -> Side {
        if v[2] > 0.0 {
            Side::Interior
        } else {
            Side::Exterior
        }
    }

    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Interior => Side::Exterior,
            Side::Exterior => Side::Interior,
        }
    }
}

/// `<WavelengthDataDirection>`, e.g. "Transmission Front".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct DataDirection {
    /// Transmission or reflection.
    pub scattering: Scattering,
    /// The incident side ("Front" in the file is [`Side::Exterior`]).
    pub side: Side,
}

impl DataDirection {
    /// Parses the text of `<WavelengthDataDirection>` (case-insensitive).
    pub fn parse(s: &str) -> Option<Self> {
        let mut words = s.split_whitespace();
        let a = words.next()?.to_ascii_lowercase();
        let b = words.next()?.to_ascii_lowercase();
        if words.next().is_some() {
            return None;
        }
        let scattering = match a.as_str() {
            "transmission" => Scattering::Transmission,
            "reflection" => Scattering::Reflection,
            _ => return None,
        };
        let side = match b.as_str() {
            // WINDOW's front is the exterior.
            "front" => Side::Exterior,
            "back" => Side::Interior,
            _ => return None,
        };
        Some(Self { scattering, side })
    }
}

/// One `<WavelengthDataBlock>`.
#[derive(Debug, Clone, PartialEq)]
pub struct DataBlock {
    /// `<WavelengthDataDirection>`.
    pub direction: DataDirection,
    /// `<ColumnAngleBasis>` (matrices).
    pub column_basis: Option<String>,
    /// `<RowAngleBasis>` (matrices).
    pub row_basis: Option<String>,
    /// `<AngleBasis>` (tensor trees: "LBNL/Shirley-Chiu").
    pub angle_basis: Option<String>,
    /// `<ScatteringDataType>` (BTDF/BRDF), as written.
    pub scattering_type: Option<String>,
    /// Raw text of `<ScatteringData>`.
    pub data: String,
    /// Byte offset of that text in the file.
    pub data_offset: u64,
    /// Byte offset of the block.
    pub offset: u64,
}

/// One `<WavelengthData>`.
#[derive(Debug, Clone, PartialEq)]
pub struct WavelengthData {
    /// `<Wavelength>`.
    pub wavelength: Wavelength,
    /// Its blocks.
    pub blocks: Vec<DataBlock>,
    /// Byte offset.
    pub offset: u64,
}

/// One `<Layer>` of `<Optical>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// `<Material>`.
    pub material: Material,
    /// `<DataDefinition><IncidentDataStructure>`.
    pub structure: DataStructure,
    /// `<DataDefinition><AngleBasis>` blocks (custom or restated bases).
    pub bases: Vec<AngleBasisRecord>,
    /// The `<WavelengthData>` elements.
    pub wavelength_data: Vec<WavelengthData>,
    /// Byte offset of `<Layer>`.
    pub offset: u64,
}

/// A parsed WINDOW XML file.
#[derive(Debug, Clone, PartialEq)]
pub struct Document {
    /// Where it was read from.
    pub path: PathBuf,
    /// `<WindowElementType>` (System, Layer...).
    pub element_type: Option<String>,
    /// The layers of `<Optical>`; Radiance reads the first.
    pub layers: Vec<Layer>,
}

struct Ctx<'a> {
    file: &'a Path,
}

impl Ctx<'_> {
    fn err(&self, el: &Element, kind: ErrorKind) -> BsdfError {
        BsdfError::new(self.file, &el.name, el.offset, kind)
    }

    fn require<'e>(&self, el: &'e Element, name: &'static str) -> Result<&'e Element, BsdfError> {
        el.child(name)
            .ok_or_else(|| self.err(el, ErrorKind::Missing(name)))
    }

    fn number(&self, el: &Element) -> Result<f64, BsdfError> {
        let t = el.text.trim();
        if t.is_empty() {
            return Err(BsdfError::new(
                self.file,
                &el.name,
                el.text_offset,
                ErrorKind::Empty,
            ));
        }
        t.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                BsdfError::new(
                    self.file,
                    &el.name,
                    el.text_offset,
                    ErrorKind::BadNumber(t.to_string()),
                )
            })
    }

    fn length(&self, el: Option<&Element>) -> Result<Option<Length>, BsdfError> {
        let Some(el) = el else { return Ok(None) };
        if el.text.trim().is_empty() {
            return Ok(None);
        }
        Ok(Some(Length {
            value: self.number(el)?,
            unit: el.attr("unit").unwrap_or("meter").to_string(),
        }))
    }
}

impl Document {
    /// Reads and parses a file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, BsdfError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| {
            BsdfError::new(path, "", 0, ErrorKind::Io(e.to_string().to_lowercase()))
        })?;
        Self::from_bytes(path, &bytes)
    }

    /// Parses file contents; `path` is only used in error messages.
    pub fn from_bytes(path: impl AsRef<Path>, bytes: &[u8]) -> Result<Self, BsdfError> {
        let path = path.as_ref();
        let src = std::str::from_utf8(bytes)
            .map_err(|e| BsdfError::new(path, "", e.valid_up_to() as u64, ErrorKind::NotUtf8))?;
        Self::from_str(path, src).map_err(|e| e.locate(bytes))
    }

    /// Parses XML text; `path` is only used in error messages.
    pub fn from_str(path: impl AsRef<Path>, src: &str) -> Result<Self, BsdfError> {
        let path = path.as_ref();
        let root = xml::parse(path, src)?;
        let cx = Ctx { file: path };
        if root.name != "WindowElement" {
            return Err(cx.err(&root, ErrorKind::Missing("WindowElement")));
        }
        let optical = cx.require(&root, "Optical")?;
        let mut layers = Vec::new();
        for layer in optical.children_named("Layer") {
            layers.push(parse_layer(&cx, layer)?);
        }
        if layers.is_empty() {
            return Err(cx.err(optical, ErrorKind::Missing("Layer")));
        }
        Ok(Self {
            path: path.to_path_buf(),
            element_type: root.child_text("WindowElementType").map(str::to_string),
            layers,
        })
    }
}

fn parse_layer(cx: &Ctx, layer: &Element) -> Result<Layer, BsdfError> {
    let material = match layer.child("Material") {
        Some(m) => Material {
            name: m.child_text("Name").map(str::to_string),
            manufacturer: m.child_text("Manufacturer").map(str::to_string),
            thickness: cx.length(m.child("Thickness"))?,
            width: cx.length(m.child("Width"))?,
            height: cx.length(m.child("Height"))?,
        },
        None => Material::default(),
    };
    let dd = cx.require(layer, "DataDefinition")?;
    let ids = cx.require(dd, "IncidentDataStructure")?;
    let structure = match ids.text.trim().to_ascii_lowercase().as_str() {
        "columns" => DataStructure::Columns,
        "rows" => DataStructure::Rows,
        "tensortree3" => DataStructure::TensorTree3,
        "tensortree4" => DataStructure::TensorTree4,
        "" => {
            return Err(BsdfError::new(
                cx.file,
                &ids.name,
                ids.text_offset,
                ErrorKind::Empty,
            ));
        }
        other => {
            return Err(BsdfError::new(
                cx.file,
                &ids.name,
                ids.text_offset,
                ErrorKind::Unsupported(format!("incident data structure {other:?}")),
            ))
        }
    };
    let mut bases = Vec::new();
    for ab in dd.children_named("AngleBasis") {
        let name_el = cx.require(ab, "AngleBasisName")?;
        let name = name_el.text.trim().to_string();
        if name.is_empty() {
            return Err(BsdfError::new(
                cx.file,
                &name_el.name,
                name_el.text_offset,
                ErrorKind::Empty,
            ));
        }
        let mut blocks = Vec::new();
        for b in ab.children_named("AngleBasisBlock") {
            let nphi_el = cx.require(b, "nPhis")?;
            let nphis = cx.number(nphi_el)?;
            if nphis < 1.0 || nphis.fract() != 0.0 || nphis > 100_000.0 {
                return Err(BsdfError::new(
                    cx.file,
                    &nphi_el.name,
                    nphi_el.text_offset,
                    ErrorKind::BadBasis(format!("illegal phi count {nphis}")),
                ));
            }
            let (lower, upper) = match b.child("ThetaBounds") {
                Some(tb) => (
                    cx.number(cx.require(tb, "LowerTheta")?)?,
                    cx.number(cx.require(tb, "UpperTheta")?)?,
                ),
                None => return Err(cx.err(b, ErrorKind::Missing("ThetaBounds"))),
            };
            blocks.push(AngleBasisBlock {
                lower_theta: lower,
                upper_theta: upper,
                nphis: nphis as u32,
                offset: b.offset,
            });
        }
        bases.push(AngleBasisRecord {
            name,
            blocks,
            offset: ab.offset,
        });
    }
    let mut wavelength_data = Vec::new();
    for wd in layer.children_named("WavelengthData") {
        let wl = cx.require(wd, "Wavelength")?;
        let wavelength = Wavelength::parse(wl.text.trim());
        let mut blocks = Vec::new();
        for wdb in wd.children_named("WavelengthDataBlock") {
            let dir_el = cx.require(wdb, "WavelengthDataDirection")?;
            let direction = DataDirection::parse(&dir_el.text).ok_or_else(|| {
                BsdfError::new(
                    cx.file,
                    &dir_el.name,
                    dir_el.text_offset,
                    ErrorKind::Unsupported(format!("data direction {:?}", dir_el.text.trim())),
                )
            })?;
            let sd = cx.require(wdb, "ScatteringData")?;
            blocks.push(DataBlock {
                direction,
                column_basis: wdb.child_text("ColumnAngleBasis").map(str::to_string),
                row_basis: wdb.child_text("RowAngleBasis").map(str::to_string),
                angle_basis: wdb.child_text("AngleBasis").map(str::to_string),
                scattering_type: wdb.child_text("ScatteringDataType").map(str::to_string),
                data: sd.text.clone(),
                data_offset: sd.text_offset,
                offset: wdb.offset,
            });
        }
        wavelength_data.push(WavelengthData {
            wavelength,
            blocks,
            offset: wd.offset,
        });
    }
    Ok(Layer {
        material,
        structure,
        bases,
        wavelength_data,
        offset: layer.offset,
    })
}
