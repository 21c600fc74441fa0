//! Per-hour reductions of annual glare on the GPU (shaders/glare_reduce.wgsl):
//! for each hour of a sky chunk, the vertical illuminance, the solid-angle
//! weighted luminance sum, the count of pixels above a threshold and the
//! largest luminance of the picture `V . S`, computed without the picture
//! leaving the GPU. Hours with no pixel above the threshold have no glare
//! source, so their DGP follows from Ev alone; only the others need the
//! full picture and the source grouping (on the CPU, crate
//! daylight-metrics, which holds the CPU twin of this kernel).

use bytemuck::{Pod, Zeroable};
use daylight_matrix::Matrix;

use crate::context::{GpuContext, GpuError};
use crate::kernel::{Binding, Kernel};

/// The kernel's file under `shaders/`.
const SHADER: &str = "glare_reduce.wgsl";

/// Uniforms of the kernel (16 bytes), the twin of `Params` in
/// `shaders/glare_reduce.wgsl` (a test compares the two layouts).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Params {
    /// Pixels in this band.
    pixels: u32,
    /// Sky patches (inner dimension).
    patches: u32,
    /// Hours in this chunk.
    hours: u32,
    /// Luminance threshold (cd/m2).
    threshold: f32,
}
const _: () = assert!(std::mem::size_of::<Params>() == 16);

/// The compiled reduction kernel.
pub struct GlareReduce {
    kernel: Kernel,
    max_binding: u64,
}

/// One hour's reductions: `[Ev, sum omega L, pixels above threshold, max L]`.
pub type HourSums = [f32; 4];

impl GlareReduce {
    /// Compiles the kernel on `ctx`'s device.
    pub fn new(ctx: &GpuContext) -> Result<GlareReduce, GpuError> {
        let kernel = Kernel::load(ctx, SHADER, "main")?;
        let max_binding = ctx
            .limits
            .max_storage_buffer_binding_size
            .min(ctx.limits.max_buffer_size)
            // lavapipe returned wrong sums (no error) for a 70 MB view
            // band and right ones for 57 MB: bands stay well below that.
            .min(32 << 20);
        Ok(GlareReduce {
            kernel,
            max_binding,
        })
    }

    /// The same kernel with bindings of at most `bytes` (tests use tiny
    /// budgets to exercise the banding over pixels and hours).
    pub fn with_budget(mut self, bytes: u64) -> GlareReduce {
        self.max_binding = bytes.clamp(64, self.max_binding);
        self
    }

    /// The reductions of every hour (column) of `sky` seen through `view`
    /// (pixels x patches, RGB), with per-pixel weights `(cos omega, omega)`.
    pub fn run(
        &self,
        view: &Matrix,
        sky: &Matrix,
        weights: &[[f32; 2]],
        threshold: f32,
    ) -> Result<Vec<HourSums>, GpuError> {
        let bad = |m: String| GpuError::Runtime {
            context: SHADER.into(),
            message: m,
        };
        if view.cols() != sky.rows() || view.ncomp() != 3 || sky.ncomp() != 3 {
            return Err(bad(format!(
                "view {} (3 components) and sky {} do not multiply",
                view.shape(),
                sky.shape()
            )));
        }
        if weights.len() != view.rows() {
            return Err(bad(format!(
                "{} weights for {} pixels",
                weights.len(),
                view.rows()
            )));
        }
        let (patches, hours) = (view.cols(), sky.cols());
        let row_bytes = (patches * 3 * 4) as u64;
        let band = ((self.max_binding / row_bytes.max(1)) as usize).clamp(1, view.rows().max(1));
        let mut out = vec![[0f32, 0.0, 0.0, 0.0]; hours];
        // Hours per dispatch: at most 65535 workgroups, and a sky chunk
        // that fits one binding.
        let hour_cap = ((self.max_binding / (patches as u64 * 12).max(1)) as usize).clamp(1, 65535);
        let mut t0 = 0;
        while t0 < hours {
            let t1 = (t0 + hour_cap).min(hours);
            let cols: Vec<usize> = (t0..t1).collect();
            let s = sky.select_columns(&cols);
            let mut r0 = 0;
            while r0 < view.rows() {
                let r1 = (r0 + band).min(view.rows());
                let params = Params {
                    pixels: (r1 - r0) as u32,
                    patches: patches as u32,
                    hours: (t1 - t0) as u32,
                    threshold,
                };
                let vband = &view.data()[r0 * patches * 3..r1 * patches * 3];
                let bytes = self.kernel.run(
                    &[
                        Binding::Uniform(bytemuck::bytes_of(&params)),
                        Binding::Input(bytemuck::cast_slice(vband)),
                        Binding::Input(bytemuck::cast_slice(s.data())),
                        Binding::Input(bytemuck::cast_slice(&weights[r0..r1])),
                        Binding::Output(((t1 - t0) * 16) as u64),
                    ],
                    [(t1 - t0) as u32, 1, 1],
                )?;
                let sums: &[[f32; 4]] = bytemuck::cast_slice(&bytes);
                for (o, s) in out[t0..t1].iter_mut().zip(sums) {
                    o[0] += s[0];
                    o[1] += s[1];
                    o[2] += s[2];
                    o[3] = o[3].max(s[3]);
                }
                r0 = r1;
            }
            t0 = t1;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use daylight_shaders::layout::{assert_twins, Wgsl};
    use daylight_shaders::rust_layout;

    #[test]
    fn params_match_the_wgsl() {
        let w = Wgsl::load(SHADER);
        let rust = rust_layout!(Params {
            pixels,
            patches,
            hours,
            threshold
        });
        assert_twins(&w.layout("Params"), &rust);
    }
}
