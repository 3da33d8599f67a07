//! GPU side of the 3D view, in the shape of egui's `custom3d_wgpu` example: [`install`] builds
//! the pipelines and the static unit meshes once and stores them in egui-wgpu's
//! `CallbackResources`; every frame the view adds a [`SceneCallback`] whose `prepare` uploads
//! the frame's geometry into grow-only buffers and whose `paint` draws inside egui's render pass.
//!
//! With a capture asked for ([`super::capture`]), `prepare` also draws the same geometry into an
//! offscreen texture at a multiple of the view's size and copies it out for reading back.
//!
//! Draw order: grid (translucent, no depth write), meshes and opaque lines (depth-writing),
//! fading trails, then hull faces (translucent, no depth write) so the hull tints what is behind
//! it without hiding it.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};

use egui_wgpu::wgpu;
use wgpu::util::DeviceExt as _;

use super::capture::{self, Capture, Readback, State};
use super::frame::{
    FaceVertex, FrameGeometry, LineSegment, MeshInstance, RING_SEGMENTS, RingInstance,
};
use super::mesh::{MESH_KINDS, MeshRange, MeshVertex, unit_meshes};

/// Depth format of the pipelines; eframe must be started with `depth_buffer: 24`.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// Uniform block shared by all pipelines (96 bytes, a multiple of 16 as WebGL2 wants).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Uniforms {
    /// World → clip.
    pub clip_from_world: [[f32; 4]; 4],
    /// Unit direction towards the light (world), w unused.
    pub light_dir: [f32; 4],
    /// Viewport size [px] in x, y; z is set by the renderer (1 = encode to sRGB); w unused.
    pub viewport: [f32; 4],
}

/// Spare frame geometries, returned by [`SceneCallback`] when egui drops it.
pub type GeometryPool = std::sync::Arc<std::sync::Mutex<Vec<FrameGeometry>>>;

/// Everything one frame of one view draws.
pub struct SceneCallback {
    /// Which view's buffers to use (several 3D views may be on screen at once).
    pub view_id: egui::Id,
    /// Camera and viewport.
    pub uniforms: Uniforms,
    /// Geometry built from the scene.
    pub geometry: FrameGeometry,
    /// Where `geometry` goes back to when the callback is dropped.
    pub pool: GeometryPool,
    /// A picture of this frame asked for (or still being read back), and the view's background.
    pub capture: Option<(Capture, egui::Color32)>,
}

impl Drop for SceneCallback {
    fn drop(&mut self) {
        if let Ok(mut pool) = self.pool.lock()
            && pool.len() < 3
        {
            pool.push(std::mem::take(&mut self.geometry));
        }
    }
}

/// Install the 3D view's pipelines into egui-wgpu's callback resources. Call once at start-up
/// with the app's render state (`CreationContext::wgpu_render_state`); `msaa_samples` must be
/// eframe's `NativeOptions::multisampling` (0 or 1 = off; always 1 on the web).
pub fn install(render_state: &egui_wgpu::RenderState, msaa_samples: u32) {
    install_into(
        &mut render_state.renderer.write(),
        &render_state.device,
        render_state.target_format,
        msaa_samples,
    );
}

/// [`install`] into a renderer made by hand (headless tests render without a window).
pub fn install_into(
    renderer: &mut egui_wgpu::Renderer,
    device: &wgpu::Device,
    target_format: wgpu::TextureFormat,
    msaa_samples: u32,
) {
    let resources = Resources::new(device, target_format, msaa_samples.max(1));
    renderer.callback_resources.insert(resources);
}

/// Set once the missing-pipelines warning has been logged.
static WARNED_NOT_INSTALLED: AtomicBool = AtomicBool::new(false);

