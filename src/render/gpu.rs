//! The one place wgpu is set up: backend choice (WebGPU or WebGL2, detected or forced), adapter,
//! device and queue, and the canvas surface when there is one.

use std::fmt;
use std::str::FromStr;
use web_sys::HtmlCanvasElement;

/// Which browser graphics API to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BackendChoice {
    /// WebGPU when the browser offers an adapter, WebGL2 otherwise.
    Auto,
    /// WebGPU only; an error when the browser has none.
    WebGpu,
    /// WebGL2 only (needs a canvas, even to render offscreen).
    WebGl,
}

impl FromStr for BackendChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "" | "auto" => Ok(BackendChoice::Auto),
            "webgpu" => Ok(BackendChoice::WebGpu),
            "webgl" | "webgl2" | "gl" => Ok(BackendChoice::WebGl),
            _ => Err(format!(
                "unknown backend '{s}' (expected auto, webgpu or webgl)"
            )),
        }
    }
}

/// The graphics API a renderer ended up on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// The browser's WebGPU.
    WebGpu,
    /// WebGL2 through wgpu's GL backend.
    WebGl2,
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Backend::WebGpu => "webgpu",
            Backend::WebGl2 => "webgl2",
        })
    }
}

/// What went wrong setting up the GPU, in words for the page.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GpuError(pub String);

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for GpuError {}

/// A configured canvas surface.
pub struct CanvasSurface {
    /// The surface drawn to.
    pub surface: wgpu::Surface<'static>,
    /// Its current configuration (format and size).
    pub config: wgpu::SurfaceConfiguration,
}

/// An adapter, device and queue, with the canvas surface when one was asked for.
pub struct Gpu {
    /// The API in use.
    pub backend: Backend,
    /// The adapter's name and driver, for the page.
    pub adapter_info: wgpu::AdapterInfo,
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The canvas surface, when rendering to a canvas.
    pub surface: Option<CanvasSurface>,
    // Kept alive for the device's sake: the instance, and the unconfigured surface whose
    // WebGL2 context the device uses when rendering offscreen only.
    _instance: wgpu::Instance,
    _context_surface: Option<wgpu::Surface<'static>>,
}

impl Gpu {
    /// Sets up the GPU on `backend` (see [`resolve`]). `canvas` is the surface target when
    /// `present` is true; WebGL2 always needs a canvas (its context comes from one), so without
    /// `canvas` a detached one is made. WebGPU needs no canvas when `present` is false
    /// (offscreen rendering only).
    pub async fn new(
        backend: Backend,
        canvas: Option<HtmlCanvasElement>,
        present: bool,
    ) -> Result<Gpu, GpuError> {
        let webgpu = backend == Backend::WebGpu;
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = match backend {
            Backend::WebGpu => wgpu::Backends::BROWSER_WEBGPU,
            Backend::WebGl2 => wgpu::Backends::GL,
        };
        // WebGL2 reads buffers back synchronously (in command order), and the browser updates a
        // fence only when it gets round to it (seconds, in headless Chrome): count submissions
        // as done, so a readback maps on the next poll.
        desc.backend_options.gl.fence_behavior = wgpu::GlFenceBehavior::AutoFinish;
        let instance = wgpu::Instance::new(desc);
        let canvas = match canvas {
            Some(c) => Some(c),
            None if !webgpu => Some(detached_canvas()?),
            None => None,
        };
        let size = canvas.as_ref().map(|c| (c.width(), c.height()));
        let surface = match canvas {
            Some(canvas) if present || !webgpu => Some(
                instance
                    .create_surface(wgpu::SurfaceTarget::Canvas(canvas))
                    .map_err(|e| GpuError(format!("cannot draw on the canvas: {e}")))?,
            ),
            _ => None,
        };
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: surface.as_ref(),
                apply_limit_buckets: false,
            })
            .await
            .map_err(|e| GpuError(format!("no graphics adapter: {e}")))?;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("bodyfuse"),
                required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                    .using_resolution(adapter.limits()),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError(format!("no graphics device: {e}")))?;
        let (surface, context_surface) = match (surface, present) {
            (Some(surface), true) => {
                let (w, h) = canvas_size(&size.unwrap_or((1, 1)));
                let config = surface_config(&surface, &adapter, w, h)?;
                surface.configure(&device, &config);
                (Some(CanvasSurface { surface, config }), None)
            }
            (hint, _) => (None, hint),
        };
        Ok(Gpu {
            backend,
            adapter_info: adapter.get_info(),
            device,
            queue,
            surface,
            _instance: instance,
            _context_surface: context_surface,
        })
    }

    /// Resizes the canvas surface (in device pixels); does nothing without one.
    pub fn resize(&mut self, width: u32, height: u32) {
        if let Some(s) = &mut self.surface {
            let (w, h) = canvas_size(&(width, height));
            if (s.config.width, s.config.height) != (w, h) {
                s.config.width = w;
                s.config.height = h;
                s.surface.configure(&self.device, &s.config);
            }
        }
    }

    /// Reconfigures the surface after it was lost or outdated.
    pub fn reconfigure(&self) {
        if let Some(s) = &self.surface {
            s.surface.configure(&self.device, &s.config);
        }
    }

    /// The largest texture side the device accepts.
    pub fn max_texture_side(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }
}

/// Settles the backend: `Auto` takes WebGPU only when the browser actually hands out an
/// adapter (a `navigator.gpu` without adapters is common), WebGL2 otherwise.
pub async fn resolve(choice: BackendChoice) -> Result<Backend, GpuError> {
    let webgpu = match choice {
        BackendChoice::WebGl => return Ok(Backend::WebGl2),
        _ => wgpu::util::is_browser_webgpu_supported().await,
    };
    match (choice, webgpu) {
        (_, true) => Ok(Backend::WebGpu),
        (BackendChoice::WebGpu, false) => Err(GpuError(
            "WebGPU was asked for but this browser offers no WebGPU adapter".into(),
        )),
        _ => Ok(Backend::WebGl2),
    }
}

/// A canvas not in the document, for WebGL2 work that never shows on screen.
fn detached_canvas() -> Result<HtmlCanvasElement, GpuError> {
    use wasm_bindgen::JsCast;
    web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.create_element("canvas").ok())
        .and_then(|e| e.dyn_into::<HtmlCanvasElement>().ok())
        .ok_or_else(|| GpuError("WebGL2 needs a document to make a canvas in".into()))
}

/// A surface size wgpu accepts (at least one pixel each way).
fn canvas_size(&(w, h): &(u32, u32)) -> (u32, u32) {
    (w.max(1), h.max(1))
}

/// A configuration with a non-sRGB format when the surface has one, so colour bytes from the
/// scan reach the screen unchanged (the same as in offscreen renders).
fn surface_config(
    surface: &wgpu::Surface<'static>,
    adapter: &wgpu::Adapter,
    width: u32,
    height: u32,
) -> Result<wgpu::SurfaceConfiguration, GpuError> {
    let caps = surface.get_capabilities(adapter);
    let format = caps
        .formats
        .iter()
        .copied()
        .find(|f| !f.is_srgb())
        .or_else(|| caps.formats.first().copied())
        .ok_or_else(|| GpuError("the canvas offers no colour format".into()))?;
    let mut config = surface
        .get_default_config(adapter, width, height)
        .ok_or_else(|| GpuError("the canvas cannot be configured".into()))?;
    config.format = format;
    config.alpha_mode = caps
        .alpha_modes
        .first()
        .copied()
        .unwrap_or(wgpu::CompositeAlphaMode::Auto);
    Ok(config)
}
