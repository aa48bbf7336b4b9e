//! `protocell render`: pictures of one cell over time from run.mcap: g1 red over g2 blue (or one
//! chosen field), the membrane coloured by pressure, as PNG frames or an animated GIF. The fields
//! are known by the names the Grid messages give them, not from the physics.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use base64::Engine;
use serde_json::Value;

use crate::error::Error;
use crate::output::atomic::write_atomic;
use crate::output::image::{composite, tint_ramp, Canvas};
use crate::output::layout::RunDir;

/// One decoded snapshot of a cell.
#[derive(Debug, Clone)]
struct Frame {
    time_ns: u64,
    origin: (f64, f64),
    dx: f64,
    nx: usize,
    ny: usize,
    /// The fields' names, in the order of their values at each site.
    names: Vec<String>,
    /// The values of every field at each site, row-major.
    fields: Vec<Vec<f32>>,
    contour: Vec<(f64, f64, [f32; 4])>,
}

fn bad(path: &Path, why: impl std::fmt::Display) -> Error {
    Error::Path { path: path.to_owned(), reason: format!("not a readable run.mcap: {why}") }
}

/// Reads the snapshots of `cell` from `mcap`, in time order.
fn read_frames(mcap: &Path, cell: u64) -> Result<Vec<Frame>, Error> {
    let bytes = std::fs::read(mcap)
        .map_err(|e| Error::Path { path: mcap.to_owned(), reason: e.to_string() })?;
    // A cell's own messages are in its frame; the bytes are searched before any JSON is parsed.
    let own = format!("\"frame_id\":\"cell{cell}\"");
    let finder = memchr::memmem::Finder::new(own.as_bytes());
    let mine = |data: &[u8]| finder.find(data).is_some();
    let mut grids: BTreeMap<u64, Frame> = BTreeMap::new();
    let mut contours: BTreeMap<u64, Vec<(f64, f64, [f32; 4])>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).map_err(|e| bad(mcap, e))? {
        let m = m.map_err(|e| bad(mcap, e))?;
        let topic = m.channel.topic.as_str();
        if !matches!(topic, "/fields" | "/membrane") || !mine(&m.data) {
            continue;
        }
        let v: Value = serde_json::from_slice(&m.data).map_err(|e| bad(mcap, e))?;
        if topic == "/fields" {
            grids.insert(
                m.log_time,
                decode_grid(&v, m.log_time).ok_or_else(|| bad(mcap, "malformed foxglove.Grid"))?,
            );
        } else {
            let line = &v["entities"][0]["lines"][0];
            let pts = line["points"].as_array().into_iter().flatten();
            let cols = line["colors"].as_array().into_iter().flatten();
            let f = |v: &Value| v.as_f64().unwrap_or(0.0);
            let c = pts
                .zip(cols)
                .map(|(p, c)| {
                    (
                        f(&p["x"]),
                        f(&p["y"]),
                        [f(&c["r"]) as f32, f(&c["g"]) as f32, f(&c["b"]) as f32, 1.0],
                    )
                })
                .collect();
            contours.insert(m.log_time, c);
        }
    }
    Ok(grids
        .into_values()
        .map(|mut g| {
            g.contour = contours.remove(&g.time_ns).unwrap_or_default();
            g
        })
        .collect())
}

fn decode_grid(v: &Value, time_ns: u64) -> Option<Frame> {
    let nx = v["column_count"].as_u64()? as usize;
    let stride = v["cell_stride"].as_u64()? as usize;
    let names: Vec<String> = v["fields"]
        .as_array()?
        .iter()
        .map(|f| f["name"].as_str().map(str::to_owned))
        .collect::<Option<_>>()?;
    let data = base64::engine::general_purpose::STANDARD.decode(v["data"].as_str()?).ok()?;
    if stride != 4 * names.len() || nx == 0 || data.len() % (nx * stride) != 0 {
        return None;
    }
    let fields = data
        .chunks_exact(stride)
        .map(|c| c.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect())
        .collect();
    let p = &v["pose"]["position"];
    Some(Frame {
        time_ns,
        origin: (p["x"].as_f64()?, p["y"].as_f64()?),
        dx: v["cell_size"]["x"].as_f64()?,
        nx,
        ny: data.len() / (nx * stride),
        names,
        fields,
        contour: Vec::new(),
    })
}

/// What a picture shows: one field in a yellow ramp, or one field in red over another in blue.
#[derive(Debug, Clone, Copy)]
enum Shown {
    One(usize),
    RedOverBlue(usize, usize),
}