/// Pipelines, static meshes and per-view buffers; lives in `CallbackResources`.
struct Resources {
    mesh_pipeline: wgpu::RenderPipeline,
    opaque_line_pipeline: wgpu::RenderPipeline,
    fading_line_pipeline: wgpu::RenderPipeline,
    ring_pipeline: wgpu::RenderPipeline,
    face_pipeline: wgpu::RenderPipeline,
    bind_group_layout: wgpu::BindGroupLayout,
    mesh_vertices: wgpu::Buffer,
    mesh_indices: wgpu::Buffer,
    mesh_ranges: [MeshRange; MESH_KINDS],
    /// The target is an sRGB format: write linear colours and let the hardware encode.
    target_is_srgb: bool,
    /// Colour format and MSAA sample count the pipelines were built for (offscreen captures too).
    target_format: wgpu::TextureFormat,
    samples: u32,
    views: HashMap<egui::Id, ViewBuffers>,
}

/// Buffers of one view, reused across frames.
struct ViewBuffers {
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    instances: GrowBuffer,
    lines: GrowBuffer,
    rings: GrowBuffer,
    faces: GrowBuffer,
}

/// A vertex buffer that is only ever replaced by a larger one.
struct GrowBuffer {
    buffer: wgpu::Buffer,
    label: &'static str,
}

impl GrowBuffer {
    const MIN_BYTES: u64 = 16 * 1024;

    fn new(device: &wgpu::Device, label: &'static str) -> Self {
        Self {
            buffer: Self::create(device, label, Self::MIN_BYTES),
            label,
        }
    }

    fn create(device: &wgpu::Device, label: &'static str, size: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Upload `bytes` (a multiple of 4 long), growing to the next power of two if needed.
    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        let needed = bytes.len() as u64;
        if let Some(size) = grown_size(self.buffer.size(), needed, Self::MIN_BYTES) {
            self.buffer = Self::create(device, self.label, size);
        }
        if needed > 0 {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
    }
}

/// The size a grow-only buffer of `current` bytes must be replaced by to hold `needed` bytes
/// (the next power of two, at least `min`), or `None` if it is big enough.
fn grown_size(current: u64, needed: u64, min: u64) -> Option<u64> {
    (needed > current).then(|| needed.next_power_of_two().max(min))
}

/// Premultiplied "over", the same blend egui uses (alpha accumulates for transparent windows).
const BLEND: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::OneMinusDstAlpha,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
};

