//! Each FMU's icon (FMI 2.0 `model.png`, FMI 3.0 `terminalsAndIcons/icon.png`): the model's
//! characteristic drawn as a curve, so that a tool's diagram tells the laws apart at a
//! glance. Drawn here pixel by pixel and written by the `png` crate: the bytes follow from
//! the code alone, so the packaging stays reproducible.

/// Side of the square icon in pixels (FMI 3.0 recommends at least 100).
pub const SIZE: usize = 128;

/// What an icon shows.
enum Glyph {
    /// y = f(x) on x, y in [-1, 1].
    Curve(fn(f64) -> f64),
    /// A sphere: the rotor.
    Sphere,
}

fn glyph(identifier: &str) -> Option<Glyph> {
    Some(match identifier {
        "SphericalMotor" => Glyph::Sphere,
        "SMC" => Glyph::Curve(|x| if x >= 0.0 { 0.8 } else { -0.8 }),
        "SaturationSMC" => Glyph::Curve(|x| (x / 0.35).clamp(-1.0, 1.0) * 0.8),
        "PDParallelSMC" => Glyph::Curve(|x| 0.45 * x + if x >= 0.0 { 0.35 } else { -0.35 }),
        "FuzzySMC" => Glyph::Curve(|x| ((x * 3.0).round() / 3.0).clamp(-1.0, 1.0) * 0.8),
        "SuperTwistingSMC" => Glyph::Curve(|x| x.abs().sqrt().copysign(x) * 0.8),
        "Actuator" => Glyph::Curve(|x| {
            let t = (x + 1.0) * 2.5; // a step at x = -1 through a lag
            0.8 - 1.6 * (-t).exp()
        }),
        "Sensor" => Glyph::Curve(|x| (x * 4.0).round() / 4.0 * 0.8),
        _ => return None,
    })
}

/// Pixel coordinates of a point in [-1, 1]^2 (y up).
fn pixel(x: f64, y: f64) -> (f64, f64) {
    let half = (SIZE as f64 - 1.0) / 2.0;
    (half + x * half * 0.82, half - y * half * 0.82)
}

struct Canvas {
    rgb: Vec<u8>,
}

impl Canvas {
    fn new() -> Canvas {
        let mut c = Canvas {
            rgb: vec![255; SIZE * SIZE * 3],
        };
        for i in 0..SIZE {
            for j in [0, 1, SIZE - 2, SIZE - 1] {
                c.put(i, j, [90, 90, 110]);
                c.put(j, i, [90, 90, 110]);
            }
        }
        c
    }

    fn put(&mut self, col: usize, row: usize, color: [u8; 3]) {
        if col < SIZE && row < SIZE {
            let k = 3 * (row * SIZE + col);
            self.rgb[k..k + 3].copy_from_slice(&color);
        }
    }

    /// A round dot of radius `r` pixels at pixel (px, py).
    fn dot(&mut self, px: f64, py: f64, r: f64, color: [u8; 3]) {
        let (lo_c, hi_c) = ((px - r).floor() as i64, (px + r).ceil() as i64);
        let (lo_r, hi_r) = ((py - r).floor() as i64, (py + r).ceil() as i64);
        for row in lo_r.max(0)..=hi_r {
            for col in lo_c.max(0)..=hi_c {
                let (dx, dy) = (col as f64 - px, row as f64 - py);
                if dx * dx + dy * dy <= r * r {
                    self.put(col as usize, row as usize, color);
                }
            }
        }
    }

    /// The polyline through `points` ([-1, 1]^2), drawn as dots close enough to touch.
    fn line(&mut self, points: &[(f64, f64)], r: f64, color: [u8; 3]) {
        for w in points.windows(2) {
            let (a, b) = (pixel(w[0].0, w[0].1), pixel(w[1].0, w[1].1));
            let n = ((b.0 - a.0).hypot(b.1 - a.1) / 0.5).ceil().max(1.0) as usize;
            for k in 0..=n {
                let s = k as f64 / n as f64;
                self.dot(a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1), r, color);
            }
        }
    }
}

const AXES: [u8; 3] = [185, 185, 195];
const INK: [u8; 3] = [20, 70, 160];

fn draw(g: &Glyph) -> Canvas {
    let mut c = Canvas::new();
    match g {
        Glyph::Curve(f) => {
            c.line(&[(-1.0, 0.0), (1.0, 0.0)], 0.8, AXES);
            c.line(&[(0.0, -1.0), (0.0, 1.0)], 0.8, AXES);
            let points: Vec<(f64, f64)> = (0..=400)
                .map(|k| {
                    let x = -1.0 + 2.0 * k as f64 / 400.0;
                    (x, f(x))
                })
                .collect();
            c.line(&points, 2.6, INK);
        }
        Glyph::Sphere => {
            let circle = |rx: f64, ry: f64| -> Vec<(f64, f64)> {
                (0..=360)
                    .map(|k| {
                        let a = (k as f64).to_radians();
                        (rx * a.cos(), ry * a.sin())
                    })
                    .collect()
            };
            c.line(&circle(0.95, 0.95), 2.6, INK);
            c.line(&circle(0.95, 0.3), 1.4, INK);
            c.line(&circle(0.3, 0.95), 1.4, INK);
            c.line(&[(0.0, 0.0), (0.55, 0.75)], 2.0, [200, 60, 40]);
        }
    }
    c
}

/// The icon of model `identifier` as PNG bytes.
pub fn png(identifier: &str) -> Result<Vec<u8>, String> {
    let g = glyph(identifier)
        .ok_or_else(|| format!("{identifier} has no icon glyph (src/bin/package/icon.rs)"))?;
    let c = draw(&g);
    let mut out = Vec::new();
    {
        let mut enc = ::png::Encoder::new(&mut out, SIZE as u32, SIZE as u32);
        enc.set_color(::png::ColorType::Rgb);
        enc.set_depth(::png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| e.to_string())?;
        w.write_image_data(&c.rgb).map_err(|e| e.to_string())?;
    }
    Ok(out)
}
