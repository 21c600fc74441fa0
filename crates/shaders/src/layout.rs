//! What a shader's host-shared declarations are, as naga's front end and
//! [`naga::proc::Layouter`] see them: struct sizes, alignments and member
//! offsets, constants, binding numbers and workgroup sizes. No GPU needed.
//!
//! The tests of the crates that upload buffers compare their `#[repr(C)]`
//! Rust twins with these ([`StructLayout::of`], built by [`rust_layout!`]
//! from `size_of` and `offset_of!`, against [`Wgsl::struct_layout`], with
//! [`assert_twins`]), and their Rust constants with the WGSL ones
//! ([`Wgsl::u32`], [`Wgsl::f32`]).
//!
//! What "the same layout" means: the same size, the same offset and size
//! of every member but padding (members whose name starts with `pad`, on
//! either side: `pad: [u32; 3]` in Rust may stand for `pad0`, `pad1`,
//! `pad2`), and a size that is a multiple of the WGSL alignment, so that
//! an `array<T>` has the Rust slice's stride. The Rust struct's own
//! alignment may be lower (4 for a struct of `f32` and `u32` where WGSL
//! aligns a `vec3<f32>` to 16): buffers are byte copies, and what the GPU
//! reads at each offset is what matters.

use crate::Shader;

/// A struct's layout: size, alignment and members in declaration order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StructLayout {
    /// The type's name.
    pub name: String,
    /// Size in bytes.
    pub size: u32,
    /// Alignment in bytes.
    pub align: u32,
    /// The members.
    pub members: Vec<Member>,
}

/// One struct member.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Member {
    /// Its name.
    pub name: String,
    /// Offset in bytes.
    pub offset: u32,
    /// Size in bytes.
    pub size: u32,
}

impl StructLayout {
    /// A Rust struct's layout from its name, size, alignment and
    /// `(field, offset, size)` entries; [`rust_layout!`] fills them in.
    pub fn of(name: &str, size: usize, align: usize, fields: &[(&str, usize, usize)]) -> Self {
        StructLayout {
            name: name.into(),
            size: size as u32,
            align: align as u32,
            members: fields
                .iter()
                .map(|&(name, offset, size)| Member {
                    name: name.into(),
                    offset: offset as u32,
                    size: size as u32,
                })
                .collect(),
        }
    }

    /// Members that are not padding.
    fn data(&self) -> impl Iterator<Item = &Member> {
        self.members.iter().filter(|m| !m.name.starts_with("pad"))
    }
}

/// The layout of a `#[repr(C)]` Rust struct: `rust_layout!(Type { a, b, c
/// })` lists every field (a missing one is a compile error: the list is
/// also a struct pattern), or `rust_layout!(Type { a, b => "wgsl_b" })` to
/// compare a field with a WGSL member of another name.
#[macro_export]
macro_rules! rust_layout {
    ($t:ident { $($field:ident $(=> $wgsl:literal)?),* $(,)? }) => {{
        #[allow(dead_code, unused_variables)]
        fn every_field_listed(v: $t) {
            let $t { $($field: _),* } = v;
        }
        fn size_of_field<T, F>(_: fn(&T) -> &F) -> usize {
            ::std::mem::size_of::<F>()
        }
        $crate::layout::StructLayout::of(
            stringify!($t),
            ::std::mem::size_of::<$t>(),
            ::std::mem::align_of::<$t>(),
            &[$((
                $crate::rust_layout!(@name $field $($wgsl)?),
                ::std::mem::offset_of!($t, $field),
                size_of_field(|v: &$t| &v.$field),
            )),*],
        )
    }};
    (@name $field:ident $wgsl:literal) => { $wgsl };
    (@name $field:ident) => { stringify!($field) };
}

/// Panics, naming the struct and the member, unless the WGSL layout and
/// its Rust twin agree (the module doc says what that means).
pub fn assert_twins(wgsl: &StructLayout, rust: &StructLayout) {
    let who = format!("WGSL {} and Rust {}", wgsl.name, rust.name);
    assert_eq!(wgsl.size, rust.size, "{who}: sizes differ");
    assert_eq!(
        rust.size % wgsl.align,
        0,
        "{who}: the Rust size {} is not a multiple of the WGSL alignment {}, so array strides differ",
        rust.size,
        wgsl.align
    );
    let w: Vec<&Member> = wgsl.data().collect();
    let r: Vec<&Member> = rust.data().collect();
    let names = |v: &[&Member]| v.iter().map(|m| m.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&w), names(&r), "{who}: members differ");
    for (a, b) in w.iter().zip(&r) {
        assert_eq!(
            (a.offset, a.size),
            (b.offset, b.size),
            "{who}: member {} at (offset, size) {:?} in WGSL, {:?} in Rust",
            a.name,
            (a.offset, a.size),
            (b.offset, b.size)
        );
    }
}

/// A parsed shader with its layouts.
pub struct Wgsl {
    label: String,
    module: naga::Module,
    layouter: naga::proc::Layouter,
}

impl Wgsl {
    /// Parses `shader` with naga's WGSL front end and lays out its types;
    /// an error is naga's message, located in the joined text.
    pub fn parse(shader: &Shader) -> Result<Wgsl, String> {
        let module = naga::front::wgsl::parse_str(shader.source())
            .map_err(|e| format!("{}: {}", shader.label(), e.emit_to_string(shader.source())))?;
        let mut layouter = naga::proc::Layouter::default();
        layouter
            .update(module.to_ctx())
            .map_err(|e| format!("{}: {e}", shader.label()))?;
        Ok(Wgsl {
            label: shader.label().into(),
            module,
            layouter,
        })
    }

