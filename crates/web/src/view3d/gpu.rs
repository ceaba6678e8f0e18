//! The wgpu renderer of the 3D view (wasm only), exported to JS as [`ArmView`].
//!
//! # Which backend
//!
//! [`ArmView::create`] tries WebGPU first: when `navigator.gpu` exists it makes an instance with
//! `Backends::BROWSER_WEBGPU` and asks for an adapter and a device *before* touching the canvas.
//! Only when both come it takes the canvas's `webgpu` context. If `navigator.gpu` is missing,
//! or no adapter or device comes (headless Chromium without `--enable-unsafe-webgpu`, say),
//! the canvas is still untouched, so it falls back to an instance with `Backends::GL`: WebGL2,
//! with the surface made first (a WebGL2 adapter needs it) and
//! `Limits::downlevel_webgl2_defaults()`. [`ArmView::backend`] says which one won.
//!
//! # Drawing
//!
//! On demand only: the page calls [`ArmView::draw`] after each step, drag, orbit or resize;
//! there is no animation loop. Three pipelines share one WGSL shader and a uniform buffer
//! (view-projection matrix, plus a flag that decodes the sRGB vertex colours when the surface
//! format is sRGB): opaque triangles with depth writes, then lines, then the translucent
//! spheres alpha-blended without depth writes. The static scene's buffers are cached per
//! world; the end-effector, cones and spheres are rebuilt every frame from the environment.
//!
//! # Failure
//!
//! Nothing here panics or logs on a GPU problem: an outdated or lost surface is reconfigured
//! and the frame skipped, a timeout or occluded surface skips the frame, a lost device stops
//! drawing, and uncaptured GPU errors are kept (not thrown) for [`ArmView::last_error`].

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

use super::camera::OrbitCamera;
use super::drag::{DragMode, drag_spec, pick};
use super::mesh::{VERTEX_SIZE, Vertex, dynamic_mesh, static_mesh, to_bytes};
use crate::WorldView;

/// The depth buffer's format (supported by WebGPU and WebGL2 alike).
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;
/// The uniform block: a `mat4x4<f32>` and a `vec4<f32>` of flags.
const UNIFORM_SIZE: u64 = 80;
/// The smallest vertex buffer allocated (bytes); buffers grow by doubling.
const MIN_BUFFER: u64 = 4096;

const SHADER: &str = r"
struct Uniforms {
    view_proj: mat4x4<f32>,
    // x > 0.5: the target is sRGB, so decode the sRGB-encoded vertex colours to linear.
    flags: vec4<f32>,
};
@group(0) @binding(0) var<uniform> u: Uniforms;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec4<f32>,
};

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) colour: vec4<f32>) -> VertexOut {
    var out: VertexOut;
    out.clip = u.view_proj * vec4<f32>(position, 1.0);
    var rgb = colour.rgb;
    if (u.flags.x > 0.5) {
        rgb = pow(rgb, vec3<f32>(2.2));
    }
    out.colour = vec4<f32>(rgb, colour.a);
    return out;
}

@fragment
fn fs_main(v: VertexOut) -> @location(0) vec4<f32> {
    return v.colour;
}
";

const ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];

/// Which browser API draws the view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Backend {
    WebGpu,
    WebGl2,
}

impl Backend {
    fn name(self) -> &'static str {
        match self {
            Backend::WebGpu => "webgpu",
            Backend::WebGl2 => "webgl2",
        }
    }
}

/// A vertex buffer that grows as needed and remembers how many vertices it holds.
#[derive(Default)]
struct VertexBuffer {
    buffer: Option<wgpu::Buffer>,
    capacity: u64,
    count: u32,
}