impl Resources {
    fn new(device: &wgpu::Device, target_format: wgpu::TextureFormat, samples: u32) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("view3d.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("view3d.wgsl").into()),
        });
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view3d_uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(size_of::<Uniforms>() as u64),
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("view3d"),
            bind_group_layouts: &[Some(&bind_group_layout)],
            immediate_size: 0,
        });

        let make = |label: &str,
                    vs: &str,
                    fs: &str,
                    buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                    depth_write: bool,
                    blend: Option<wgpu::BlendState>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(vs),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    // Hull faces and thin fins are seen from both sides; the meshes are cheap.
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: samples,
                    mask: !0,
                    alpha_to_coverage_enabled: false,
                },
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fs),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: target_format,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };

        let mesh_vertex = wgpu::VertexBufferLayout {
            array_stride: size_of::<MeshVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32],
        };
        let mesh_instance = wgpu::VertexBufferLayout {
            array_stride: size_of::<MeshInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![
                3 => Float32x3, 4 => Float32x3, 5 => Float32x3,
                6 => Float32x3, 7 => Float32x3, 8 => Float32x4
            ],
        };
        let line_instance = wgpu::VertexBufferLayout {
            array_stride: size_of::<LineSegment>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4, 3 => Float32x4],
        };
        let ring_instance = wgpu::VertexBufferLayout {
            array_stride: size_of::<RingInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4],
        };
        let face_vertex = wgpu::VertexBufferLayout {
            array_stride: size_of::<FaceVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4],
        };

        let mesh_pipeline = make(
            "view3d_mesh",
            "vs_mesh",
            "fs_mesh",
            &[Some(mesh_vertex), Some(mesh_instance)],
            true,
            None,
        );
        let opaque_line_pipeline = make(
            "view3d_line_opaque",
            "vs_line",
            "fs_line",
            &[Some(line_instance.clone())],
            true,
            Some(BLEND),
        );
        let fading_line_pipeline = make(
            "view3d_line_fading",
            "vs_line",
            "fs_line",
            &[Some(line_instance)],
            false,
            Some(BLEND),
        );
        let ring_pipeline = make(
            "view3d_ring",
            "vs_ring",
            "fs_line",
            &[Some(ring_instance)],
            true,
            Some(BLEND),
        );
        let face_pipeline = make(
            "view3d_face",
            "vs_face",
            "fs_face",
            &[Some(face_vertex)],
            false,
            Some(BLEND),
        );

        let (meshes, mesh_ranges) = unit_meshes();
        let mesh_vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view3d_mesh_vertices"),
            contents: bytemuck::cast_slice(&meshes.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let mesh_indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view3d_mesh_indices"),
            contents: bytemuck::cast_slice(&meshes.indices),
            usage: wgpu::BufferUsages::INDEX,
        });

        Self {
            mesh_pipeline,
            opaque_line_pipeline,
            fading_line_pipeline,
            ring_pipeline,
            face_pipeline,
            bind_group_layout,
            mesh_vertices,
            mesh_indices,
            mesh_ranges,
            target_is_srgb: target_format.is_srgb(),
            target_format,
            samples,
            views: HashMap::new(),
        }
    }

    fn view_buffers(&mut self, device: &wgpu::Device, id: egui::Id) -> &mut ViewBuffers {
        let layout = &self.bind_group_layout;
        self.views.entry(id).or_insert_with(|| {
            let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("view3d_uniforms"),
                size: size_of::<Uniforms>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("view3d_uniforms"),
                layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniforms.as_entire_binding(),
                }],
            });
            ViewBuffers {
                uniforms,
                bind_group,
                instances: GrowBuffer::new(device, "view3d_instances"),
                lines: GrowBuffer::new(device, "view3d_lines"),
                rings: GrowBuffer::new(device, "view3d_rings"),
                faces: GrowBuffer::new(device, "view3d_faces"),
            }
        })
    }
}

impl egui_wgpu::CallbackTrait for SceneCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen_descriptor: &egui_wgpu::ScreenDescriptor,
        _egui_encoder: &mut wgpu::CommandEncoder,
        callback_resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(resources) = callback_resources.get_mut::<Resources>() else {
            if !WARNED_NOT_INSTALLED.swap(true, Ordering::Relaxed) {
                log::warn!(
                    "3D view: pipelines missing; call view3d::install(render_state, msaa) at start-up"
                );
            }
            return Vec::new();
        };
        let mut uniforms = self.uniforms;
        uniforms.viewport[2] = if resources.target_is_srgb { 0.0 } else { 1.0 };
        let view = resources.view_buffers(device, self.view_id);
        queue.write_buffer(&view.uniforms, 0, bytemuck::bytes_of(&uniforms));
        view.instances.write(
            device,
            queue,
            bytemuck::cast_slice(&self.geometry.instances),
        );
        view.lines
            .write(device, queue, bytemuck::cast_slice(&self.geometry.lines));
        view.rings
            .write(device, queue, bytemuck::cast_slice(&self.geometry.rings));
        view.faces
            .write(device, queue, bytemuck::cast_slice(&self.geometry.faces));
        if let Some((capture, background)) = &self.capture {
            self.capture(device, queue, resources, capture, *background);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        callback_resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(resources) = callback_resources.get::<Resources>() else {
            return;
        };
        let Some(view) = resources.views.get(&self.view_id) else {
            return;
        };
        self.draw(render_pass, resources, view);
    }
}

