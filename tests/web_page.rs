//! The web bindings and the renderer in a page (`wasm-pack test --headless --chrome
//! --mode no-install`; `webdriver.json` gives Chrome a WebGPU adapter). The renders are real:
//! WebGPU offscreen (headless Chrome cannot show WebGPU on a canvas) and WebGL2 on a canvas.
#![cfg(all(target_arch = "wasm32", target_os = "unknown"))]

mod web_common;

use bodyfuse::render::{resolve, Backend, BackendChoice, Renderer};
use bodyfuse::web::Viewer;
use wasm_bindgen::JsCast;
use wasm_bindgen_futures::JsFuture;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
fn ascii_parse_and_convert() {
    web_common::ascii_parse_and_convert();
}

#[wasm_bindgen_test]
fn binary_parse_and_convert() {
    web_common::binary_parse_and_convert();
}

#[wasm_bindgen_test]
fn sequence_convention() {
    web_common::sequence_convention();
}

#[wasm_bindgen_test]
fn crouch_on_a_floor() {
    web_common::crouch_on_a_floor();
}

#[wasm_bindgen_test]
fn natural_frame_order() {
    web_common::natural_frame_order();
}

#[wasm_bindgen_test]
fn malformed_files_are_named_errors() {
    web_common::malformed_files_are_named_errors();
}

const SIZE: u32 = 96;
const BACKGROUND: [u8; 3] = [23, 26, 31];
const RED: [u8; 4] = [255, 0, 0, 255];
const GREEN: [u8; 4] = [0, 255, 0, 255];
const BLUE: [u8; 4] = [0, 0, 255, 255];

/// Two 21 x 21 grids of points facing the camera (+Z), 0.4 m square around (0, 1, 0): a near
/// one at z = +0.05 (green, its top rows blue) listed first, a far red one at z = -0.05 listed
/// last, so only the depth test keeps the near one in front.
fn layered_grid() -> (Vec<f32>, Vec<u8>) {
    let (mut positions, mut colors) = (Vec::new(), Vec::new());
    for (z, far) in [(0.05f32, false), (-0.05, true)] {
        for i in 0..21 {
            for j in 0..21 {
                let (x, y) = (-0.2 + 0.02 * i as f32, 0.8 + 0.02 * j as f32);
                positions.extend([x, y, z]);
                colors.extend(match (far, y > 1.1) {
                    (true, _) => RED,
                    (false, true) => BLUE,
                    (false, false) => GREEN,
                });
            }
        }
    }
    (positions, colors)
}

fn pixel(pixels: &[u8], x: u32, y: u32) -> [u8; 3] {
    let o = ((y * SIZE + x) * 4) as usize;
    [pixels[o], pixels[o + 1], pixels[o + 2]]
}

/// The channel that dominates a pixel: 0 red, 1 green, 2 blue; None for grey-ish ones.
fn dominant(p: [u8; 3]) -> Option<usize> {
    let max = *p.iter().max().unwrap();
    let i = p.iter().position(|&c| c == max).unwrap();
    let others_low = p.iter().enumerate().all(|(j, &c)| j == i || c < 20);
    (max > 150 && others_low).then_some(i)
}

async fn check_render(backend: Backend) {
    let mut renderer = Renderer::new(backend, None, false)
        .await
        .unwrap_or_else(|e| panic!("no {backend} renderer: {e}"));
    assert_eq!(renderer.backend(), backend);
    let (positions, colors) = layered_grid();
    renderer.set_frame(0, &positions, &colors).unwrap();
    renderer.set_frame(1, &[0.0, 1.0, 0.05], &GREEN).unwrap();
    assert_eq!(renderer.frame_count(), 2);
    assert_eq!(renderer.frame_points(0), 882);
    assert!(renderer.set_frame(2, &[0.0, 1.0], &GREEN).is_err());
    assert!(renderer.set_frame(2, &[0.0, 1.0, 0.0], &[1, 2]).is_err());
    renderer.reset_camera();
    renderer.point_size = 6.0;

    let readback = renderer.render_offscreen(SIZE, SIZE);
    assert_eq!(readback.size(), (SIZE, SIZE));
    let pixels = readback.pixels().await.expect("pixels read back");
    assert_eq!(pixels.len(), (SIZE * SIZE * 4) as usize);
    assert_eq!(pixel(&pixels, 0, 0), BACKGROUND, "corner is background");
    let mut count = [0usize; 3];
    for y in 0..SIZE {
        for x in 0..SIZE {
            if let Some(c) = dominant(pixel(&pixels, x, y)) {
                count[c] += 1;
            }
        }
    }
    // The grid covers a good part of the view, and the near (green and blue) layer hides the
    // far red one although it was drawn first: the depth test works.
    assert!(
        count[1] + count[2] > 1000,
        "{backend}: too few splat pixels: {count:?}"
    );
    assert!(
        count[1] + count[2] > 10 * count[0],
        "{backend}: far layer shows: {count:?}"
    );
    // Rows come top first: blue on top, green below; colours reach the image unchanged
    // (up to the splat's shading).
    let c = SIZE / 2;
    let centre = pixel(&pixels, c, c + 10);
    assert_eq!(dominant(centre), Some(1), "{backend}: centre {centre:?}");
    assert!(centre[1] >= 175, "{backend}: centre {centre:?}");
    let top = pixel(&pixels, c, c - 20);
    assert_eq!(dominant(top), Some(2), "{backend}: upper part {top:?}");

    // One point is a disc of about the splat's diameter, not a single pixel.
    renderer.show_frame(1);
    renderer.point_size = 9.0;
    let pixels = renderer
        .render_offscreen(SIZE, SIZE)
        .pixels()
        .await
        .unwrap();
    let lit = (0..SIZE * SIZE)
        .filter(|i| pixel(&pixels, i % SIZE, i / SIZE) != BACKGROUND)
        .count();
    assert!(
        (30..=120).contains(&lit),
        "{backend}: one splat lit {lit} pixels"
    );
}

