//! The outline conic of a projected ellipsoid and the pixel rows and columns it spans.
//!
//! Pixel `(col, row)` has its centre at `(col, row)` and is inside when `p^T C p > 0`. Span
//! endpoints come from the row's (or column's) quadratic and are then checked against that
//! same per-pixel test, so a span holds exactly the pixels the per-pixel reference calls inside.

use glam::{DMat3, DVec3};

/// `F(u, v) = a u^2 + 2 b u v + c v^2 + 2 d u + 2 e v + f`, inside where `F > 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conic {
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    e: f64,
    f: f64,
}

/// The inside pixels of one image row: columns `first_col..=last_col` (not clipped to the image).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowSpan {
    /// Image row.
    pub row: i32,
    /// First inside column (its left neighbour is outside).
    pub first_col: i32,
    /// Last inside column (its right neighbour is outside).
    pub last_col: i32,
}

/// The inside pixels of one image column: rows `first_row..=last_row` (not clipped to the image).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ColumnSpan {
    /// Image column.
    pub col: i32,
    /// First inside row.
    pub first_row: i32,
    /// Last inside row.
    pub last_row: i32,
}

/// How far a root-derived endpoint may be corrected by the per-pixel check (rounding only).
const MAX_FIX_STEPS: i32 = 3;

impl Conic {
    /// From a symmetric 3x3 matrix.
    pub fn from_matrix(m: DMat3) -> Self {
        Self {
            a: m.x_axis.x,
            b: 0.5 * (m.y_axis.x + m.x_axis.y),
            c: m.y_axis.y,
            d: 0.5 * (m.z_axis.x + m.x_axis.z),
            e: 0.5 * (m.z_axis.y + m.y_axis.z),
            f: m.z_axis.z,
        }
    }

    /// The symmetric matrix.
    pub fn matrix(&self) -> DMat3 {
        DMat3::from_cols(
            DVec3::new(self.a, self.b, self.d),
            DVec3::new(self.b, self.c, self.e),
            DVec3::new(self.d, self.e, self.f),
        )
    }

    /// `p^T C p` at `(u, v)`.
    pub fn value(&self, u: f64, v: f64) -> f64 {
        self.a * u * u + 2.0 * self.b * u * v + self.c * v * v + 2.0 * self.d * u + 2.0 * self.e * v + self.f
    }

    /// The per-pixel reference test (the thesis's solve for every pixel).
    pub fn is_inside(&self, col: i32, row: i32) -> bool {
        self.value(f64::from(col), f64::from(row)) > 0.0
    }

    /// A bounded, non-empty ellipse (what the outline of an ellipsoid in front of the camera is).
    pub fn is_ellipse(&self) -> bool {
        self.a < 0.0 && self.a * self.c - self.b * self.b > 0.0
    }

    /// The centre of the ellipse, pixels.
    pub fn centre(&self) -> Option<(f64, f64)> {
        let det = self.a * self.c - self.b * self.b;
        if det == 0.0 {
            return None;
        }
        let u = (self.b * self.e - self.c * self.d) / det;
        let v = (self.b * self.d - self.a * self.e) / det;
        Some((u, v))
    }

    /// Real `v` range where some `u` is inside (the ellipse's top and bottom).
    pub fn row_extent(&self) -> Option<(f64, f64)> {
        // disc_u(v)/4 = (b^2 - a c) v^2 + 2 (b d - a e) v + (d^2 - a f)
        extent(self.b * self.b - self.a * self.c, self.b * self.d - self.a * self.e, self.d * self.d - self.a * self.f)
    }

    /// Real `u` range where some `v` is inside.
    pub fn column_extent(&self) -> Option<(f64, f64)> {
        extent(self.b * self.b - self.a * self.c, self.b * self.e - self.c * self.d, self.e * self.e - self.c * self.f)
    }

    /// The real roots `u1 <= u2` of `F(u, v) = 0` on row `v`.
    pub fn row_roots(&self, v: f64) -> Option<(f64, f64)> {
        roots(self.a, 2.0 * (self.b * v + self.d), self.c * v * v + 2.0 * self.e * v + self.f)
    }

