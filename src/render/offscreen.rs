//! Rendering into a texture and reading its pixels back: "save PNG", the headless WebGPU view,
//! and the tests' pixel checks.

use super::gpu::GpuError;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::{JsCast, JsValue};

/// How long a readback may take before it is given up (a lost GPU never answers).
const READBACK_GIVE_UP_MS: f64 = 30_000.0;

/// The colour format of offscreen renders: RGBA bytes as they are written to a PNG.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// A colour texture to render into, with a buffer its pixels are copied to.
pub struct OffscreenTarget {
    texture: wgpu::Texture,
    /// The colour view to render into.
    pub view: wgpu::TextureView,
    buffer: wgpu::Buffer,
    /// Width and height in pixels.
    pub size: (u32, u32),
    padded_row: u32,
}

impl OffscreenTarget {
    /// A `width` x `height` target (each side at least 1 and at most `max_side`).
    pub fn new(device: &wgpu::Device, width: u32, height: u32, max_side: u32) -> Self {
        let size = (width.clamp(1, max_side), height.clamp(1, max_side));
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen"),
            size: extent(size),
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: OFFSCREEN_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (size.0 * 4).div_ceil(align) * align;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("offscreen.readback"),
            size: u64::from(padded_row) * u64::from(size.1),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        OffscreenTarget {
            view: texture.create_view(&Default::default()),
            texture,
            buffer,
            size,
            padded_row,
        }
    }

    /// Records the copy of the rendered texture into the readback buffer.
    pub fn copy_out(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            self.texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.size.1),
                },
            },
            extent(self.size),
        );
    }

    /// Waits for the copy (after its submission) and returns the pixels, top row first,
    /// `width * height * 4` RGBA bytes without row padding.
    pub async fn read(self, device: &wgpu::Device) -> Result<Vec<u8>, GpuError> {
        let slice = self.buffer.slice(..);
        let outcome: Rc<RefCell<Option<Result<(), String>>>> = Rc::default();
        let sink = outcome.clone();
        slice.map_async(wgpu::MapMode::Read, move |result| {
            *sink.borrow_mut() = Some(result.map_err(|e| e.to_string()));
        });
        // WebGL2 maps on the first poll (see the fence set-up in `gpu`); WebGPU maps by itself
        // once the browser's promise settles: poll, and yield a task, until it is done.
        let start = js_sys::Date::now();
        loop {
            device
                .poll(wgpu::PollType::Poll)
                .map_err(|e| GpuError(format!("the GPU failed: {e}")))?;
            if let Some(result) = outcome.borrow_mut().take() {
                result.map_err(|e| GpuError(format!("cannot read the pixels back: {e}")))?;
                break;
            }
            if js_sys::Date::now() - start > READBACK_GIVE_UP_MS {
                return Err(GpuError("the GPU did not finish the readback".into()));
            }
            next_task().await;
        }
        let (w, h) = self.size;
        let row = (w * 4) as usize;
        let mut pixels = Vec::with_capacity(row * h as usize);
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| GpuError(format!("cannot read the pixels back: {e}")))?;
            for y in 0..h as usize {
                let start = y * self.padded_row as usize;
                pixels.extend_from_slice(&data[start..start + row]);
            }
        }
        self.buffer.unmap();
        Ok(pixels)
    }
}

/// Resolves in a later task of the event loop (a zero-delay `setTimeout`, in a page or a worker).
async fn next_task() {
    let promise = js_sys::Promise::new(&mut |resolve, _| {
        let set_timeout = js_sys::Reflect::get(&js_sys::global(), &"setTimeout".into())
            .ok()
            .and_then(|f| f.dyn_into::<js_sys::Function>().ok());
        match set_timeout {
            Some(f) => {
                if f.call2(&JsValue::NULL, &resolve, &JsValue::from(0))
                    .is_err()
                {
                    let _ = resolve.call0(&JsValue::NULL);
                }
            }
            None => {
                let _ = resolve.call0(&JsValue::NULL);
            }
        }
    });
    // The promise never rejects.
    let _ = wasm_bindgen_futures::JsFuture::from(promise).await;
}

fn extent((width, height): (u32, u32)) -> wgpu::Extent3d {
    wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    }
}
