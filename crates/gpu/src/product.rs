//! The batched product on the GPU, streamed over bands of rows and chunks
//! of hours so that no buffer exceeds the device's storage-binding limit
//! (128 MiB on lavapipe) whatever `N x 8760` is.
//!
//! Its accuracy is stated in the crate doc (`# Accuracy`).

use bytemuck::{Pod, Zeroable};
use daylight_matrix::product::BandFn;
use daylight_matrix::{Backend, Matrix, MatrixError};

use crate::context::{GpuContext, GpuError};
use crate::shaders;

/// The kernel's file under `shaders/`.
const SHADER: &str = "matmul.wgsl";

/// Uniform parameters of `shaders/matmul.wgsl`; the WGSL `Params` mirrors
/// it (a test compares the two layouts).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Params {
    /// Rows of the band (`a` and `c`).
    rows: u32,
    /// Inner dimension (columns of `a`, rows of `b`).
    inner: u32,
    /// Hours in the chunk (columns of `b` and `c`).
    cols: u32,
    /// Components per element.
    ncomp: u32,
}
const _: () = assert!(std::mem::size_of::<Params>() == 16);

/// Invocations per workgroup along the hours (the WGSL `@workgroup_size`).
const WORKGROUP: u32 = 64;

/// Terms summed in order before the tree of block sums (`BLOCK` in
/// `shaders/matmul.wgsl`).
const BLOCK: usize = 16;

/// The GPU product backend: one compute pipeline, created once.
pub struct GpuBackend {
    ctx: GpuContext,
    pipeline: wgpu::ComputePipeline,
    /// Largest buffer the backend allocates, in bytes.
    budget: u64,
}

impl GpuBackend {
    /// The bound on `|c - exact| / sum_k |a_k b_k|` of one element of a
    /// product with inner dimension `inner` (first order in `u = 2^-24`):
    /// the products, 15 additions within a block of 16, and the levels of
    /// the tree of block sums.
    pub fn relative_error_bound(inner: usize) -> f64 {
        let blocks = inner.div_ceil(BLOCK).max(1);
        let levels = blocks.next_power_of_two().trailing_zeros() as usize;
        (BLOCK + levels + 1) as f64 / (1u64 << 24) as f64
    }

