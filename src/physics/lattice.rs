//! The square lattice of one protocell and the classification of its sites (docs/model.md §3, Fig.
//! 4).
//!
//! A site is interior when its centre lies inside the membrane contour. The faces between interior
//! and exterior sites are the paper's membrane elements. The outermost ring of the lattice is
//! always exterior, so that every interior site has four neighbours.

use serde::{Deserialize, Serialize};

use crate::physics::contour::Contour;
use crate::physics::simd::multiversion;

/// Geometry of a lattice: `nx` × `ny` sites of spacing `dx`, site (i, j) centred at
/// (x0 + (i + ½) dx, y0 + (j + ½) dx). Sites are stored row by row (index j·nx + i).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Lattice {
    pub nx: usize,
    pub ny: usize,
    pub dx: f64,
    pub x0: f64,
    pub y0: f64,
}

impl Lattice {
    /// The smallest lattice aligned to multiples of `dx` that holds the contour with `margin` to
    /// spare on each side (at least one exterior ring).
    pub fn around(contour: &Contour, dx: f64, margin: f64) -> Lattice {
        let (xmin, ymin, xmax, ymax) = contour.bounds();
        let margin = margin.max(dx);
        let lo = |v: f64| ((v - margin) / dx).floor();
        let hi = |v: f64| ((v + margin) / dx).ceil();
        let (i0, j0) = (lo(xmin), lo(ymin));
        Lattice {
            nx: (hi(xmax) - i0) as usize,
            ny: (hi(ymax) - j0) as usize,
            dx,
            x0: i0 * dx,
            y0: j0 * dx,
        }
    }

    pub fn sites(&self) -> usize {
        self.nx * self.ny
    }

    /// Centre of site `idx`.
    pub fn centre(&self, idx: usize) -> (f64, f64) {
        let (i, j) = (idx % self.nx, idx / self.nx);
        (self.x0 + (i as f64 + 0.5) * self.dx, self.y0 + (j as f64 + 0.5) * self.dx)
    }

    /// The site containing a point, if it lies on the lattice.
    pub fn site_at(&self, x: f64, y: f64) -> Option<usize> {
        let i = ((x - self.x0) / self.dx).floor();
        let j = ((y - self.y0) / self.dx).floor();
        let inside = i >= 0.0 && j >= 0.0 && (i as usize) < self.nx && (j as usize) < self.ny;
        inside.then(|| j as usize * self.nx + i as usize)
    }

    /// Global integer coordinates of site `idx` on the infinite lattice of spacing dx anchored at
    /// 0.
    pub fn global(&self, idx: usize) -> (i64, i64) {
        let (i0, j0) = ((self.x0 / self.dx).round() as i64, (self.y0 / self.dx).round() as i64);
        (i0 + (idx % self.nx) as i64, j0 + (idx / self.nx) as i64)
    }

    /// The site at global coordinates (gi, gj), if it lies on this lattice.
    pub fn local(&self, (gi, gj): (i64, i64)) -> Option<usize> {
        let (i0, j0) = ((self.x0 / self.dx).round() as i64, (self.y0 / self.dx).round() as i64);
        let (i, j) = (gi - i0, gj - j0);
        (i >= 0 && j >= 0 && (i as usize) < self.nx && (j as usize) < self.ny)
            .then(|| j as usize * self.nx + i as usize)
    }
}

/// Per-site coefficients derived from the contour: the kernel reads these instead of branching.
/// All are 0.0 or positive, one value per site.
#[derive(Debug, Clone, PartialEq)]
pub struct Masks {
    /// 1.0 at interior sites.
    pub inside: Vec<f64>,
    /// 1.0 where the face to the east neighbour joins two interior sites (diffusion face).
    pub east: Vec<f64>,
    /// 1.0 where the face to the north neighbour joins two interior sites.
    pub north: Vec<f64>,
    /// At interior sites, the summed weight of their membrane faces (faces to exterior neighbours).
    /// A face's weight is the length of contour it stands for, in units of dx: a contour element
    /// with outward normal n crosses |n_x| + |n_y| lattice faces per unit length, so each face
    /// weighs 1/(|n_x| + |n_y|). The staircase thereby carries the flux of the true contour length
    /// instead of 4/π times it.
    pub membrane: Vec<f64>,
    /// The interior sites, in site order.
    pub sites: Vec<u32>,
    /// The sites of the rows from the first with an interior site to the last (empty without
    /// interior sites): every site outside it is exterior, with all weights zero.
    pub span: std::ops::Range<usize>,
}

