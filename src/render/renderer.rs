//! The scan viewer's renderer: a sequence of point-cloud frames on the GPU, optionally a fitted
//! body per frame drawn over them, the one shown, and the camera; draws to the canvas surface or offscreen for a pixel readback.

use super::camera::OrbitCamera;
use super::gpu::{Backend, Gpu, GpuError};
use super::offscreen::{OffscreenTarget, OFFSCREEN_FORMAT};
use super::points::{depth_view, PointBuffers, PointPipeline, TargetInfo};
use glam::Vec3;
use web_sys::HtmlCanvasElement;

/// The clear colour: a dark neutral grey-blue (as bytes: 23, 26, 31).
pub const BACKGROUND: wgpu::Color = wgpu::Color {
    r: 23.0 / 255.0,
    g: 26.0 / 255.0,
    b: 31.0 / 255.0,
    a: 1.0,
};

/// Splat diameter in pixels unless set otherwise.
pub const DEFAULT_POINT_SIZE: f32 = 3.0;

/// Frames on the GPU, the camera, and the targets they are drawn into.
pub struct Renderer {
    gpu: Gpu,
    points: PointPipeline,
    frames: Vec<Option<PointBuffers>>,
    bodies: Vec<Option<PointBuffers>>,
    /// Whether the frames' bodies are drawn.
    pub show_bodies: bool,
    current: usize,
    /// The camera; `reset_camera` brings it home.
    pub camera: OrbitCamera,
    /// Splat diameter in pixels.
    pub point_size: f32,
    surface_depth: Option<((u32, u32), wgpu::TextureView)>,
}

/// A submitted offscreen render whose pixels are on their way back.
pub struct Readback {
    target: OffscreenTarget,
    device: wgpu::Device,
}

impl Readback {
    /// Width and height of the image.
    pub fn size(&self) -> (u32, u32) {
        self.target.size
    }

    /// The RGBA pixels, top row first.
    pub async fn pixels(self) -> Result<Vec<u8>, GpuError> {
        self.target.read(&self.device).await
    }
}

impl Renderer {
    /// A renderer on `backend` (settled by [`super::gpu::resolve`]); see [`Gpu::new`] for
    /// `canvas` and `present`.
    pub async fn new(
        backend: Backend,
        canvas: Option<HtmlCanvasElement>,
        present: bool,
    ) -> Result<Renderer, GpuError> {
        let gpu = Gpu::new(backend, canvas, present).await?;
        let points = PointPipeline::new(&gpu.device);
        Ok(Renderer {
            gpu,
            points,
            frames: Vec::new(),
            bodies: Vec::new(),
            show_bodies: true,
            current: 0,
            camera: OrbitCamera::default(),
            point_size: DEFAULT_POINT_SIZE,
            surface_depth: None,
        })
    }

    /// The graphics API in use.
    pub fn backend(&self) -> Backend {
        self.gpu.backend
    }

    /// The adapter's name, e.g. "SwiftShader Device" or the GPU's.
    pub fn adapter_name(&self) -> String {
        let info = &self.gpu.adapter_info;
        match (
            info.name.is_empty(),
            info.driver.is_empty(),
            self.gpu.backend,
        ) {
            (false, _, _) => info.name.clone(),
            (true, false, _) => info.driver.clone(),
            // The browser's WebGPU does not name its adapter to wgpu.
            (true, true, Backend::WebGpu) => "browser adapter".into(),
            (true, true, Backend::WebGl2) => "WebGL2 context".into(),
        }
    }

    /// True when frames go to a canvas surface (otherwise only offscreen renders are possible).
    pub fn has_surface(&self) -> bool {
        self.gpu.surface.is_some()
    }

    /// Drops every frame and body.
    pub fn clear_frames(&mut self) {
        self.frames.clear();
        self.bodies.clear();
        self.current = 0;
    }

    /// Drops every body (a new fit is coming).
    pub fn clear_bodies(&mut self) {
        self.bodies.clear();
    }

    /// Uploads the body drawn over frame `index`: splat positions (metres, +Y up, x y z per
    /// point) and RGBA bytes per point, replacing what was there.
    pub fn set_body(
        &mut self,
        index: usize,
        positions: &[f32],
        colors: &[u8],
    ) -> Result<(), String> {
        upload(&self.gpu.device, &mut self.bodies, index, positions, colors)
    }

    /// True when frame `index` has a body.
    pub fn has_body(&self, index: usize) -> bool {
        self.bodies.get(index).is_some_and(Option::is_some)
    }

    /// Uploads frame `index` (positions in metres, +Y up, x y z per point; RGBA bytes per
    /// point), replacing what was there.
    pub fn set_frame(
        &mut self,
        index: usize,
        positions: &[f32],
        colors: &[u8],
    ) -> Result<(), String> {
        upload(&self.gpu.device, &mut self.frames, index, positions, colors)
    }