impl VertexBuffer {
    fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, vertices: &[Vertex]) {
        self.count = u32::try_from(vertices.len()).unwrap_or(0);
        if self.count == 0 {
            return;
        }
        let bytes = to_bytes(vertices);
        let size = bytes.len() as u64;
        if self.buffer.is_none() || self.capacity < size {
            let capacity = size.next_power_of_two().max(MIN_BUFFER);
            self.buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("siams view3d vertices"),
                size: capacity,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
            self.capacity = capacity;
        }
        if let Some(buffer) = &self.buffer {
            queue.write_buffer(buffer, 0, &bytes);
        }
    }

    fn draw<'a>(&'a self, pass: &mut wgpu::RenderPass<'a>) {
        if let (Some(buffer), count @ 1..) = (&self.buffer, self.count) {
            let bytes = u64::from(count) * VERTEX_SIZE as u64;
            pass.set_vertex_buffer(0, buffer.slice(0..bytes));
            pass.draw(0..count, 0..1);
        }
    }
}

/// The page's 3D view of the arm world, drawn with wgpu on a canvas.
///
/// JS: `const view = await ArmView.create(canvas)`; then `view.draw(world)` whenever something
/// changed, `view.orbit(dYaw, dPitch)`, `view.zoom(factor)`, `view.resize(w, h)`,
/// `view.pick(world, x, y)` and `view.drag_spec(world, prop, x, y, along)`.
#[wasm_bindgen]
pub struct ArmView {
    canvas: HtmlCanvasElement,
    backend: Backend,
    // Kept alive for the surface's sake.
    _instance: wgpu::Instance,
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    max_dimension: u32,
    depth: wgpu::TextureView,
    solid: wgpu::RenderPipeline,
    translucent: wgpu::RenderPipeline,
    lines: wgpu::RenderPipeline,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    decode_srgb: bool,
    /// The world the static buffers hold (its name and quad count).
    static_key: Option<(&'static str, usize)>,
    static_solid: VertexBuffer,
    static_lines: VertexBuffer,
    dynamic_solid: VertexBuffer,
    dynamic_translucent: VertexBuffer,
    dynamic_lines: VertexBuffer,
    camera: OrbitCamera,
    lost: Arc<AtomicBool>,
    last_error: Arc<Mutex<Option<String>>>,
    /// Why WebGPU was not used, when it was not.
    fallback_reason: Option<String>,
}

/// Whether the page has `navigator.gpu` (it may still have no adapter).
fn has_webgpu() -> bool {
    let global = js_sys::global();
    let present = |v: &JsValue| !v.is_undefined() && !v.is_null();
    js_sys::Reflect::get(&global, &JsValue::from_str("navigator"))
        .ok()
        .filter(present)
        .and_then(|navigator| js_sys::Reflect::get(&navigator, &JsValue::from_str("gpu")).ok())
        .is_some_and(|gpu| present(&gpu))
}

fn depth_view(device: &wgpu::Device, width: u32, height: u32) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("siams view3d depth"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        })
        .create_view(&wgpu::TextureViewDescriptor::default())
}

struct PipelineSet {
    solid: wgpu::RenderPipeline,
    translucent: wgpu::RenderPipeline,
    lines: wgpu::RenderPipeline,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

fn pipelines(device: &wgpu::Device, format: wgpu::TextureFormat) -> PipelineSet {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("siams view3d shader"),
        source: wgpu::ShaderSource::Wgsl(SHADER.into()),
    });
    let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("siams view3d uniforms"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: wgpu::BufferSize::new(UNIFORM_SIZE),
            },
            count: None,
        }],
    });
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("siams view3d layout"),
        bind_group_layouts: &[Some(&bind_group_layout)],
        immediate_size: 0,
    });
    let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("siams view3d uniforms"),
        size: UNIFORM_SIZE,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("siams view3d uniforms"),
        layout: &bind_group_layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: uniforms.as_entire_binding(),
        }],
    });
    let make = |label: &str,
                topology: wgpu::PrimitiveTopology,
                cull_mode: Option<wgpu::Face>,
                depth_write: bool| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: VERTEX_SIZE as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &ATTRIBUTES,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology,
                front_face: wgpu::FrontFace::Ccw,
                cull_mode,
                ..wgpu::PrimitiveState::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(depth_write),
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    PipelineSet {
        // Scene quads are one-sided in the agent's view, but the orbit camera may look at the
        // floor from below or at a wall from behind: draw both sides.
        solid: make(
            "siams view3d solid",
            wgpu::PrimitiveTopology::TriangleList,
            None,
            true,
        ),
        // Spheres: front faces only, so each is blended once.
        translucent: make(
            "siams view3d translucent",
            wgpu::PrimitiveTopology::TriangleList,
            Some(wgpu::Face::Back),
            false,
        ),
        lines: make(
            "siams view3d lines",
            wgpu::PrimitiveTopology::LineList,
            None,
            true,
        ),
        uniforms,
        bind_group,
    }
}

