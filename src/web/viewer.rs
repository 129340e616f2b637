//! The page's viewer: a [`Renderer`] on a canvas, driven by pointer input and the frame slider.
//!
//! Where WebGPU cannot draw on a canvas (headless Chromium crashes its GPU process), frames are
//! rendered offscreen, read back and put on the canvas with a 2D context ("readback" mode).

use crate::render::mesh_splats::mesh_splats;
use crate::render::{resolve, Backend, BackendChoice, Readback, Renderer};
use js_sys::{Promise, Uint8Array};
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::prelude::*;
use wasm_bindgen::{Clamped, JsCast};
use wasm_bindgen_futures::future_to_promise;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement, ImageData};

/// The colour of fitted bodies drawn over the scans: a light teal no scan colour is near.
pub const BODY_COLOR: [u8; 4] = [64, 224, 208, 255];

/// How frames reach the canvas.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Present {
    /// Through a wgpu canvas surface.
    Surface,
    /// Offscreen render, pixel readback, 2D `putImageData`.
    Readback,
}

/// The scan viewer the page drives.
#[wasm_bindgen]
pub struct Viewer {
    renderer: Rc<RefCell<Renderer>>,
    canvas: HtmlCanvasElement,
    present: Present,
    context2d: Option<CanvasRenderingContext2d>,
}

#[wasm_bindgen]
impl Viewer {
    /// Sets up the GPU for `canvas`. `backend`: `auto` (WebGPU when the browser has an adapter,
    /// WebGL2 otherwise), `webgpu` or `webgl`. `present`: `surface`, `readback`, or `auto`
    /// (readback for WebGPU in headless Chrome, the surface everywhere else).
    pub async fn create(
        canvas: HtmlCanvasElement,
        backend: &str,
        present: &str,
    ) -> Result<Viewer, JsError> {
        super::install_panic_hook();
        let choice: BackendChoice = backend.parse().map_err(|e: String| JsError::new(&e))?;
        let backend = resolve(choice).await.map_err(|e| JsError::new(&e.0))?;
        let present = match present.to_ascii_lowercase().as_str() {
            "surface" => Present::Surface,
            "readback" if backend == Backend::WebGl2 => {
                return Err(JsError::new(
                    "readback presentation is for WebGPU; WebGL2 draws on the canvas",
                ))
            }
            "readback" => Present::Readback,
            "" | "auto" if backend == Backend::WebGpu && is_headless() => Present::Readback,
            "" | "auto" => Present::Surface,
            other => {
                return Err(JsError::new(&format!(
                    "unknown presentation '{other}' (expected auto, surface or readback)"
                )))
            }
        };
        let surface_canvas = (present == Present::Surface).then(|| canvas.clone());
        let renderer = Renderer::new(backend, surface_canvas, present == Present::Surface)
            .await
            .map_err(|e| JsError::new(&e.0))?;
        let context2d = match present {
            Present::Surface => None,
            Present::Readback => Some(context_2d(&canvas)?),
        };
        Ok(Viewer {
            renderer: Rc::new(RefCell::new(renderer)),
            canvas,
            present,
            context2d,
        })
    }

    /// The graphics API in use: `webgpu` or `webgl2`.
    #[wasm_bindgen(getter)]
    pub fn backend(&self) -> String {
        self.renderer.borrow().backend().to_string()
    }

    /// The adapter's name.
    #[wasm_bindgen(getter)]
    pub fn adapter(&self) -> String {
        self.renderer.borrow().adapter_name()
    }

    /// How frames reach the canvas: `surface` or `readback`.
    #[wasm_bindgen(getter)]
    pub fn presentation(&self) -> String {
        match self.present {
            Present::Surface => "surface".into(),
            Present::Readback => "readback".into(),
        }
    }

    /// Drops every frame and body (a new sequence is coming).
    pub fn clear(&self) {
        self.renderer.borrow_mut().clear_frames();
    }

    /// Uploads frame `index`: positions in metres, +Y up (x y z per point) and RGBA bytes.
    #[wasm_bindgen(js_name = setFrame)]
    pub fn set_frame(&self, index: u32, positions: &[f32], colors: &[u8]) -> Result<(), JsError> {
        self.renderer
            .borrow_mut()
            .set_frame(index as usize, positions, colors)
            .map_err(|e| JsError::new(&format!("frame {index}: {e}")))
    }

    /// Draws the fitted body `vertices` (x y z per vertex, metres, +Y up) with triangles
    /// `faces` over frame `index`, as dense splats in [`BODY_COLOR`].
    #[wasm_bindgen(js_name = setBody)]
    pub fn set_body(&self, index: u32, vertices: &[f32], faces: &[u32]) -> Result<(), JsError> {
        let splats = mesh_splats(vertices, faces)
            .map_err(|e| JsError::new(&format!("body {index}: {e}")))?;
        let colors = BODY_COLOR.repeat(splats.len() / 3);
        self.renderer
            .borrow_mut()
            .set_body(index as usize, &splats, &colors)
            .map_err(|e| JsError::new(&format!("body {index}: {e}")))
    }

    /// Drops every fitted body.
    #[wasm_bindgen(js_name = clearBodies)]
    pub fn clear_bodies(&self) {
        self.renderer.borrow_mut().clear_bodies();
    }

    /// True when frame `index` has a fitted body.
    #[wasm_bindgen(js_name = hasBody)]
    pub fn has_body(&self, index: u32) -> bool {
        self.renderer.borrow().has_body(index as usize)
    }