impl SceneCallback {
    /// Every draw of the frame into `render_pass` (the view's pass or an offscreen one).
    fn draw(
        &self,
        render_pass: &mut wgpu::RenderPass<'_>,
        resources: &Resources,
        view: &ViewBuffers,
    ) {
        let g = &self.geometry;
        render_pass.set_bind_group(0, &view.bind_group, &[]);

        let lines = |pass: &mut wgpu::RenderPass<'_>,
                     pipeline: &wgpu::RenderPipeline,
                     range: &std::ops::Range<u32>| {
            if range.is_empty() {
                return;
            }
            pass.set_pipeline(pipeline);
            pass.set_vertex_buffer(0, view.lines.buffer.slice(..));
            pass.draw(0..6, range.clone());
        };

        lines(render_pass, &resources.fading_line_pipeline, &g.grid_lines);

        if !g.instances.is_empty() {
            render_pass.set_pipeline(&resources.mesh_pipeline);
            render_pass.set_vertex_buffer(1, view.instances.buffer.slice(..));
            render_pass
                .set_index_buffer(resources.mesh_indices.slice(..), wgpu::IndexFormat::Uint32);
            for (mesh, instances) in resources.mesh_ranges.iter().zip(&g.instance_ranges) {
                if !instances.is_empty() {
                    // WebGL2 has no base-vertex draws (glow panics on them): offset the vertex
                    // buffer to the mesh's first vertex instead and draw with base vertex 0.
                    let first_vertex_bytes =
                        u64::from(mesh.first_vertex) * std::mem::size_of::<MeshVertex>() as u64;
                    render_pass
                        .set_vertex_buffer(0, resources.mesh_vertices.slice(first_vertex_bytes..));
                    render_pass.draw_indexed(mesh.indices.clone(), 0, instances.clone());
                }
            }
        }

        lines(
            render_pass,
            &resources.opaque_line_pipeline,
            &g.opaque_lines,
        );
        if !g.rings.is_empty() {
            render_pass.set_pipeline(&resources.ring_pipeline);
            render_pass.set_vertex_buffer(0, view.rings.buffer.slice(..));
            render_pass.draw(0..6 * RING_SEGMENTS, 0..g.rings.len() as u32);
        }
        lines(
            render_pass,
            &resources.fading_line_pipeline,
            &g.fading_lines,
        );

        if !g.faces.is_empty() {
            render_pass.set_pipeline(&resources.face_pipeline);
            render_pass.set_vertex_buffer(0, view.faces.buffer.slice(..));
            render_pass.draw(0..g.faces.len() as u32, 0..1);
        }
    }

    /// Advance this view's capture: render a requested one offscreen and start reading it back
    /// (natively waiting for it), or collect a read-back the browser has finished mapping.
    fn capture(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        resources: &Resources,
        capture: &Capture,
        background: egui::Color32,
    ) {
        let Ok(mut state) = capture.0.lock() else {
            return;
        };
        let readback = match std::mem::take(&mut *state) {
            State::Requested { scale } => {
                let Some(view) = resources.views.get(&self.view_id) else {
                    *state = State::Done(Err("3D view picture: the view has no buffers".into()));
                    return;
                };
                match self.render_offscreen(device, queue, resources, view, scale, background) {
                    Ok(r) => r,
                    Err(e) => {
                        *state = State::Done(Err(e));
                        return;
                    }
                }
            }
            State::Pending(r) => r,
            other => {
                *state = other;
                return;
            }
        };
        // Natively the copy is waited for now; in the browser the mapping resolves on its own
        // (WebGPU) or on a later poll (WebGL2), and a later frame collects it.
        #[cfg(not(target_arch = "wasm32"))]
        let polled = device.poll(wgpu::PollType::wait_indefinitely());
        #[cfg(target_arch = "wasm32")]
        let polled = device.poll(wgpu::PollType::Poll);
        if let Err(e) = polled {
            log::warn!("3D view picture: polling the device: {e}");
        }
        *state = match capture::mapping_result(&readback) {
            Some(Ok(())) => State::Done(capture::finish(&readback)),
            Some(Err(e)) => State::Done(Err(format!("3D view picture: reading back: {e}"))),
            None => State::Pending(readback),
        };
    }