impl ArmView {
    /// Sets up `backend` on `canvas`; for WebGPU the canvas is touched only once an adapter
    /// and a device exist, so a failure leaves it free for WebGL2.
    async fn init(canvas: HtmlCanvasElement, backend: Backend) -> Result<ArmView, String> {
        let backends = match backend {
            Backend::WebGpu => wgpu::Backends::BROWSER_WEBGPU,
            Backend::WebGl2 => wgpu::Backends::GL,
        };
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let target = || wgpu::SurfaceTarget::Canvas(canvas.clone());
        let (surface, adapter) = match backend {
            Backend::WebGpu => {
                let adapter = instance
                    .request_adapter(&wgpu::RequestAdapterOptions::default())
                    .await
                    .map_err(|e| format!("no WebGPU adapter: {e}"))?;
                (None, adapter)
            }
            Backend::WebGl2 => {
                let surface = instance
                    .create_surface(target())
                    .map_err(|e| format!("no WebGL2 canvas context: {e}"))?;
                let adapter = instance
                    .request_adapter(&wgpu::RequestAdapterOptions {
                        compatible_surface: Some(&surface),
                        ..wgpu::RequestAdapterOptions::default()
                    })
                    .await
                    .map_err(|e| format!("no WebGL2 adapter: {e}"))?;
                (Some(surface), adapter)
            }
        };
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("siams view3d"),
                required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                    .using_resolution(adapter.limits()),
                ..wgpu::DeviceDescriptor::default()
            })
            .await
            .map_err(|e| format!("no {} device: {e}", backend.name()))?;
        let surface = match surface {
            Some(surface) => surface,
            None => instance
                .create_surface(target())
                .map_err(|e| format!("no WebGPU canvas context: {e}"))?,
        };

        let lost = Arc::new(AtomicBool::new(false));
        let last_error = Arc::new(Mutex::new(None));
        let flag = Arc::clone(&lost);
        let slot = Arc::clone(&last_error);
        device.set_device_lost_callback(move |reason, message| {
            flag.store(true, Ordering::Relaxed);
            if let Ok(mut slot) = slot.lock() {
                *slot = Some(format!("device lost ({reason:?}): {message}"));
            }
        });
        let slot = Arc::clone(&last_error);
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            if let Ok(mut slot) = slot.lock() {
                *slot = Some(error.to_string());
            }
        }));

        let max_dimension = device.limits().max_texture_dimension_2d.max(1);
        let width = canvas.width().clamp(1, max_dimension);
        let height = canvas.height().clamp(1, max_dimension);
        let caps = surface.get_capabilities(&adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| format!("the {} canvas offers no format", backend.name()))?;
        let mut config = surface
            .get_default_config(&adapter, width, height)
            .ok_or_else(|| format!("the {} canvas cannot be configured", backend.name()))?;
        config.format = format;
        if caps.alpha_modes.contains(&wgpu::CompositeAlphaMode::Opaque) {
            config.alpha_mode = wgpu::CompositeAlphaMode::Opaque;
        }
        surface.configure(&device, &config);
        let depth = depth_view(&device, width, height);
        let set = pipelines(&device, format);
        Ok(ArmView {
            canvas,
            backend,
            _instance: instance,
            surface,
            device,
            queue,
            config,
            max_dimension,
            depth,
            solid: set.solid,
            translucent: set.translucent,
            lines: set.lines,
            uniforms: set.uniforms,
            bind_group: set.bind_group,
            decode_srgb: format.is_srgb(),
            static_key: None,
            static_solid: VertexBuffer::default(),
            static_lines: VertexBuffer::default(),
            dynamic_solid: VertexBuffer::default(),
            dynamic_translucent: VertexBuffer::default(),
            dynamic_lines: VertexBuffer::default(),
            camera: OrbitCamera::arm(),
            lost,
            last_error,
            fallback_reason: None,
        })
    }

    /// The canvas's size in CSS pixels (what pointer events measure), or the drawing buffer's
    /// when the canvas is not laid out.
    fn css_size(&self) -> (f32, f32) {
        let (w, h) = (self.canvas.client_width(), self.canvas.client_height());
        if w > 0 && h > 0 {
            (w as f32, h as f32)
        } else {
            (self.config.width as f32, self.config.height as f32)
        }
    }

    fn colour(&self, channel: u8) -> f64 {
        let c = f64::from(channel) / 255.0;
        if self.decode_srgb { c.powf(2.2) } else { c }
    }

    fn uniform_bytes(&self) -> Vec<u8> {
        let (w, h) = (self.config.width as f32, self.config.height as f32);
        let matrix = self.camera.view_projection(w, h).to_cols_array();
        let flags = [f32::from(u8::from(self.decode_srgb)), 0.0, 0.0, 0.0];
        matrix
            .iter()
            .chain(&flags)
            .flat_map(|x| x.to_le_bytes())
            .collect()
    }
}