impl Masks {
    /// Classifies every site of `lattice` against `contour`.
    pub fn classify(lattice: &Lattice, contour: &Contour) -> Masks {
        classify(lattice, contour)
    }

    /// The contour length that the membrane faces carry, µm (≈ the true length).
    pub fn membrane_length(&self, dx: f64) -> f64 {
        self.membrane.iter().sum::<f64>() * dx
    }
}

multiversion! {
    /// [`Masks::classify`], compiled for the widest vectors the CPU has (the nearest-segment
    /// search is most of it).
    fn classify / classify_portable, classify_avx2, classify_avx512(lattice: &Lattice, contour: &Contour) -> Masks {
        classify_sites(lattice, contour)
    }
}

#[inline(always)]
fn classify_sites(lattice: &Lattice, contour: &Contour) -> Masks {
    let n = lattice.sites();
    let nx = lattice.nx;
    let inside = scanline_inside(lattice, contour);
    let segments = contour.segment_table();
    let joint = |i: usize, j: usize| f64::from(u8::from(inside[i] > 0.0 && inside[j] > 0.0));
    let mut east = vec![0.0; n];
    for (j, row) in east.chunks_exact_mut(nx).enumerate() {
        for (i, e) in row[..nx - 1].iter_mut().enumerate() {
            *e = joint(j * nx + i, j * nx + i + 1);
        }
    }
    let mut north = vec![0.0; n];
    for (i, v) in north[..n - nx].iter_mut().enumerate() {
        *v = joint(i, i + nx);
    }
    // Plain loops rather than iterator chains, so that the search is compiled into this function
    // (and for its vector width).
    let mut membrane = vec![0.0; n];
    let h = 0.5 * lattice.dx;
    for (i, m) in membrane.iter_mut().enumerate() {
        if inside[i] == 0.0 {
            continue;
        }
        let mut sum = -0.0;
        for (j, ox, oy) in [(i + 1, h, 0.0), (i - 1, -h, 0.0), (i + nx, 0.0, h), (i - nx, 0.0, -h)]
        {
            if inside[j] == 0.0 {
                let (x, y) = lattice.centre(i);
                let (mx, my) = segments.nearest_normal(x + ox, y + oy);
                sum += 1.0 / (mx.abs() + my.abs());
            }
        }
        *m = sum;
    }
    let sites: Vec<u32> =
        (0..inside.len()).filter(|&i| inside[i] > 0.0).map(|i| i as u32).collect();
    let span = match (sites.first(), sites.last()) {
        (Some(&first), Some(&last)) => {
            let (first, last) = (first as usize, last as usize);
            first - first % nx..last - last % nx + nx
        }
        _ => 0..0,
    };
    Masks { inside, east, north, membrane, span, sites }
}

