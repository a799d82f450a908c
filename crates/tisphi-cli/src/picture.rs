//! A PNG picture of the particles in the x-y plane coloured by a scalar field (viridis colour
//! map, linear from 0 or logarithmic over three decades below the maximum), walls in grey, the
//! colour bar along the bottom. In 3D the slab `|z - z_mid| < dx` is drawn.

use std::path::Path;
use tisphi::particles::{Kind, Particles};

/// Viridis colour map sampled at nine points, interpolated linearly.
const VIRIDIS: [[f64; 3]; 9] = [
    [68.0, 1.0, 84.0],
    [71.0, 44.0, 122.0],
    [59.0, 81.0, 139.0],
    [44.0, 113.0, 142.0],
    [33.0, 144.0, 141.0],
    [39.0, 173.0, 129.0],
    [92.0, 200.0, 99.0],
    [170.0, 220.0, 50.0],
    [253.0, 231.0, 37.0],
];

/// Colour of `t` in [0, 1].
pub fn colour(t: f64) -> [u8; 3] {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let f = t * (VIRIDIS.len() - 1) as f64;
    let k = (f.floor() as usize).min(VIRIDIS.len() - 2);
    let u = f - k as f64;
    let mut c = [0u8; 3];
    for a in 0..3 {
        c[a] = (VIRIDIS[k][a] * (1.0 - u) + VIRIDIS[k + 1][a] * u).round() as u8;
    }
    c
}

/// How values map to colours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// `[0, max]` linearly.
    Linear,
    /// `[max / 1000, max]` logarithmically (strains spanning decades).
    Log,
}

/// Renders `value(i)` of the particles into a PNG of `width` pixels; returns the colour scale
/// maximum used (`max_value`, or the 99th percentile of the soil values if `None`, so that a
/// few splashed particles do not wash out the picture).
pub fn write_png<const D: usize>(
    path: &Path,
    p: &Particles<D>,
    spacing: f64,
    width: u32,
    value: impl Fn(usize) -> f64,
    max_value: Option<f64>,
    colour_scale: Scale,
) -> std::io::Result<f64> {
    let s = &p.state;
    let z_mid = if D == 3 {
        let (lo, hi) =
            s.x.iter()
                .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x[2]), b.max(x[2])));
        0.5 * (lo + hi)
    } else {
        0.0
    };
    let visible = |i: usize| D < 3 || (s.x[i][2] - z_mid).abs() < spacing;
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for x in &s.x {
        for a in 0..2 {
            lo[a] = lo[a].min(x[a]);
            hi[a] = hi[a].max(x[a]);
        }
    }
    let pad = spacing;
    let scale = (width as f64 - 1.0) / (hi[0] - lo[0] + 2.0 * pad);
    let height = ((hi[1] - lo[1] + 2.0 * pad) * scale).ceil() as u32 + 1;
    let bar = 16u32;
    let total_h = height + bar + 4;
    let mut img = vec![255u8; (width * total_h * 3) as usize];
    let vmax = max_value.unwrap_or_else(|| {
        let mut v: Vec<f64> = (0..p.len())
            .filter(|&i| p.kind[i].is_material())
            .map(&value)
            .filter(|v| v.is_finite())
            .collect();
        v.sort_by(f64::total_cmp);
        v.get((v.len() * 99) / 100).copied().unwrap_or(0.0)
    });
    let vmax = if vmax > 0.0 { vmax } else { 1.0 };
    let radius = (0.5 * spacing * scale).max(0.7);
    let clip = [0, 0, i64::from(width), i64::from(height)];
    for i in 0..p.len() {
        if !visible(i) {
            continue;
        }
        let c = match p.kind[i] {
            Kind::Wall => [150, 150, 150],
            Kind::Rigid => [200, 60, 60],
            _ => colour(match colour_scale {
                Scale::Linear => value(i) / vmax,
                Scale::Log => 1.0 + (value(i) / vmax).max(1e-300).log10() / 3.0,
            }),
        };
        let cx = ((s.x[i][0] - lo[0] + pad) * scale).round() as i64;
        let cy = ((hi[1] + pad - s.x[i][1]) * scale).round() as i64;
        fill_disc(&mut img, width, clip, (cx, cy), radius, c);
    }
    // Colour bar along the bottom: 0 at the left, vmax at the right.
    for px in 0..width {
        let c = colour(px as f64 / (width - 1) as f64);
        for py in height + 4..total_h {
            let k = ((py * width + px) * 3) as usize;
            img[k..k + 3].copy_from_slice(&c);
        }
    }
    let picture = crate::render::Picture {
        rgb: img,
        width,
        height: total_h,
    };
    crate::render::write_png(path, &picture).map_err(std::io::Error::other)?;
    Ok(vmax)
}

