//! A small RGB canvas for pictures of lattice fields, encoded as PNG.

use std::path::Path;

use super::atomic::write_bytes;
use crate::error::Error;

/// An RGB image, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<u8>,
}

impl Canvas {
    pub fn new(width: usize, height: usize, background: [u8; 3]) -> Canvas {
        Canvas { width, height, rgb: background.repeat(width * height) }
    }

    pub fn put(&mut self, x: usize, y: usize, c: [u8; 3]) {
        if x < self.width && y < self.height {
            let k = 3 * (y * self.width + x);
            self.rgb[k..k + 3].copy_from_slice(&c);
        }
    }

    /// Draws grid cells as `scale`-pixel squares at (`left`, `top`), coloured by `colour(site)`.
    pub fn blit(
        &mut self,
        left: usize,
        top: usize,
        scale: usize,
        nx: usize,
        ny: usize,
        colour: impl Fn(usize) -> Option<[u8; 3]>,
    ) {
        for j in 0..ny {
            for i in 0..nx {
                let Some(c) = colour(j * nx + i) else {
                    continue;
                };
                let y0 = top + (ny - 1 - j) * scale;
                for dy in 0..scale {
                    for dx in 0..scale {
                        self.put(left + i * scale + dx, y0 + dy, c);
                    }
                }
            }
        }
    }

    /// Draws a closed polyline given in pixel coordinates.
    pub fn polyline(&mut self, points: &[(f64, f64)], c: [u8; 3]) {
        for k in 0..points.len() {
            let (a, b) = (points[k], points[(k + 1) % points.len()]);
            let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
            for s in 0..=steps {
                let t = s as f64 / steps as f64;
                let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                if x >= 0.0 && y >= 0.0 {
                    self.put(x as usize, y as usize, c);
                }
            }
        }
    }

    /// The canvas encoded as PNG (8-bit RGB).
    pub fn encode_png(&self) -> Vec<u8> {
        let mut bytes = Vec::new();
        let mut enc = png::Encoder::new(&mut bytes, self.width as u32, self.height as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        // Writing into memory fails only if rgb does not hold width × height pixels, which every
        // constructor guarantees.
        let mut writer = enc.write_header().expect("PNG header of a valid canvas");
        writer.write_image_data(&self.rgb).expect("PNG data of a valid canvas");
        writer.finish().expect("PNG end of a valid canvas");
        bytes
    }

    /// Encodes the canvas as PNG at `path`, atomically.
    pub fn save_png(&self, path: &Path) -> Result<(), Error> {
        write_bytes(path, &self.encode_png())
    }
}

/// g1 red over g2 blue, from their levels `a` and `b` in [0, 1]: purple where both are high.
pub fn composite(a: f64, b: f64) -> [u8; 3] {
    [
        (255.0 * a.clamp(0.0, 1.0)) as u8,
        (60.0 * a.min(b).clamp(0.0, 1.0)) as u8,
        (255.0 * b.clamp(0.0, 1.0)) as u8,
    ]
}

/// Linear blend from black through `tint` to white as `t` goes 0 → 0.75 → 1.
pub fn tint_ramp(tint: [u8; 3], t: f64) -> [u8; 3] {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let (a, w) = if t < 0.75 { (t / 0.75, 0.0) } else { (1.0, (t - 0.75) / 0.25) };
    tint.map(|c| (f64::from(c) * a * (1.0 - w) + 255.0 * w) as u8)
}
