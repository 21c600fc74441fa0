//! A generic runner for one compute kernel: storage buffers in, one
//! storage buffer out. The BSDF and BVH kernels (and their "WGSL equals
//! CPU" tests) run through it; the product has its own streaming driver.
//!
//! The caller lists the bindings of group 0 in binding order
//! ([`Binding`]): uniforms, read-only storage inputs, and exactly one
//! read-write storage output, which is read back. Inputs that many runs
//! share (a BVH, a material table) are uploaded once ([`Kernel::upload`])
//! and bound as [`Binding::Resident`], so streamed chunks do not copy them
//! again.

use crate::context::{GpuContext, GpuError};

/// A compiled kernel, reusable across dispatches.
pub struct Kernel {
    ctx: GpuContext,
    pipeline: wgpu::ComputePipeline,
    label: String,
}

impl Kernel {
    /// Compiles `entry` of the WGSL `source` (labelled `label`, the file name).
    pub fn new(
        ctx: &GpuContext,
        label: &str,
        source: &str,
        entry: &str,
    ) -> Result<Kernel, GpuError> {
        let module = ctx
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
        let pipeline = ctx
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout: None,
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            });
        ctx.wait(label)?;
        Ok(Kernel {
            ctx: ctx.clone(),
            pipeline,
            label: label.to_string(),
        })
    }

    /// Compiles `entry` of the shader `file` of `shaders/` as the loader
    /// assembles it ([`daylight_shaders::load`]: the file after everything
    /// its `// requires:` headers name), labelled by the file name. A file
    /// that is not embedded or whose headers do not resolve is a
    /// [`GpuError::Runtime`] naming it.
    pub fn load(ctx: &GpuContext, file: &str, entry: &str) -> Result<Kernel, GpuError> {
        let shader = daylight_shaders::load(file).map_err(|e| GpuError::Runtime {
            context: file.to_string(),
            message: e.to_string(),
        })?;
        Kernel::new(ctx, shader.label(), shader.source(), entry)
    }

    /// Uploads `data` once as a read-only storage buffer for
    /// [`Binding::Resident`] in later runs of this (or any) kernel on the
    /// same device.
    pub fn upload(&self, label: &str, data: &[u8]) -> DeviceBuffer {
        let buffer = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: (data.len() as u64).max(16).next_multiple_of(16),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.ctx.queue.write_buffer(&buffer, 0, &pad4(data));
        DeviceBuffer {
            buffer,
            bytes: data.len() as u64,
        }
    }

    /// Runs `workgroups` of the kernel with `bindings` (group 0, binding
    /// `i` is `bindings[i]`) and returns the bytes of the output binding.
    pub fn run(&self, bindings: &[Binding<'_>], workgroups: [u32; 3]) -> Result<Vec<u8>, GpuError> {
        use wgpu::BufferUsages as U;
        let dev = &self.ctx.device;
        let make = |label: String, size: u64, usage: wgpu::BufferUsages| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&label),
                size: size.max(16).next_multiple_of(16),
                usage,
                mapped_at_creation: false,
            })
        };
        let mut buffers = Vec::new();
        let mut output = None;
        for (i, b) in bindings.iter().enumerate() {
            let label = format!("{} binding {i}", self.label);
            let buf = match b {
                Binding::Unused => {
                    buffers.push(None);
                    continue;
                }
                // A clone of the handle: the buffer itself stays put.
                Binding::Resident(b) => b.buffer.clone(),
                Binding::Uniform(data) => {
                    let buf = make(label, data.len() as u64, U::UNIFORM | U::COPY_DST);
                    self.ctx.queue.write_buffer(&buf, 0, &pad4(data));
                    buf
                }
                Binding::Input(data) => {
                    let buf = make(label, data.len() as u64, U::STORAGE | U::COPY_DST);
                    self.ctx.queue.write_buffer(&buf, 0, &pad4(data));
                    buf
                }
                Binding::Output(bytes) => {
                    if output.is_some() {
                        return Err(GpuError::Runtime {
                            context: self.label.clone(),
                            message: "more than one output binding".into(),
                        });
                    }
                    output = Some((i, *bytes));
                    make(label, *bytes, U::STORAGE | U::COPY_SRC)
                }
            };
            buffers.push(Some(buf));
        }
        let Some((out_index, output_bytes)) = output else {
            return Err(GpuError::Runtime {
                context: self.label.clone(),
                message: "no output binding".into(),
            });
        };
        let entries: Vec<_> = buffers
            .iter()
            .enumerate()
            .filter_map(|(i, b)| {
                b.as_ref().map(|b| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.as_entire_binding(),
                })
            })
            .collect();
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(&self.label),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let size = output_bytes.next_multiple_of(4).max(4);
        let staging = make(
            format!("{} readback", self.label),
            size,
            U::MAP_READ | U::COPY_DST,
        );
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some(&self.label),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(&self.label),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(workgroups[0], workgroups[1], workgroups[2]);
        }
        let out_buf = buffers[out_index]
            .as_ref()
            .expect("the output binding has a buffer");
        enc.copy_buffer_to_buffer(out_buf, 0, &staging, 0, size);
        self.ctx.queue.submit([enc.finish()]);
        // Map, wait (poll drives the callback), copy out, unmap.
        let slice = staging.slice(..size);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        self.ctx.wait(&self.label)?;
        let bytes = {
            let view = slice.get_mapped_range().map_err(|e| GpuError::Runtime {
                context: format!("{} readback", self.label),
                message: e.to_string(),
            })?;
            view[..output_bytes as usize].to_vec()
        };
        staging.unmap();
        Ok(bytes)
    }
}