    /// The real roots `v1 <= v2` of `F(u, v) = 0` on column `u`.
    pub fn column_roots(&self, u: f64) -> Option<(f64, f64)> {
        roots(self.c, 2.0 * (self.b * u + self.e), self.a * u * u + 2.0 * self.d * u + self.f)
    }

    /// The inside columns of row `row`, exactly as the per-pixel test, or `None` if empty.
    pub fn row_span(&self, row: i32) -> Option<RowSpan> {
        let (u1, u2) = self.row_roots(f64::from(row))?;
        let inside = |col: i32| self.is_inside(col, row);
        let (first_col, last_col) = exact_interval(u1, u2, inside)?;
        Some(RowSpan { row, first_col, last_col })
    }

    /// As [`Self::row_span`] (the same result), but without per-pixel checks when they cannot
    /// change it: the roots are trusted unless one lies within 1e-6 px of a pixel centre or the
    /// row nearly touches the ellipse (an ill-conditioned root). Root errors are around 1e-13 px
    /// and the per-pixel test's rounding moves its sign change by less than 1e-10 px, so far
    /// from integers both give the same pixels.
    pub fn row_span_fast(&self, row: i32) -> Option<RowSpan> {
        let v = f64::from(row);
        let (qa, qb, qc) = (self.a, 2.0 * (self.b * v + self.d), self.c * v * v + 2.0 * self.e * v + self.f);
        let disc = qb * qb - 4.0 * qa * qc;
        if qa == 0.0 || disc <= 0.0 {
            return None;
        }
        if disc <= 1e-9 * (qb * qb + (4.0 * qa * qc).abs()) {
            return self.row_span(row);
        }
        let q = -0.5 * (qb + qb.signum() * disc.sqrt());
        let (t1, t2) = (q / qa, qc / q);
        let (u1, u2) = if t1 < t2 { (t1, t2) } else { (t2, t1) };
        if !(u1.abs() < 1e9 && u2.abs() < 1e9) {
            return self.row_span(row);
        }
        // Truncation instead of floor/round (library calls without SSE4.1 on x86-64).
        let frac = |u: f64| (u - (u as i64) as f64).abs();
        let near = |u: f64| !(1e-6..=1.0 - 1e-6).contains(&frac(u));
        if near(u1) || near(u2) {
            return self.row_span(row);
        }
        let floor = |u: f64| {
            let t = u as i64;
            if (t as f64) > u { t - 1 } else { t }
        };
        let (first_col, last_col) = (floor(u1) as i32 + 1, floor(u2) as i32);
        (first_col <= last_col).then_some(RowSpan { row, first_col, last_col })
    }