    /// Draw the frame into a texture `scale` × the view's pixel size (same camera and uniforms,
    /// so line widths and markers scale with it), copy it into a mappable buffer and ask for the
    /// mapping.
    fn render_offscreen(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        resources: &Resources,
        view: &ViewBuffers,
        scale: u32,
        background: egui::Color32,
    ) -> Result<Readback, String> {
        let bgra = match resources.target_format {
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb => true,
            wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Rgba8UnormSrgb => false,
            other => {
                return Err(format!(
                    "3D view picture: the window's colour format {other:?} cannot be read back as 8-bit RGBA"
                ));
            }
        };
        let px = |v: f32| (v.round().max(1.0) as u32).saturating_mul(scale.max(1));
        let (width, height) = (px(self.uniforms.viewport[0]), px(self.uniforms.viewport[1]));
        let max = device.limits().max_texture_dimension_2d;
        if width > max || height > max {
            return Err(format!(
                "3D view picture: {width} × {height} px is more than this GPU renders at once ({max} px a side); make the window or the view smaller"
            ));
        }
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label: &str, format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let format = resources.target_format;
        let color = texture(
            "view3d_capture",
            format,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let color_view = color.create_view(&wgpu::TextureViewDescriptor::default());
        let msaa_view = (resources.samples > 1).then(|| {
            texture(
                "view3d_capture_msaa",
                format,
                resources.samples,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
            .create_view(&wgpu::TextureViewDescriptor::default())
        });
        let depth_view = texture(
            "view3d_capture_depth",
            DEPTH_FORMAT,
            resources.samples,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        )
        .create_view(&wgpu::TextureViewDescriptor::default());
        // An sRGB target takes linear clear values; a plain one stores them as given.
        let clear = if resources.target_is_srgb {
            let [r, g, b, a] = egui::Rgba::from(background).to_array();
            [r, g, b, a]
        } else {
            background.to_normalized_gamma_f32()
        }
        .map(f64::from);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("view3d_capture"),
        });
        {
            let (target, resolve) = match &msaa_view {
                Some(msaa) => (msaa, Some(&color_view)),
                None => (&color_view, None),
            };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("view3d_capture"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: resolve,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: clear[0],
                            g: clear[1],
                            b: clear[2],
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.draw(&mut pass, resources, view);
        }
        let padded_bytes_per_row = capture::padded_bytes_per_row(width);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("view3d_capture_readback"),
            size: u64::from(padded_bytes_per_row) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &color,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_bytes_per_row),
                    rows_per_image: Some(height),
                },
            },
            size,
        );
        // Submitted ahead of egui's own work: it reads only buffers this frame's `prepare` wrote.
        queue.submit([encoder.finish()]);
        let mapped = std::sync::Arc::new(std::sync::Mutex::new(None));
        let done = std::sync::Arc::clone(&mapped);
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            if let Ok(mut m) = done.lock() {
                *m = Some(r.map_err(|e| e.to_string()));
            }
        });
        Ok(Readback {
            buffer,
            width,
            height,
            padded_bytes_per_row,
            bgra,
            mapped,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instance_buffers_grow_past_their_initial_size() {
        // 10,000 AUV instances (80 bytes each) outgrow the 16 KiB start: the replacement holds
        // them all, shrinking never happens, and a buffer that fits is kept.
        let min = GrowBuffer::MIN_BYTES;
        let needed = 10_000 * size_of::<MeshInstance>() as u64;
        let grown = grown_size(min, needed, min).expect("must grow");
        assert!(grown >= needed && grown < 2 * needed);
        assert_eq!(grown_size(grown, needed, min), None);
        assert_eq!(grown_size(grown, 10, min), None);
        assert_eq!(grown_size(min, min + 1, min), Some(2 * min));
    }
}