/// Interior mask by scanlines: for each row, the crossings of the contour with the row's centre
/// line, and the even-odd rule from them (the result of `Contour::contains` at every site centre,
/// in O(points + crossings log crossings + sites)). The outer ring is always exterior.
fn scanline_inside(lattice: &Lattice, contour: &Contour) -> Vec<f64> {
    let (nx, ny) = (lattice.nx, lattice.ny);
    let mut inside = vec![0.0; nx * ny];
    if ny < 3 {
        return inside;
    }
    // Each segment's crossings with the centre lines of rows 1..ny-1, as (row, x); a segment spans
    // few rows, so only those near its y range are tested.
    let row_y = |j: usize| lattice.y0 + (j as f64 + 0.5) * lattice.dx;
    let row_near = |y: f64| (y - lattice.y0) / lattice.dx - 0.5;
    let mut crossings = Vec::new();
    for ((x0, y0), (x1, y1)) in contour.segments() {
        let first = row_near(y0.min(y1)).floor().max(1.0) as usize;
        let last = (row_near(y0.max(y1)).ceil().max(0.0) as usize).min(ny - 2);
        for j in first..=last {
            let y = row_y(j);
            if (y0 > y) != (y1 > y) {
                crossings.push((j, x0 + (y - y0) * (x1 - x0) / (y1 - y0)));
            }
        }
    }
    crossings.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    for row in crossings.chunk_by(|a, b| a.0 == b.0) {
        let j = row[0].0;
        for pair in row.chunks_exact(2) {
            let (enter, leave) = (pair[0].1, pair[1].1);
            let first = ((enter - lattice.x0) / lattice.dx - 0.5).floor().max(1.0) as usize;
            for i in first..nx - 1 {
                let x = lattice.x0 + (i as f64 + 0.5) * lattice.dx;
                if x >= leave {
                    break;
                }
                if x > enter {
                    inside[j * nx + i] = 1.0;
                }
            }
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scanline classification is the even-odd rule at every site centre off the outer ring, on
    /// a star (many crossings per row), a disc and a rectangle with vertices on row centre lines.
    #[test]
    fn scanlines_agree_with_the_point_in_contour_test() {
        let star: Vec<(f64, f64)> = (0..120)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 120.0;
                let r = 3.0 + 1.2 * (5.0 * a).sin();
                (r * a.cos() + 0.1, r * a.sin() - 0.2)
            })
            .collect();
        let shapes = [
            Contour::polygon(&star),
            Contour::circle(0.3, -0.1, 2.6, 0.25),
            Contour::polygon(&[(-2.0, -1.75), (2.0, -1.75), (2.0, 1.25), (-2.0, 1.25)]),
        ];
        for contour in &shapes {
            let lattice = Lattice::around(contour, 0.5, 1.0);
            let inside = scanline_inside(&lattice, contour);
            let (nx, ny) = (lattice.nx, lattice.ny);
            for idx in 0..lattice.sites() {
                let (i, j) = (idx % nx, idx / nx);
                let (x, y) = lattice.centre(idx);
                let expected = i > 0 && j > 0 && i + 1 < nx && j + 1 < ny && contour.contains(x, y);
                assert_eq!(inside[idx] > 0.0, expected, "site ({i}, {j}) at ({x}, {y})");
            }
            assert!(inside.iter().any(|&v| v > 0.0));
            // The sites list is the interior, in order.
            let masks = Masks::classify(&lattice, contour);
            let interior: Vec<u32> =
                (0..lattice.sites()).filter(|&i| inside[i] > 0.0).map(|i| i as u32).collect();
            assert_eq!(masks.sites, interior);
        }
    }

    /// Each wide version of the classification this CPU runs gives the portable masks bit for bit.
    #[test]
    fn every_vector_width_the_cpu_runs_classifies_as_the_portable_code() {
        let star: Vec<(f64, f64)> = (0..90)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 90.0;
                let r = 3.0 + 0.8 * (4.0 * a).sin();
                (r * a.cos(), r * a.sin())
            })
            .collect();
        let contour = Contour::polygon(&star);
        let lattice = Lattice::around(&contour, 0.3, 1.0);
        let portable = classify_portable(&lattice, &contour);
        assert_eq!(classify(&lattice, &contour), portable);
        #[cfg(target_arch = "x86_64")]
        {
            let (avx2, avx512) = crate::physics::simd::wide_support();
            if avx2 {
                // SAFETY: the CPU supports AVX2 and FMA (wide_support).
                assert_eq!(unsafe { classify_avx2(&lattice, &contour) }, portable, "AVX2");
            }
            if avx512 {
                // SAFETY: the CPU supports AVX-512F and FMA (wide_support).
                assert_eq!(unsafe { classify_avx512(&lattice, &contour) }, portable, "AVX-512");
            }
        }
    }
}