    /// Compiles the kernel on `ctx`'s device.
    pub fn new(ctx: GpuContext) -> Result<GpuBackend, GpuError> {
        let shader = shaders::load(SHADER).map_err(|e| GpuError::Runtime {
            context: SHADER.into(),
            message: e.to_string(),
        })?;
        let module = ctx
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(shader.label()),
                source: wgpu::ShaderSource::Wgsl(shader.source().into()),
            });
        let pipeline = ctx
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(shader.label()),
                layout: None,
                module: &module,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            });
        ctx.wait(SHADER)?;
        let budget = ctx
            .limits
            .max_storage_buffer_binding_size
            .min(ctx.limits.max_buffer_size)
            .min(128 << 20);
        Ok(GpuBackend {
            ctx,
            pipeline,
            budget,
        })
    }

    /// The same backend with buffers of at most `bytes` (tests use small
    /// budgets to exercise the chunking).
    pub fn with_budget(mut self, bytes: u64) -> GpuBackend {
        self.budget = bytes.min(self.budget);
        self
    }

    /// The adapter this backend runs on.
    pub fn adapter_name(&self) -> String {
        self.ctx.adapter_name()
    }

    fn buffer(&self, label: &str, bytes: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
        self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.max(16).next_multiple_of(4),
            usage,
            mapped_at_creation: false,
        })
    }

    fn run(
        &self,
        a: &Matrix,
        b: &Matrix,
        band_rows: usize,
        emit: &mut BandFn<'_>,
    ) -> Result<(), GpuError> {
        let (m, k, n, nc) = (a.rows(), a.cols(), b.cols(), a.ncomp());
        let elem = (nc * 4) as u64;
        let max_groups = self.ctx.limits.max_compute_workgroups_per_dimension as usize;
        // Hours per chunk: B (k x tc) must fit, and one output row of tc.
        let tc = ((self.budget / (k as u64 * elem).max(1)) as usize)
            .min(n)
            .min(max_groups * WORKGROUP as usize)
            .max(1);
        // Rows per GPU tile: A (gr x k) and C (gr x tc) must fit.
        let gr = ((self.budget / ((k.max(tc)) as u64 * elem).max(1)) as usize)
            .min(band_rows)
            .min(max_groups)
            .max(1);
        if (k as u64 * elem) > self.budget || (tc as u64 * elem) > self.budget {
            return Err(GpuError::Runtime {
                context: "matmul".into(),
                message: format!(
                    "one row of {k} inner values does not fit a {} byte buffer",
                    self.budget
                ),
            });
        }
        use wgpu::BufferUsages as U;
        let a_buf = self.buffer(
            "matmul a",
            gr as u64 * k as u64 * elem,
            U::STORAGE | U::COPY_DST,
        );
        let b_buf = self.buffer(
            "matmul b",
            k as u64 * tc as u64 * elem,
            U::STORAGE | U::COPY_DST,
        );
        let c_bytes = gr as u64 * tc as u64 * elem;
        let c_buf = self.buffer("matmul c", c_bytes, U::STORAGE | U::COPY_SRC);
        let staging = self.buffer("matmul readback", c_bytes, U::MAP_READ | U::COPY_DST);
        let params = self.buffer("matmul params", 16, U::UNIFORM | U::COPY_DST);
        let bind = self
            .ctx
            .device
            .create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("matmul"),
                layout: &self.pipeline.get_bind_group_layout(0),
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: params.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: a_buf.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: b_buf.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: c_buf.as_entire_binding(),
                    },
                ],
            });

        // One chunk of hours of B, as its own k x tc matrix.
        let chunk_of_b = |t0: usize, t1: usize| -> Vec<f32> {
            let mut v = Vec::with_capacity(k * (t1 - t0) * nc);
            for kk in 0..k {
                v.extend_from_slice(&b.row(kk)[t0 * nc..t1 * nc]);
            }
            v
        };
        let single_chunk = tc >= n;
        if single_chunk {
            self.ctx
                .queue
                .write_buffer(&b_buf, 0, bytemuck::cast_slice(b.data()));
        }

        let w = n * nc;
        let mut band = vec![0f32; band_rows.min(m) * w];
        let mut r0 = 0;
        while r0 < m {
            let r1 = (r0 + band_rows).min(m);
            let mut g0 = r0;
            while g0 < r1 {
                let g1 = (g0 + gr).min(r1);
                let a_rows = &a.data()[g0 * k * nc..g1 * k * nc];
                self.ctx
                    .queue
                    .write_buffer(&a_buf, 0, bytemuck::cast_slice(a_rows));
                let mut t0 = 0;
                while t0 < n {
                    let t1 = (t0 + tc).min(n);
                    if !single_chunk {
                        self.ctx.queue.write_buffer(
                            &b_buf,
                            0,
                            bytemuck::cast_slice(&chunk_of_b(t0, t1)),
                        );
                    }
                    let p = Params {
                        rows: (g1 - g0) as u32,
                        inner: k as u32,
                        cols: (t1 - t0) as u32,
                        ncomp: nc as u32,
                    };
                    self.ctx
                        .queue
                        .write_buffer(&params, 0, bytemuck::bytes_of(&p));
                    let tile_bytes = ((g1 - g0) * (t1 - t0) * nc * 4) as u64;
                    let mut enc =
                        self.ctx
                            .device
                            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                                label: Some("matmul"),
                            });
                    {
                        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                            label: Some("matmul"),
                            timestamp_writes: None,
                        });
                        pass.set_pipeline(&self.pipeline);
                        pass.set_bind_group(0, &bind, &[]);
                        pass.dispatch_workgroups(
                            ((t1 - t0) as u32).div_ceil(WORKGROUP),
                            (g1 - g0) as u32,
                            1,
                        );
                    }
                    // The tile goes to a mappable staging buffer: storage
                    // buffers cannot be mapped directly.
                    enc.copy_buffer_to_buffer(&c_buf, 0, &staging, 0, tile_bytes);
                    self.ctx.queue.submit([enc.finish()]);
                    // Map the staging buffer, wait for the submission (poll
                    // drives the map callback), then copy the tile out.
                    let slice = staging.slice(..tile_bytes);
                    slice.map_async(wgpu::MapMode::Read, |_| {});
                    self.ctx.wait("matmul")?;
                    {
                        let view = slice.get_mapped_range().map_err(|e| GpuError::Runtime {
                            context: "matmul readback".into(),
                            message: e.to_string(),
                        })?;
                        let tile: &[f32] = bytemuck::cast_slice(&view);
                        let tw = (t1 - t0) * nc;
                        for (i, trow) in tile.chunks_exact(tw).enumerate() {
                            let dst = (g0 - r0 + i) * w + t0 * nc;
                            band[dst..dst + tw].copy_from_slice(trow);
                        }
                    }
                    // The view is dropped above: only then may we unmap.
                    staging.unmap();
                    t0 = t1;
                }
                g0 = g1;
            }
            emit(r0, &band[..(r1 - r0) * w]).map_err(|e| GpuError::Runtime {
                context: "matmul sink".into(),
                message: e.to_string(),
            })?;
            r0 = r1;
        }
        Ok(())
    }
}

impl Backend for GpuBackend {
    fn name(&self) -> String {
        format!("gpu ({})", self.ctx.adapter_name())
    }

    fn dense_bands(
        &self,
        a: &Matrix,
        b: &Matrix,
        band_rows: usize,
        emit: &mut BandFn<'_>,
    ) -> Result<(), MatrixError> {
        // Errors from the sink pass through unchanged; GPU errors become
        // backend errors.
        let mut sink_err = None;
        let res = self.run(a, b, band_rows, &mut |r, v| {
            emit(r, v).map_err(|e| {
                let msg = e.to_string();
                sink_err = Some(e);
                MatrixError::backend(msg)
            })
        });
        match (res, sink_err) {
            (Ok(()), _) => Ok(()),
            (Err(_), Some(e)) => Err(e),
            (Err(e), None) => Err(MatrixError::backend(e.to_string())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use daylight_shaders::layout::{assert_twins, Wgsl};
    use daylight_shaders::rust_layout;

    #[test]
    fn params_and_constants_match_the_wgsl() {
        let w = Wgsl::load(SHADER);
        let rust = rust_layout!(Params {
            rows,
            inner,
            cols,
            ncomp
        });
        assert_twins(&w.layout("Params"), &rust);
        assert_eq!(w.u32("BLOCK") as usize, BLOCK);
        assert_eq!(w.workgroup_size("main"), Some([WORKGROUP, 1, 1]));
    }
}