/// One binding of a kernel run through [`Kernel::run`].
#[derive(Clone, Copy, Debug)]
pub enum Binding<'a> {
    /// A `var<uniform>` with these bytes.
    Uniform(&'a [u8]),
    /// A `var<storage, read>` with these bytes.
    Input(&'a [u8]),
    /// The `var<storage, read_write>` output of this many bytes, read back.
    Output(u64),
    /// A read-only storage input uploaded before ([`Kernel::upload`]).
    Resident(&'a DeviceBuffer),
    /// A binding number the entry point does not use (another entry point
    /// of the same source does): nothing is bound.
    Unused,
}

/// A storage buffer resident on the device, made by [`Kernel::upload`].
#[derive(Debug)]
pub struct DeviceBuffer {
    buffer: wgpu::Buffer,
    bytes: u64,
}

impl DeviceBuffer {
    /// Bytes of data uploaded (the buffer may be padded beyond them).
    pub fn len(&self) -> u64 {
        self.bytes
    }

    /// Whether no data was uploaded.
    pub fn is_empty(&self) -> bool {
        self.bytes == 0
    }
}

/// Buffer writes must be a multiple of 4 bytes long.
fn pad4(data: &[u8]) -> std::borrow::Cow<'_, [u8]> {
    if data.len().is_multiple_of(4) && !data.is_empty() {
        std::borrow::Cow::Borrowed(data)
    } else {
        let mut v = data.to_vec();
        v.resize(data.len().next_multiple_of(4).max(4), 0);
        std::borrow::Cow::Owned(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_a_kernel_with_inputs_output_and_uniform() {
        let Some(ctx) = GpuContext::for_tests() else {
            return;
        };
        let src = "
            @group(0) @binding(0) var<uniform> scale: vec4<f32>;
            @group(0) @binding(1) var<storage, read> xs: array<f32>;
            @group(0) @binding(2) var<storage, read> ys: array<f32>;
            @group(0) @binding(3) var<storage, read_write> out: array<f32>;
            @compute @workgroup_size(64)
            fn main(@builtin(global_invocation_id) g: vec3<u32>) {
                if (g.x < arrayLength(&out)) { out[g.x] = scale.x * xs[g.x] + ys[g.x]; }
            }";
        let k = Kernel::new(&ctx, "test.wgsl", src, "main").unwrap();
        let xs: Vec<f32> = (0..100).map(|i| i as f32).collect();
        let ys = vec![0.5f32; 100];
        let scale = [2f32, 0.0, 0.0, 0.0];
        let out = k
            .run(
                &[
                    Binding::Uniform(bytemuck::cast_slice(&scale)),
                    Binding::Input(bytemuck::cast_slice(&xs)),
                    Binding::Input(bytemuck::cast_slice(&ys)),
                    Binding::Output(400),
                ],
                [2, 1, 1],
            )
            .unwrap();
        let out: &[f32] = bytemuck::cast_slice(&out);
        assert_eq!(out[0], 0.5);
        assert_eq!(out[99], 198.5);
    }

    #[test]
    fn a_resident_input_serves_many_runs() {
        let Some(ctx) = GpuContext::for_tests() else {
            return;
        };
        let src = "
            @group(0) @binding(0) var<uniform> scale: vec4<f32>;
            @group(0) @binding(1) var<storage, read> xs: array<f32>;
            @group(0) @binding(2) var<storage, read_write> out: array<f32>;
            @compute @workgroup_size(64)
            fn main(@builtin(global_invocation_id) g: vec3<u32>) {
                if (g.x < arrayLength(&out)) { out[g.x] = scale.x * xs[g.x]; }
            }";
        let k = Kernel::new(&ctx, "resident.wgsl", src, "main").unwrap();
        let xs: Vec<f32> = (0..64).map(|i| i as f32).collect();
        let resident = k.upload("xs", bytemuck::cast_slice(&xs));
        assert_eq!(resident.len(), 256);
        for s in [1f32, 3.0] {
            let scale = [s, 0.0, 0.0, 0.0];
            let out = k
                .run(
                    &[
                        Binding::Uniform(bytemuck::cast_slice(&scale)),
                        Binding::Resident(&resident),
                        Binding::Output(256),
                    ],
                    [1, 1, 1],
                )
                .unwrap();
            let out: Vec<f32> = bytemuck::pod_collect_to_vec(&out);
            assert_eq!(out[10], 10.0 * s);
        }
    }

    #[test]
    fn a_broken_shader_is_an_error_not_a_panic() {
        let Some(ctx) = GpuContext::for_tests() else {
            return;
        };
        let e = Kernel::new(&ctx, "broken.wgsl", "fn main( {", "main")
            .err()
            .expect("fails");
        assert!(e.to_string().contains("broken.wgsl"), "{e}");
        let e = Kernel::load(&ctx, "nothing.wgsl", "main")
            .err()
            .expect("fails");
        assert!(e.to_string().contains("nothing.wgsl"), "{e}");
    }
}