#[wasm_bindgen_test]
async fn webgpu_adapter_is_available() {
    let backend = resolve(BackendChoice::WebGpu).await.unwrap_or_else(|e| {
        panic!("{e}: start Chrome with --enable-unsafe-webgpu (see webdriver.json)")
    });
    assert_eq!(backend, Backend::WebGpu);
}

#[wasm_bindgen_test]
async fn webgpu_offscreen_render_reads_back_splats() {
    check_render(Backend::WebGpu).await;
}

#[wasm_bindgen_test]
async fn webgl2_offscreen_render_reads_back_splats() {
    check_render(Backend::WebGl2).await;
}

#[wasm_bindgen_test]
async fn viewer_draws_on_a_webgl2_canvas_and_reads_pixels() {
    let document = web_sys::window().unwrap().document().unwrap();
    let canvas: web_sys::HtmlCanvasElement = document
        .create_element("canvas")
        .unwrap()
        .dyn_into()
        .unwrap();
    document.body().unwrap().append_child(&canvas).unwrap();
    let viewer = Viewer::create(canvas, "webgl", "auto")
        .await
        .unwrap_or_else(|e| panic!("no viewer: {}", web_common::message(e)));
    assert_eq!(viewer.backend(), "webgl2");
    assert_eq!(viewer.presentation(), "surface");
    viewer.resize(SIZE, SIZE);
    let (positions, colors) = layered_grid();
    viewer.set_frame(0, &positions, &colors).unwrap();
    viewer.reset_view();
    viewer.set_point_size(6.0);
    JsFuture::from(viewer.draw())
        .await
        .expect("draws on the canvas");
    let out = JsFuture::from(viewer.read_pixels(SIZE, SIZE))
        .await
        .unwrap();
    let data: js_sys::Uint8Array = js_sys::Reflect::get(&out, &"data".into())
        .unwrap()
        .dyn_into()
        .unwrap();
    let pixels = data.to_vec();
    assert_eq!(pixels.len(), (SIZE * SIZE * 4) as usize);
    let centre = pixel(&pixels, SIZE / 2, SIZE / 2 + 10);
    assert_eq!(dominant(centre), Some(1), "centre {centre:?}");
    assert!(Viewer::create(
        document
            .create_element("canvas")
            .unwrap()
            .dyn_into()
            .unwrap(),
        "vulkan",
        "auto"
    )
    .await
    .is_err());
}

#[wasm_bindgen_test]
fn mesh_splats_cover_each_triangle() {
    use bodyfuse::render::mesh_splats::mesh_splats;
    // One triangle: its 3 vertices, then its centroid and the 3 centroid-corner midpoints.
    let vertices = [0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 3.0, 0.0];
    let splats = mesh_splats(&vertices, &[0, 1, 2]).unwrap();
    assert_eq!(splats.len(), 7 * 3);
    assert_eq!(&splats[..9], &vertices);
    assert_eq!(&splats[9..12], &[1.0, 1.0, 0.0]);
    assert_eq!(&splats[12..15], &[0.5, 0.5, 0.0]);
    assert_eq!(&splats[15..18], &[2.0, 0.5, 0.0]);
    assert_eq!(&splats[18..21], &[0.5, 2.0, 0.0]);
    let bad = mesh_splats(&vertices, &[0, 1, 3]).unwrap_err();
    assert!(bad.contains("vertex index 3"), "{bad}");
    assert!(mesh_splats(&vertices[..8], &[]).is_err());
    assert!(mesh_splats(&vertices, &[0, 1]).is_err());
}