    /// How many frame slots there are (some may still be loading).
    pub fn frame_count(&self) -> usize {
        self.frames.len()
    }

    /// Points in frame `index` (0 while it is not loaded).
    pub fn frame_points(&self, index: usize) -> u32 {
        self.frames
            .get(index)
            .and_then(Option::as_ref)
            .map_or(0, PointBuffers::len)
    }

    /// Chooses the frame to draw (clamped to the frames there are).
    pub fn show_frame(&mut self, index: usize) {
        self.current = index.min(self.frames.len().saturating_sub(1));
    }

    /// The frame drawn.
    pub fn current_frame(&self) -> usize {
        self.current
    }

    /// The union of every loaded frame's bounds, so the view stays put while frames change.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.frames
            .iter()
            .flatten()
            .filter_map(PointBuffers::bounds)
            .reduce(|(a0, a1), (b0, b1)| (a0.min(b0), a1.max(b1)))
    }

    /// Brings the camera to the home view of the whole sequence.
    pub fn reset_camera(&mut self) {
        self.camera = match self.bounds() {
            Some((min, max)) => OrbitCamera::framing(min, max),
            None => OrbitCamera::default(),
        };
    }

    /// Resizes the canvas surface, in device pixels.
    pub fn resize(&mut self, width: u32, height: u32) {
        self.gpu.resize(width, height);
    }

    /// Draws the current frame to the canvas surface.
    pub fn render_to_canvas(&mut self) -> Result<(), GpuError> {
        let Some(surface) = &self.gpu.surface else {
            return Err(GpuError("this renderer has no canvas surface".into()));
        };
        let frame = match surface.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.gpu.reconfigure();
                return Ok(());
            }
            // Skip this frame; the next request draws again.
            _ => return Ok(()),
        };
        let target = TargetInfo {
            format: surface.config.format,
            size: (surface.config.width, surface.config.height),
        };
        let view = frame.texture.create_view(&Default::default());
        let depth = self.surface_depth_view(target.size);
        let mut encoder = self.gpu.device.create_command_encoder(&Default::default());
        self.record(&mut encoder, &view, &depth, target);
        self.gpu.queue.submit([encoder.finish()]);
        self.gpu.queue.present(frame);
        Ok(())
    }

    /// Renders the current frame into a `width` x `height` texture and starts reading it back.
    pub fn render_offscreen(&mut self, width: u32, height: u32) -> Readback {
        let device = self.gpu.device.clone();
        let target = OffscreenTarget::new(&device, width, height, self.gpu.max_texture_side());
        let info = TargetInfo {
            format: OFFSCREEN_FORMAT,
            size: target.size,
        };
        let depth = depth_view(&device, target.size);
        let mut encoder = device.create_command_encoder(&Default::default());
        self.record(&mut encoder, &target.view, &depth, info);
        target.copy_out(&mut encoder);
        self.gpu.queue.submit([encoder.finish()]);
        Readback { target, device }
    }

    fn record(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        target: TargetInfo,
    ) {
        let aspect = target.size.0 as f32 / target.size.1.max(1) as f32;
        let scan = self.frames.get(self.current).and_then(Option::as_ref);
        let body = self
            .bodies
            .get(self.current)
            .and_then(Option::as_ref)
            .filter(|_| self.show_bodies);
        let clouds: Vec<&PointBuffers> = scan.into_iter().chain(body).collect();
        self.points.draw(
            &self.gpu.device,
            &self.gpu.queue,
            encoder,
            color,
            depth,
            target,
            BACKGROUND,
            &clouds,
            self.camera.view_proj(aspect),
            self.point_size,
        );
    }

    fn surface_depth_view(&mut self, size: (u32, u32)) -> wgpu::TextureView {
        match &self.surface_depth {
            Some((s, view)) if *s == size => view.clone(),
            _ => {
                let view = depth_view(&self.gpu.device, size);
                self.surface_depth = Some((size, view.clone()));
                view
            }
        }
    }
}

/// Uploads a point cloud (x y z per point, RGBA bytes per point) into slot `index` of `slots`,
/// adding empty slots up to it as needed.
fn upload(
    device: &wgpu::Device,
    slots: &mut Vec<Option<PointBuffers>>,
    index: usize,
    positions: &[f32],
    colors: &[u8],
) -> Result<(), String> {
    let buffers = PointBuffers::new(device, positions, colors)?;
    if slots.len() <= index {
        slots.resize_with(index + 1, || None);
    }
    slots[index] = Some(buffers);
    Ok(())
}
