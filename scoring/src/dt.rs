//! Exact squared Euclidean distance transform (Felzenszwalb and Huttenlocher, 2012): per
//! column, then per row, the lower envelope of parabolas. O(pixels); the caller owns all buffers.
//! [`squared_distance`] is the unbounded reference; [`capped_squared_distance`], what the
//! scoring maps use, is exact up to a cap and does its column pass as two scans over rows, and
//! for caps up to 32 px its row pass as a window over the columns within the cap.

/// Stands for "no feature pixel in this line yet".
pub const FAR: u32 = u32::MAX / 4;

/// Scratch for the 1D transforms (one line's worth).
#[derive(Debug, Default, Clone)]
pub struct DtScratch {
    f: Vec<u32>,
    d: Vec<u32>,
    v: Vec<usize>,
    z: Vec<f64>,
    near: Vec<i16>,
    window: Vec<i16>,
}

/// The 1D transform of `f` into `d`: `d[p] = min_q (p - q)^2 + f[q]`.
fn transform_1d(f: &[u32], d: &mut [u32], v: &mut [usize], z: &mut [f64]) {
    let mut k = 0usize;
    // The first finite parabola starts the envelope; lines without any stay FAR.
    let Some(first) = f.iter().position(|&x| x < FAR) else {
        d.fill(FAR);
        return;
    };
    v[0] = first;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    let fq = |q: usize| f64::from(f[q]) + (q * q) as f64;
    for (q, &value) in f.iter().enumerate().skip(first + 1) {
        if value >= FAR {
            continue;
        }
        loop {
            let vk = v[k];
            let s = (fq(q) - fq(vk)) / (2.0 * (q as f64 - vk as f64));
            // z[0] is minus infinity, so this stops at k = 0 at the latest.
            if s <= z[k] {
                k -= 1;
                continue;
            }
            k += 1;
            v[k] = q;
            z[k] = s;
            z[k + 1] = f64::INFINITY;
            break;
        }
    }
    k = 0;
    for (p, out) in d.iter_mut().enumerate() {
        while z[k + 1] < p as f64 {
            k += 1;
        }
        let q = v[k];
        let dp = p.abs_diff(q) as u64;
        *out = (dp * dp + u64::from(f[q])).min(u64::from(FAR)) as u32;
    }
}

/// Squared distance of every pixel to the nearest nonzero pixel of `feature`, into `out`.
pub fn squared_distance(feature: &[u8], width: usize, out: &mut [u32], scratch: &mut DtScratch) {
    let height = feature.len() / width;
    let n = width.max(height);
    scratch.f.resize(n, 0);
    scratch.d.resize(n, 0);
    scratch.v.resize(n, 0);
    scratch.z.resize(n + 1, 0.0);
    // Columns.
    for x in 0..width {
        for y in 0..height {
            scratch.f[y] = if feature[y * width + x] != 0 { 0 } else { FAR };
        }
        transform_1d(&scratch.f[..height], &mut scratch.d[..height], &mut scratch.v, &mut scratch.z);
        for y in 0..height {
            out[y * width + x] = scratch.d[y];
        }
    }
    // Rows.
    for y in 0..height {
        let row = &mut out[y * width..(y + 1) * width];
        scratch.f[..width].copy_from_slice(row);
        transform_1d(&scratch.f[..width], row, &mut scratch.v, &mut scratch.z);
    }
}

/// Squared distance of every pixel to the nearest nonzero pixel of `feature`, into `out`:
/// exact wherever the distance is at most `cap_px`, above `cap_px`² elsewhere. The column
/// pass is a downward and an upward scan over whole rows (the vertical distance, capped at
/// `cap_px + 1`), so memory is read in order; the row pass then only holds parabolas of
/// columns within the cap vertically (a farther one adds more than the cap everywhere).
pub fn capped_squared_distance(feature: &[u8], width: usize, cap_px: u16, out: &mut [u32], scratch: &mut DtScratch) {
    let height = feature.len() / width;
    let n = width * height;
    if n == 0 {
        return;
    }
    let (feature, out) = (&feature[..n], &mut out[..n]);
    let far = u32::from(cap_px) + 1;
    for (o, &f) in out[..width].iter_mut().zip(&feature[..width]) {
        *o = if f != 0 { 0 } else { far };
    }
    for y in 1..height {
        let (done, rest) = out.split_at_mut(y * width);
        let above = &done[(y - 1) * width..];
        let f_row = &feature[y * width..(y + 1) * width];
        for ((o, &a), &f) in rest[..width].iter_mut().zip(above).zip(f_row) {
            *o = if f != 0 { 0 } else { (a + 1).min(far) };
        }
    }
    for y in (0..height - 1).rev() {
        let (head, below) = out.split_at_mut((y + 1) * width);
        for (o, &b) in head[y * width..].iter_mut().zip(&below[..width]) {
            *o = (*o).min(b + 1);
        }
    }
    if cap_px <= WINDOW_CAP {
        // Every column within the cap, in 16-bit lanes (eight to an SSE2 instruction).
        scratch.near.resize(width, 0);
        scratch.window.resize(width, 0);
        for row in out.chunks_exact_mut(width) {
            row_window(row, far, usize::from(cap_px), &mut scratch.near, &mut scratch.window);
        }
        return;
    }
    scratch.f.resize(width, 0);
    scratch.v.resize(width, 0);
    scratch.z.resize(width + 1, 0.0);
    for row in out.chunks_exact_mut(width) {
        for (f, &g) in scratch.f.iter_mut().zip(row.iter()) {
            *f = if g < far { g * g } else { FAR };
        }
        transform_1d(&scratch.f, row, &mut scratch.v, &mut scratch.z);
    }
}