    /// Shows or hides the fitted bodies.
    #[wasm_bindgen(js_name = showBodies)]
    pub fn show_bodies(&self, on: bool) {
        self.renderer.borrow_mut().show_bodies = on;
    }

    /// How many frame slots there are.
    #[wasm_bindgen(getter, js_name = frameCount)]
    pub fn frame_count(&self) -> u32 {
        self.renderer.borrow().frame_count() as u32
    }

    /// Points in frame `index` (0 while it is not loaded).
    #[wasm_bindgen(js_name = framePoints)]
    pub fn frame_points(&self, index: u32) -> u32 {
        self.renderer.borrow().frame_points(index as usize)
    }

    /// Chooses the frame to draw.
    #[wasm_bindgen(js_name = showFrame)]
    pub fn show_frame(&self, index: u32) {
        self.renderer.borrow_mut().show_frame(index as usize);
    }

    /// The frame drawn.
    #[wasm_bindgen(getter, js_name = currentFrame)]
    pub fn current_frame(&self) -> u32 {
        self.renderer.borrow().current_frame() as u32
    }

    /// The home view of the whole sequence.
    #[wasm_bindgen(js_name = resetView)]
    pub fn reset_view(&self) {
        self.renderer.borrow_mut().reset_camera();
    }

    /// Orbits by a pointer drag of `dx`, `dy` CSS pixels on a canvas `height` pixels tall.
    pub fn rotate(&self, dx: f32, dy: f32, height: f32) {
        let k = std::f32::consts::PI / height.max(1.0);
        self.renderer.borrow_mut().camera.rotate(-dx * k, dy * k);
    }

    /// Pans by a pointer drag of `dx`, `dy` CSS pixels on a canvas `height` pixels tall.
    pub fn pan(&self, dx: f32, dy: f32, height: f32) {
        let h = height.max(1.0);
        self.renderer.borrow_mut().camera.pan(dx / h, -dy / h);
    }

    /// Zooms in (`steps` > 0) or out.
    pub fn zoom(&self, steps: f32) {
        self.renderer.borrow_mut().camera.zoom(steps);
    }

    /// Sets the splat diameter in device pixels.
    #[wasm_bindgen(js_name = setPointSize)]
    pub fn set_point_size(&self, pixels: f32) {
        self.renderer.borrow_mut().point_size = pixels.clamp(1.0, 64.0);
    }

    /// Sizes the drawing buffer to `width` x `height` device pixels.
    pub fn resize(&self, width: u32, height: u32) {
        let (w, h) = (width.max(1), height.max(1));
        if (self.canvas.width(), self.canvas.height()) != (w, h) {
            self.canvas.set_width(w);
            self.canvas.set_height(h);
        }
        self.renderer.borrow_mut().resize(w, h);
    }

    /// Draws the current frame on the canvas; resolves when it is there.
    pub fn draw(&self) -> Promise {
        match self.present {
            Present::Surface => {
                let result = self.renderer.borrow_mut().render_to_canvas();
                match result {
                    Ok(()) => Promise::resolve(&JsValue::UNDEFINED),
                    Err(e) => Promise::reject(&JsError::new(&e.0).into()),
                }
            }
            Present::Readback => {
                let (w, h) = (self.canvas.width(), self.canvas.height());
                let readback = self.renderer.borrow_mut().render_offscreen(w, h);
                let context = self.context2d.clone();
                future_to_promise(async move {
                    let (w, h) = readback.size();
                    let pixels = pixels(readback).await?;
                    let image = ImageData::new_with_u8_clamped_array_and_sh(
                        Clamped(pixels.as_slice()),
                        w,
                        h,
                    )?;
                    if let Some(context) = context {
                        context.put_image_data(&image, 0.0, 0.0)?;
                    }
                    Ok(JsValue::UNDEFINED)
                })
            }
        }
    }

    /// Renders the current frame offscreen at `width` x `height` and resolves to its RGBA
    /// pixels (top row first), whatever the presentation: "save PNG" and the tests use it.
    #[wasm_bindgen(js_name = readPixels)]
    pub fn read_pixels(&self, width: u32, height: u32) -> Promise {
        let readback = self.renderer.borrow_mut().render_offscreen(width, height);
        future_to_promise(async move {
            let (w, h) = readback.size();
            let pixels = pixels(readback).await?;
            let out = js_sys::Object::new();
            js_sys::Reflect::set(&out, &"width".into(), &w.into())?;
            js_sys::Reflect::set(&out, &"height".into(), &h.into())?;
            js_sys::Reflect::set(&out, &"data".into(), &Uint8Array::from(pixels.as_slice()))?;
            Ok(out.into())
        })
    }
}

async fn pixels(readback: Readback) -> Result<Vec<u8>, JsValue> {
    readback
        .pixels()
        .await
        .map_err(|e| JsError::new(&e.0).into())
}

fn context_2d(canvas: &HtmlCanvasElement) -> Result<CanvasRenderingContext2d, JsError> {
    canvas
        .get_context("2d")
        .ok()
        .flatten()
        .and_then(|c| c.dyn_into::<CanvasRenderingContext2d>().ok())
        .ok_or_else(|| JsError::new("the canvas has no 2D context (is it already in use?)"))
}

/// True in headless Chrome, where WebGPU cannot draw on a canvas.
fn is_headless() -> bool {
    web_sys::window()
        .and_then(|w| w.navigator().user_agent().ok())
        .is_some_and(|ua| ua.contains("HeadlessChrome"))
}