    /// The spans of [`Self::row_spans`] (the same pixels) as `(first_col, last_col)` into `out`
    /// (cleared), one entry per row from the returned first row to the last non-empty one, an
    /// empty row between as `(1, 0)`; `out` stays empty when no row is covered.
    ///
    /// The scorer's hot loop, written for it: per row, `u = c(v) -+ sqrt(c(v)^2 - k(v))` with
    /// the centre `c(v) = -(b v + d) / a` linear and `k(v) = F(0, v) / a` quadratic in `v`, no
    /// division and no call. This is the roots of [`Self::row_span_fast`] divided through by
    /// `a`; its guards are the same (an ill-conditioned row, `h^2 <= 1e-9 (c^2 + |k|)`, and a
    /// root within 1e-6 px of a pixel centre take the per-pixel checked [`Self::row_span`]),
    /// and the absolute root error is again around 1e-13 px while `|c|` and the half-width stay
    /// below 1e5 px (beyond, the checked path too).
    pub fn row_spans_into(&self, height: u32, out: &mut Vec<(i32, i32)>) -> i32 {
        out.clear();
        let (lo, hi) = clipped_range(self.row_extent(), height);
        if self.a == 0.0 {
            let mut top = None;
            for span in (lo..hi).filter_map(|row| self.row_span_fast(row)) {
                push_span(out, *top.get_or_insert(span.row), span.row, (span.first_col, span.last_col));
            }
            return top.unwrap_or(0);
        }
        let inv_a = 1.0 / self.a;
        let (c0, c1) = (-self.d * inv_a, -self.b * inv_a);
        let (k0, k1, k2) = (self.f * inv_a, 2.0 * self.e * inv_a, self.c * inv_a);
        // Two passes over blocks of rows: the quadratic and its square root first, with nothing
        // but floating point in the loop so it runs two rows an instruction (sqrtpd; the square
        // roots were this loop's latency), then the roots, the checks and the spans row by row. The same
        // operations in the same order as one pass: the same bits.
        let mut rows = RowRoots::default();
        let mut top = None;
        let mut start = lo;
        while start < hi {
            let n = ((hi - start) as usize).min(ROW_BLOCK);
            rows.compute(start, n, [c0, c1], [k0, k1, k2]);
            for i in 0..n {
                let row = start + i as i32;
                let (h2, guard) = (rows.h2[i], rows.guard[i]);
                let span = if h2 < -guard {
                    None
                } else if h2 <= guard {
                    self.row_span(row).map(|s| (s.first_col, s.last_col))
                } else {
                    let (centre, half) = (rows.centre[i], rows.half[i]);
                    let (u1, u2) = (centre - half, centre + half);
                    let (n1, n2) = (nearest(u1), nearest(u2));
                    if !(centre.abs() < 1e5 && half < 1e5) || (u1 - n1).abs() < 1e-6 || (u2 - n2).abs() < 1e-6 {
                        self.row_span(row).map(|s| (s.first_col, s.last_col))
                    } else {
                        let floor = |u: f64, n: f64| (if n > u { n - 1.0 } else { n }) as i32;
                        let (first, last) = (floor(u1, n1) + 1, floor(u2, n2));
                        (first <= last).then_some((first, last))
                    }
                };
                if let Some(span) = span {
                    push_span(out, *top.get_or_insert(row), row, span);
                }
            }
            start += n as i32;
        }
        top.unwrap_or(0)
    }

    /// The inside rows of column `col`, exactly as the per-pixel test, or `None` if empty.
    pub fn column_span(&self, col: i32) -> Option<ColumnSpan> {
        let (v1, v2) = self.column_roots(f64::from(col))?;
        let inside = |row: i32| self.is_inside(col, row);
        let (first_row, last_row) = exact_interval(v1, v2, inside)?;
        Some(ColumnSpan { col, first_row, last_row })
    }

    /// The rows in `0..height` the ellipse covers, each with its inside columns (unclipped).
    pub fn row_spans(&self, height: u32) -> impl Iterator<Item = RowSpan> + '_ {
        let (lo, hi) = clipped_range(self.row_extent(), height);
        (lo..hi).filter_map(move |row| self.row_span(row))
    }

    /// The columns in `0..width` the ellipse covers, each with its inside rows (unclipped).
    pub fn column_spans(&self, width: u32) -> impl Iterator<Item = ColumnSpan> + '_ {
        let (lo, hi) = clipped_range(self.column_extent(), width);
        (lo..hi).filter_map(move |col| self.column_span(col))
    }
}

/// Rows [`Conic::row_spans_into`] computes at a time.
const ROW_BLOCK: usize = 32;

/// One block of rows: per row the centre `c`, `h^2 = c^2 - k`, the ill-conditioning guard and
/// the half-width (the roots are `c -+ half`).
#[derive(Debug)]
struct RowRoots {
    centre: [f64; ROW_BLOCK],
    h2: [f64; ROW_BLOCK],
    guard: [f64; ROW_BLOCK],
    half: [f64; ROW_BLOCK],
}

impl Default for RowRoots {
    fn default() -> Self {
        let z = [0.0; ROW_BLOCK];
        Self { centre: z, h2: z, guard: z, half: z }
    }
}