/// The widest cap whose row pass is [`row_window`]: twice its square stays well below
/// [`WINDOW_FAR`], so the 16-bit lanes are exact. Only the shipped cap (6 px) was timed; the
/// window's `2 * cap` passes a row grow with the cap, the envelope's work does not.
const WINDOW_CAP: u16 = 32;

/// "No feature pixel within the cap" in [`row_window`]'s 16-bit lanes.
const WINDOW_FAR: i16 = i16::MAX / 2;

/// The row pass of [`capped_squared_distance`] for a small cap: `row` holds each pixel's
/// vertical distance (capped at `far = cap + 1`), and becomes `min over |k| <= cap` of
/// `k^2 + vertical(p + k)^2`, which is the squared distance wherever that is at most `cap^2`
/// (a feature pixel farther along the row is farther than the cap) and above it elsewhere.
/// Rows with nothing within the cap are left at [`FAR`] without the window.
fn row_window(row: &mut [u32], far: u32, cap: usize, near: &mut [i16], window: &mut [i16]) {
    let width = row.len();
    let mut any = false;
    for (n, &g) in near.iter_mut().zip(row.iter()) {
        // g < far <= 33, so g^2 fits.
        *n = if g < far { (g * g) as i16 } else { WINDOW_FAR };
        any |= g < far;
    }
    if !any {
        row.fill(FAR);
        return;
    }
    window.copy_from_slice(near);
    for k in 1..=cap.min(width - 1) {
        let k2 = (k * k) as i16;
        for (w, &n) in window[k..].iter_mut().zip(&near[..width - k]) {
            *w = (*w).min(n + k2);
        }
        for (w, &n) in window[..width - k].iter_mut().zip(&near[k..]) {
            *w = (*w).min(n + k2);
        }
    }
    let limit = (cap * cap) as i16;
    for (d, &w) in row.iter_mut().zip(window.iter()) {
        *d = if w <= limit { w as u32 } else { FAR };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(feature: &[u8], w: usize) -> Vec<u32> {
        let h = feature.len() / w;
        let pts: Vec<(i64, i64)> =
            (0..feature.len()).filter(|&i| feature[i] != 0).map(|i| ((i % w) as i64, (i / w) as i64)).collect();
        (0..feature.len())
            .map(|i| {
                let (x, y) = ((i % w) as i64, (i / w) as i64);
                pts.iter().map(|&(px, py)| ((x - px).pow(2) + (y - py).pow(2)) as u32).min().unwrap_or(FAR)
            })
            .take(w * h)
            .collect()
    }

    #[test]
    fn matches_brute_force_on_random_images() {
        let mut rng = ww_model::rng::Rng::new(12);
        let mut scratch = DtScratch::default();
        for (w, h, density) in [(37usize, 23usize, 0.02), (64, 48, 0.1), (20, 30, 0.5), (50, 10, 0.003)] {
            let feature: Vec<u8> = (0..w * h).map(|_| u8::from(rng.uniform() < density) * 255).collect();
            let mut out = vec![0; w * h];
            squared_distance(&feature, w, &mut out, &mut scratch);
            let want = brute(&feature, w);
            if feature.iter().any(|&f| f != 0) {
                assert_eq!(out, want, "{w}x{h} density {density}");
            } else {
                assert!(out.iter().all(|&d| d >= FAR));
            }
        }
    }

    #[test]
    fn capped_transform_is_exact_up_to_the_cap() {
        let mut rng = ww_model::rng::Rng::new(31);
        let (mut scratch, mut capped_scratch) = (DtScratch::default(), DtScratch::default());
        for (w, h, density, cap) in [
            (37usize, 23usize, 0.02, 4u16),
            (64, 48, 0.01, 12),
            (20, 30, 0.5, 1),
            (50, 10, 0.003, 12),
            (1, 9, 0.2, 3),
            (9, 1, 0.2, 3),
            (640, 48, 0.002, 16),
            // Past the window's cap: the envelope's row pass.
            (120, 90, 0.0005, 40),
            (7, 5, 0.1, 32),
        ] {
            let feature: Vec<u8> = (0..w * h).map(|_| u8::from(rng.uniform() < density)).collect();
            let (mut exact, mut capped) = (vec![0; w * h], vec![0; w * h]);
            squared_distance(&feature, w, &mut exact, &mut scratch);
            capped_squared_distance(&feature, w, cap, &mut capped, &mut capped_scratch);
            let limit = u32::from(cap) * u32::from(cap);
            for (i, (&e, &c)) in exact.iter().zip(&capped).enumerate() {
                if e <= limit {
                    assert_eq!(c, e, "{w}x{h} cap {cap}: pixel {i}");
                } else {
                    assert!(c > limit, "{w}x{h} cap {cap}: pixel {i} is {e} away, got {c}");
                }
            }
            assert!(exact.iter().any(|&e| e > 0 && e <= limit), "{w}x{h}: some pixels near a feature");
        }
    }
}