    /// Loads the embedded `file` ([`crate::load`]) and parses it; panics
    /// with the reason if either fails (for tests).
    pub fn load(file: &str) -> Wgsl {
        let shader = crate::load(file).unwrap_or_else(|e| panic!("{e}"));
        Wgsl::parse(shader).unwrap_or_else(|e| panic!("{e}"))
    }

    /// The naga module.
    pub fn module(&self) -> &naga::Module {
        &self.module
    }

    /// The layout of struct `name`, if the shader declares it.
    pub fn struct_layout(&self, name: &str) -> Option<StructLayout> {
        let (h, ty) = self
            .module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))?;
        let naga::TypeInner::Struct { members, .. } = &ty.inner else {
            return None;
        };
        let l = &self.layouter[h];
        Some(StructLayout {
            name: name.into(),
            size: l.size,
            align: l.alignment.round_up(1),
            members: members
                .iter()
                .map(|m| Member {
                    name: m.name.clone().unwrap_or_default(),
                    offset: m.offset,
                    size: self.layouter[m.ty].size,
                })
                .collect(),
        })
    }

    /// [`Wgsl::struct_layout`], panicking if the struct is not there.
    pub fn layout(&self, name: &str) -> StructLayout {
        self.struct_layout(name)
            .unwrap_or_else(|| panic!("{}: no struct {name}", self.label))
    }

    /// The value of constant `name`, if the shader declares it.
    pub fn constant(&self, name: &str) -> Option<naga::Literal> {
        let (_, c) = self
            .module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))?;
        match self.module.global_expressions[c.init] {
            naga::Expression::Literal(l) => Some(l),
            _ => None,
        }
    }

    /// The `u32` constant `name`; panics if there is none.
    pub fn u32(&self, name: &str) -> u32 {
        match self.constant(name) {
            Some(naga::Literal::U32(v)) => v,
            other => panic!("{}: constant {name} is {other:?}, not a u32", self.label),
        }
    }

    /// The `f32` constant `name`; panics if there is none.
    pub fn f32(&self, name: &str) -> f32 {
        match self.constant(name) {
            Some(naga::Literal::F32(v)) => v,
            other => panic!("{}: constant {name} is {other:?}, not an f32", self.label),
        }
    }

    /// The `(group, binding)` of the module-scope variable `name`.
    pub fn binding(&self, name: &str) -> Option<(u32, u32)> {
        self.module
            .global_variables
            .iter()
            .find(|(_, v)| v.name.as_deref() == Some(name))
            .and_then(|(_, v)| v.binding.as_ref())
            .map(|b| (b.group, b.binding))
    }

    /// The `@workgroup_size` of entry point `name`.
    pub fn workgroup_size(&self, name: &str) -> Option<[u32; 3]> {
        self.module
            .entry_points
            .iter()
            .find(|e| e.name == name)
            .map(|e| e.workgroup_size)
    }

    /// The entry points' names, in declaration order.
    pub fn entry_points(&self) -> Vec<&str> {
        self.module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[allow(dead_code)]
    #[repr(C)]
    struct Twin {
        normal: [f32; 3],
        material: u32,
        bin: u32,
        pad: [u32; 3],
    }

    #[allow(dead_code)]
    #[repr(C)]
    struct Wrong {
        normal: [f32; 3],
        bin: u32,
        material: u32,
        pad: [u32; 3],
    }

    const SRC: &str = "
        struct Shade {
            normal: vec3<f32>,
            material: u32,
            bin: u32,
            pad0: u32,
            pad1: u32,
            pad2: u32,
        }
        const KIND: u32 = 7u;
        const EPS: f32 = 1e-4;
        @group(0) @binding(5) var<storage, read> shades: array<Shade>;
        @compute @workgroup_size(64, 2)
        fn main() { _ = shades[0]; }
    ";

    fn wgsl() -> Wgsl {
        let shader = crate::assemble("test.wgsl", |_| Some(SRC)).unwrap();
        Wgsl::parse(&shader).unwrap()
    }

    #[test]
    fn reads_layouts_constants_bindings_and_workgroups() {
        let w = wgsl();
        let s = w.layout("Shade");
        assert_eq!((s.size, s.align), (32, 16));
        let offsets: Vec<(&str, u32, u32)> = s
            .members
            .iter()
            .map(|m| (m.name.as_str(), m.offset, m.size))
            .collect();
        assert_eq!(
            offsets,
            [
                ("normal", 0, 12),
                ("material", 12, 4),
                ("bin", 16, 4),
                ("pad0", 20, 4),
                ("pad1", 24, 4),
                ("pad2", 28, 4)
            ]
        );
        assert_eq!((w.u32("KIND"), w.f32("EPS")), (7, 1e-4));
        assert_eq!(w.binding("shades"), Some((0, 5)));
        assert_eq!(w.workgroup_size("main"), Some([64, 2, 1]));
        assert_eq!(w.entry_points(), ["main"]);
        assert!(w.struct_layout("Nothing").is_none());
    }

    #[test]
    fn twins_agree_and_a_swap_is_caught() {
        let w = wgsl().layout("Shade");
        let rust = rust_layout!(Twin {
            normal,
            material,
            bin,
            pad
        });
        assert_eq!((rust.size, rust.align), (32, 4));
        assert_twins(&w, &rust);
        let renamed = rust_layout!(Twin {
            normal,
            material => "bin",
            bin => "material",
            pad,
        });
        assert!(std::panic::catch_unwind(|| assert_twins(&w, &renamed)).is_err());
        let wrong = rust_layout!(Wrong {
            normal,
            bin,
            material,
            pad
        });
        let e = std::panic::catch_unwind(|| assert_twins(&w, &wrong)).unwrap_err();
        let msg = e.downcast_ref::<String>().unwrap();
        assert!(msg.contains("members differ"), "{msg}");
    }
}
