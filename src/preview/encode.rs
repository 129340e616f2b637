//! PNG encoding of an [`Image`] (8-bit RGB).

use super::Image;

/// The image as PNG bytes.
pub fn encode_png(image: &Image) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, image.width as u32, image.height as u32);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder
            .write_header()
            .expect("writing a PNG header to memory cannot fail");
        writer
            .write_image_data(&image.rgb)
            .expect("the image buffer has width * height * 3 bytes");
    }
    out
}