/// Paints the disc of `radius` pixels about `centre` in `colour` into the RGB rows of `width`
/// pixels, inside `clip` = [x0, y0, x1, y1) only.
pub fn fill_disc(
    rgb: &mut [u8],
    width: u32,
    clip: [i64; 4],
    centre: (i64, i64),
    radius: f64,
    colour: [u8; 3],
) {
    let r = radius.ceil() as i64;
    for dy in -r..=r {
        for dx in -r..=r {
            let (fx, fy) = (dx as f64, dy as f64);
            let (px, py) = (centre.0 + dx, centre.1 + dy);
            if fx * fx + fy * fy <= radius * radius + 0.25
                && px >= clip[0]
                && py >= clip[1]
                && px < clip[2]
                && py < clip[3]
            {
                let k = ((py as u32 * width + px as u32) * 3) as usize;
                rgb[k..k + 3].copy_from_slice(&colour);
            }
        }
    }
}

/// Renders a particle table written by [`tisphi::output::csv::write_particles`] (e.g.
/// `final.csv`) coloured by the column `field`, discs of the particle `spacing` (estimated from
/// the table if not given); returns the colour maximum used.
pub fn picture_from_csv(
    csv: &Path,
    png: &Path,
    field: &str,
    scale: Scale,
    max_value: Option<f64>,
    spacing: Option<f64>,
) -> Result<f64, String> {
    let text = std::fs::read_to_string(csv).map_err(|e| format!("{}: {e}", csv.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or("empty file")?.split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| format!("{}: no column `{name}`", csv.display()))
    };
    let (ck, cx, cy, cz, cf) = (col("kind")?, col("x")?, col("y")?, col("z")?, col(field)?);
    let mut rows: Vec<(Kind, [f64; 3], f64)> = Vec::new();
    for (n, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let num = |c: usize| -> Result<f64, String> {
            f.get(c)
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| format!("{}: bad number on line {}", csv.display(), n + 2))
        };
        let kind = match f.get(ck).copied() {
            Some("soil") => Kind::Soil,
            Some("water") => Kind::Water,
            Some("wall") => Kind::Wall,
            Some("rigid") => Kind::Rigid,
            other => return Err(format!("{}: unknown kind {other:?}", csv.display())),
        };
        rows.push((kind, [num(cx)?, num(cy)?, num(cz)?], num(cf)?));
    }
    let spacing = spacing.unwrap_or_else(|| {
        let xyz: Vec<f64> = rows.iter().flat_map(|r| r.1).collect();
        crate::render::estimate_spacing(&xyz)
    });
    let three_d = rows.iter().any(|r| r.1[2] != 0.0);
    let write = |render: &dyn Fn() -> std::io::Result<f64>| render().map_err(|e| e.to_string());
    if three_d {
        let p = particles_of::<3>(&rows);
        write(&|| write_png(png, &p, spacing, 1200, |i| rows[i].2, max_value, scale))
    } else {
        let p = particles_of::<2>(&rows);
        write(&|| write_png(png, &p, spacing, 1200, |i| rows[i].2, max_value, scale))
    }
}

fn particles_of<const D: usize>(rows: &[(Kind, [f64; 3], f64)]) -> Particles<D> {
    let mut p = Particles::<D>::default();
    for (kind, x, _) in rows {
        p.kind.push(*kind);
        p.state
            .x
            .push(tisphi::math::Vector::<D>::from_fn(|a, _| x[a]));
    }
    p
}