/// Draws all frames on canvases of one size and one colour scale.
fn draw(frames: &[Frame], shown: Shown) -> Vec<Canvas> {
    let (mut x0, mut y0, mut x1, mut y1) =
        (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut peak = vec![0f32; frames[0].names.len()];
    for f in frames {
        x0 = x0.min(f.origin.0);
        y0 = y0.min(f.origin.1);
        x1 = x1.max(f.origin.0 + f.nx as f64 * f.dx);
        y1 = y1.max(f.origin.1 + f.ny as f64 * f.dx);
        for c in &f.fields {
            for (p, &v) in peak.iter_mut().zip(c) {
                *p = p.max(v);
            }
        }
    }
    let px_per_um = (320.0 / (x1 - x0).max(y1 - y0)).max(4.0);
    let (w, h) = (((x1 - x0) * px_per_um).ceil() as usize, ((y1 - y0) * px_per_um).ceil() as usize);
    let to_px = |x: f64, y: f64| ((x - x0) * px_per_um, (y1 - y) * px_per_um);
    frames
        .iter()
        .map(|f| {
            let mut canvas = Canvas::new(w, h, [20, 20, 24]);
            for (k, c) in f.fields.iter().enumerate() {
                let (i, j) = (k % f.nx, k / f.nx);
                let scaled = |k: usize| f64::from(c[k] / peak[k].max(1e-30));
                let rgb = match shown {
                    Shown::One(k) => tint_ramp([240, 200, 60], scaled(k)),
                    Shown::RedOverBlue(a, b) => composite(scaled(a), scaled(b)),
                };
                let (ax, ay) =
                    to_px(f.origin.0 + i as f64 * f.dx, f.origin.1 + (j + 1) as f64 * f.dx);
                let side = (f.dx * px_per_um).ceil() as usize;
                for dy in 0..side {
                    for dx in 0..side {
                        canvas.put(ax as usize + dx, ay as usize + dy, rgb);
                    }
                }
            }
            // Only interior sites hold chemistry; the membrane outline separates them from the
            // bath.
            for pair in 0..f.contour.len() {
                let (a, b) = (f.contour[pair], f.contour[(pair + 1) % f.contour.len()]);
                let colour = a.2.map(|v| (255.0 * v.clamp(0.0, 1.0)) as u8);
                canvas.polyline(
                    &[to_px(a.0, a.1), to_px(b.0, b.1)],
                    [colour[0], colour[1], colour[2]],
                );
            }
            canvas
        })
        .collect()
}

/// Renders `cell` of the run in `dir`: the field named `field` alone, or by default g1 in red over
/// g2 in blue. `out` ending in `.gif` gives an animated GIF; otherwise `out` is a directory of PNG
/// frames. Returns the number of frames.
pub fn render(dir: &Path, cell: u64, out: &Path, field: Option<&str>) -> Result<usize, Error> {
    let (frames, pictures) = pictures(dir, cell, field)?;
    if out.extension().is_some_and(|e| e == "gif") {
        write_atomic(out, |w| encode_gif(w, &pictures, out))?;
    } else {
        std::fs::create_dir_all(out)
            .map_err(|e| Error::Path { path: out.to_owned(), reason: e.to_string() })?;
        for (f, p) in frames.iter().zip(&pictures) {
            let name: PathBuf =
                out.join(format!("cell{cell:06}_t{:08.1}.png", f.time_ns as f64 / 1e9));
            p.save_png(&name)?;
        }
    }
    Ok(pictures.len())
}

/// `cell`'s life as an animated GIF in memory (g1 red over g2 blue), for pages that embed it.
pub fn movie(dir: &Path, cell: u64) -> Result<Vec<u8>, Error> {
    let (_, pictures) = pictures(dir, cell, None)?;
    let mut bytes = Vec::new();
    encode_gif(&mut bytes, &pictures, &dir.join(RunDir::MCAP))?;
    Ok(bytes)
}

/// The snapshots of `cell` and their pictures.
fn pictures(
    dir: &Path,
    cell: u64,
    field: Option<&str>,
) -> Result<(Vec<Frame>, Vec<Canvas>), Error> {
    let mcap = RunDir::open(dir)?.file(RunDir::MCAP);
    let frames = read_frames(&mcap, cell)?;
    if frames.is_empty() {
        return Err(Error::Path { path: mcap, reason: format!("no snapshots of cell {cell}") });
    }
    let names = &frames[0].names;
    let index = |name: &str| {
        names.iter().position(|n| n == name).ok_or_else(|| Error::Usage {
            flag: "--species".into(),
            reason: format!(
                "{name:?} is not a recorded field; run.mcap records {}",
                names.join(", ")
            ),
        })
    };
    let shown = match field {
        Some(name) => Shown::One(index(name)?),
        None => Shown::RedOverBlue(index("g1")?, index("g2")?),
    };
    let pictures = draw(&frames, shown);
    Ok((frames, pictures))
}

/// Encodes `pictures` as an endless animated GIF into `w`; errors name `path`.
fn encode_gif(w: impl std::io::Write, pictures: &[Canvas], path: &Path) -> Result<(), Error> {
    let fail = |e: gif::EncodingError| Error::Write {
        path: path.to_owned(),
        source: std::io::Error::other(e),
    };
    let (width, height) = (pictures[0].width as u16, pictures[0].height as u16);
    let mut enc = gif::Encoder::new(w, width, height, &[]).map_err(fail)?;
    enc.set_repeat(gif::Repeat::Infinite).map_err(fail)?;
    for p in pictures {
        let mut frame = gif::Frame::from_rgb_speed(width, height, &p.rgb, 10);
        frame.delay = 12;
        enc.write_frame(&frame).map_err(fail)?;
    }
    Ok(())
}