#[wasm_bindgen]
impl ArmView {
    /// Creates the view on `canvas`: WebGPU when the browser has an adapter for it, else
    /// WebGL2 (see the module docs). Rejects with both reasons when neither works.
    pub async fn create(canvas: HtmlCanvasElement) -> Result<ArmView, JsError> {
        let mut webgpu = None;
        if has_webgpu() {
            match Self::init(canvas.clone(), Backend::WebGpu).await {
                Ok(view) => return Ok(view),
                Err(reason) => webgpu = Some(reason),
            }
        }
        let fallback = webgpu
            .clone()
            .unwrap_or_else(|| "no WebGPU in this browser".to_owned());
        Self::init(canvas, Backend::WebGl2)
            .await
            .map(|mut view| {
                view.fallback_reason = Some(fallback);
                view
            })
            .map_err(|webgl| match webgpu {
                Some(webgpu) => JsError::new(&format!("{webgpu}; {webgl}")),
                None => JsError::new(&format!("no WebGPU in this browser; {webgl}")),
            })
    }

    /// `"webgpu"` or `"webgl2"`.
    pub fn backend(&self) -> String {
        self.backend.name().to_owned()
    }

    /// Why the view fell back to WebGL2 (`navigator.gpu` missing, no adapter, no device…);
    /// `undefined` on WebGPU.
    pub fn fallback_reason(&self) -> Option<String> {
        self.fallback_reason.clone()
    }

    /// The last uncaptured GPU error, if any (kept instead of thrown or logged).
    pub fn last_error(&self) -> Option<String> {
        self.last_error.lock().ok().and_then(|slot| slot.clone())
    }

    /// Whether the GPU device was lost (the view then draws nothing; make a new one).
    pub fn is_lost(&self) -> bool {
        self.lost.load(Ordering::Relaxed)
    }