impl RowRoots {
    /// Rows `first..first + n` (`n <= ROW_BLOCK`) of `c(v) = c1 v + c0`, `k(v) = (k2 v + k1) v + k0`.
    #[inline]
    fn compute(&mut self, first: i32, n: usize, [c0, c1]: [f64; 2], [k0, k1, k2]: [f64; 3]) {
        let n = n.min(ROW_BLOCK);
        for i in 0..n {
            let v = f64::from(first) + i as f64;
            // No mul_add: without FMA in the target it is a library call.
            let centre = c1 * v + c0;
            let k = (k2 * v + k1) * v + k0;
            let h2 = centre * centre - k;
            // Rows with h2 <= 0 never read the half-width: max keeps the root a number.
            self.centre[i] = centre;
            self.h2[i] = h2;
            self.guard[i] = 1e-9 * (centre * centre + k.abs());
            self.half[i] = h2.max(0.0).sqrt();
        }
    }
}

/// The nearest integer by the round-to-nearest of adding 1.5 * 2^52 (exact for |u| < 2^51; the
/// sweep uses it below 2e5): no float-to-int conversion on the way, whose saturation checks and
/// latency were the sweep's cost (floor is a library call without SSE4.1 on x86-64).
#[inline]
fn nearest(u: f64) -> f64 {
    const ROUND: f64 = 6_755_399_441_055_744.0;
    (u + ROUND) - ROUND
}

/// Puts `span` at row `row` of spans starting at row `top`, empty rows before it as `(1, 0)`.
#[inline]
fn push_span(out: &mut Vec<(i32, i32)>, top: i32, row: i32, span: (i32, i32)) {
    while out.len() < (row - top) as usize {
        out.push((1, 0));
    }
    out.push(span);
}

/// Roots of `alpha t^2 + 2 beta t + gamma`, where the quadratic is positive between them.
fn extent(alpha: f64, beta: f64, gamma: f64) -> Option<(f64, f64)> {
    if alpha >= 0.0 {
        return None;
    }
    let disc = beta * beta - alpha * gamma;
    if disc <= 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let (t1, t2) = ((-beta + s) / alpha, (-beta - s) / alpha);
    Some((t1.min(t2), t1.max(t2)))
}

/// Real roots of `a t^2 + b t + c` (ordered), numerically stable form.
fn roots(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    let disc = b * b - 4.0 * a * c;
    if a == 0.0 || disc <= 0.0 {
        return None;
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let (t1, t2) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some((t1.min(t2), t1.max(t2)))
}

/// The integer interval strictly between the roots, corrected against the exact test.
fn exact_interval(t1: f64, t2: f64, inside: impl Fn(i32) -> bool) -> Option<(i32, i32)> {
    let limit = f64::from(i32::MAX / 2);
    if !(t1.abs() < limit && t2.abs() < limit) {
        return None;
    }
    let mut first = t1.floor() as i32 + 1;
    let mut last = t2.ceil() as i32 - 1;
    for _ in 0..MAX_FIX_STEPS {
        if first <= last && !inside(first) {
            first += 1;
        } else if inside(first - 1) {
            first -= 1;
        } else {
            break;
        }
    }
    for _ in 0..MAX_FIX_STEPS {
        if last >= first && !inside(last) {
            last -= 1;
        } else if inside(last + 1) {
            last += 1;
        } else {
            break;
        }
    }
    (first <= last).then_some((first, last))
}

/// Integer indices `lo..hi` within `0..size` covering a real extent (with a pixel of margin; the
/// span functions drop the empty ones).
fn clipped_range(extent: Option<(f64, f64)>, size: u32) -> (i32, i32) {
    let Some((t1, t2)) = extent else { return (0, 0) };
    let size = size.min(i32::MAX as u32) as i32;
    let lo = (t1.floor() - 1.0).max(0.0).min(f64::from(size)) as i32;
    let hi = (t2.ceil() + 2.0).max(0.0).min(f64::from(size)) as i32;
    (lo, hi.max(lo))
}