    /// Renders one frame of `world`: the static scene (cached while the world stays the same),
    /// the end-effector, every cone and sphere. Skips the frame on a surface problem.
    pub fn draw(&mut self, world: &WorldView) {
        if self.is_lost() {
            return;
        }
        let env = world.session().env();
        let key = (env.world().name(), env.world().scene().quad_count());
        if self.static_key != Some(key) {
            if self.static_key.is_some_and(|(name, _)| name != key.0)
                || (self.static_key.is_none() && key.0 != "arm")
            {
                self.camera = if key.0 == "arm" {
                    OrbitCamera::arm()
                } else {
                    OrbitCamera::framing(env.world().scene())
                };
            }
            let mesh = static_mesh(env);
            self.static_solid
                .upload(&self.device, &self.queue, &mesh.solid);
            self.static_lines
                .upload(&self.device, &self.queue, &mesh.lines);
            self.static_key = Some(key);
        }
        let mesh = dynamic_mesh(env);
        self.dynamic_solid
            .upload(&self.device, &self.queue, &mesh.solid);
        self.dynamic_translucent
            .upload(&self.device, &self.queue, &mesh.translucent);
        self.dynamic_lines
            .upload(&self.device, &self.queue, &mesh.lines);

        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(frame)
            | wgpu::CurrentSurfaceTexture::Suboptimal(frame) => frame,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.device, &self.config);
                return;
            }
            _ => return,
        };
        self.queue
            .write_buffer(&self.uniforms, 0, &self.uniform_bytes());
        let [r, g, b] = env.world().scene().background();
        let clear = wgpu::Color {
            r: self.colour(r),
            g: self.colour(g),
            b: self.colour(b),
            a: 1.0,
        };
        let view = frame
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("siams view3d frame"),
            });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("siams view3d pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(clear),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                ..wgpu::RenderPassDescriptor::default()
            });
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.set_pipeline(&self.solid);
            self.static_solid.draw(&mut pass);
            self.dynamic_solid.draw(&mut pass);
            pass.set_pipeline(&self.lines);
            self.static_lines.draw(&mut pass);
            self.dynamic_lines.draw(&mut pass);
            pass.set_pipeline(&self.translucent);
            self.dynamic_translucent.draw(&mut pass);
        }
        self.queue.submit([encoder.finish()]);
        self.queue.present(frame);
    }

    /// Turns the camera about its target by `d_yaw` and `d_pitch` radians (pitch held within
    /// ±85°). Call [`ArmView::draw`] to see it.
    pub fn orbit(&mut self, d_yaw: f32, d_pitch: f32) {
        self.camera.orbit(d_yaw, d_pitch);
    }

    /// Multiplies the camera's distance by `factor` (> 1 moves away).
    pub fn zoom(&mut self, factor: f32) {
        self.camera.zoom(factor);
    }

    /// Puts the camera back where it started.
    pub fn reset_camera(&mut self) {
        self.camera = OrbitCamera::arm();
    }

    /// Sets the drawing buffer to `width × height` device pixels (held within 1 and the
    /// device's largest texture): the canvas's size attributes, the surface and the depth
    /// buffer.
    pub fn resize(&mut self, width: u32, height: u32) {
        let width = width.clamp(1, self.max_dimension);
        let height = height.clamp(1, self.max_dimension);
        if self.is_lost() || (width == self.config.width && height == self.config.height) {
            return;
        }
        self.canvas.set_width(width);
        self.canvas.set_height(height);
        self.config.width = width;
        self.config.height = height;
        self.surface.configure(&self.device, &self.config);
        self.depth = depth_view(&self.device, width, height);
    }

    /// The proposition whose detectable sphere is under `(x, y)`, CSS pixels from the canvas's
    /// top-left corner, nearest first; `undefined` when none is.
    pub fn pick(&self, world: &WorldView, x: f32, y: f32) -> Option<String> {
        let env = world.session().env();
        let (w, h) = self.css_size();
        let index = pick(env, &self.camera, x, y, w, h)?;
        let prop = env.bindings().get(index)?.prop;
        Some(env.store().prop_name(prop).to_owned())
    }

    /// The spec `proposition`'s sphere asks for when dragged to `(x, y)` (CSS pixels):
    /// around the cone's axis (θ, r_c) or, with `along`, along it (d, r_c); clamped to the
    /// ranges. `{d, r_c, theta_deg, r_d}`, or `null` for an unknown or non-cone proposition or
    /// a cursor off the drag plane. The view does not apply it.
    pub fn drag_spec(
        &self,
        world: &WorldView,
        proposition: &str,
        x: f32,
        y: f32,
        along: bool,
    ) -> JsValue {
        let env = world.session().env();
        let Some(prop) = env.store().lookup_prop(proposition) else {
            return JsValue::NULL;
        };
        let Some(index) = env.bindings().iter().position(|b| b.prop == prop) else {
            return JsValue::NULL;
        };
        let (w, h) = self.css_size();
        let mode = if along {
            DragMode::Along
        } else {
            DragMode::Around
        };
        drag_spec(env, index, &self.camera, x, y, w, h, mode)
            .and_then(|spec| serde_wasm_bindgen::to_value(&spec).ok())
            .unwrap_or(JsValue::NULL)
    }
}
