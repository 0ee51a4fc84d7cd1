//! Runs of pixels on image rows: a row's few boundary runs on the stack, runs kept row by row,
//! and their counts.

use ww_model::wire::PartCounts;

use crate::maps::FeatureMaps;
use crate::score::add_run;

/// A row's runs on the stack: a part's boundary (at most two runs) or a cached row, less up to
/// [`Self::MAX_COVERS`] nearer parts' spans, each of which splits at most one run in two.
/// Changed in place only: a copy of the whole array is a store-forwarding stall.
#[derive(Debug)]
pub(crate) struct Runs {
    len: usize,
    runs: [(i32, i32); Runs::CAPACITY],
}

impl Runs {
    /// Covers a part's boundary on one row can take.
    pub(crate) const MAX_COVERS: usize = 6;
    const CAPACITY: usize = 2 + Self::MAX_COVERS;

    pub(crate) const fn new() -> Self {
        Self { len: 0, runs: [(0, 0); Self::CAPACITY] }
    }

    /// The boundary of span `(a, b)` between the spans above and below (see [`boundary_ends`]).
    #[inline]
    pub(crate) fn set_boundary(&mut self, (a, b): (i32, i32), above: Option<(i32, i32)>, below: Option<(i32, i32)>) {
        let (l, r) = boundary_ends((a, b), above, below);
        if r <= l + 1 {
            self.runs[0] = (a, b);
            self.len = 1;
        } else {
            self.runs[0] = (a, l);
            self.runs[1] = (r, b);
            self.len = 2;
        }
    }

    /// Sets the runs to `runs` when `covers` more subtractions cannot overflow them (false: not).
    #[inline]
    pub(crate) fn set(&mut self, runs: &[(i32, i32)], covers: usize) -> bool {
        if runs.len() + covers > Self::CAPACITY {
            return false;
        }
        // Element by element: a few runs, and no call to memcpy.
        for (o, &r) in self.runs.iter_mut().zip(runs) {
            *o = r;
        }
        self.len = runs.len();
        true
    }

    pub(crate) fn as_slice(&self) -> &[(i32, i32)] {
        &self.runs[..self.len]
    }

    /// Whether `(c0, c1)` overlaps any run.
    #[inline]
    pub(crate) fn touches(&self, (c0, c1): (i32, i32)) -> bool {
        self.as_slice().iter().any(|&(a, b)| c1 >= a && c0 <= b)
    }

    /// Takes `(c0, c1)` out of the runs, in place (a split adds one run; see [`Self::set`]).
    #[inline]
    pub(crate) fn subtract(&mut self, (c0, c1): (i32, i32)) {
        let mut i = 0;
        while i < self.len {
            let (a, b) = self.runs[i];
            if c1 < a || c0 > b {
                i += 1;
                continue;
            }
            match (a < c0, c1 < b) {
                (true, true) => {
                    for j in (i + 1..self.len).rev() {
                        self.runs[j + 1] = self.runs[j];
                    }
                    self.runs[i] = (a, c0 - 1);
                    self.runs[i + 1] = (c1 + 1, b);
                    self.len += 1;
                    i += 2;
                }
                (true, false) => {
                    self.runs[i] = (a, c0 - 1);
                    i += 1;
                }
                (false, true) => {
                    self.runs[i] = (c1 + 1, b);
                    i += 1;
                }
                (false, false) => {
                    for j in i + 1..self.len {
                        self.runs[j - 1] = self.runs[j];
                    }
                    self.len -= 1;
                }
            }
        }
    }
}

/// Runs row by row: row `first + r` holds `runs[offsets[r]..offsets[r + 1]]`.
#[derive(Debug, Default, Clone)]
pub(crate) struct Rows {
    pub(crate) first: i32,
    offsets: Vec<u32>,
    runs: Vec<(i32, i32)>,
}

impl Rows {
    pub(crate) fn start(&mut self, first: i32) {
        self.first = first;
        self.offsets.clear();
        self.offsets.push(0);
        self.runs.clear();
    }

    pub(crate) fn push_row(&mut self, runs: &[(i32, i32)]) {
        self.runs.extend_from_slice(runs);
        self.offsets.push(self.runs.len() as u32);
    }

    pub(crate) fn at(&self, y: i32) -> &[(i32, i32)] {
        let r = y - self.first;
        if r < 0 || r as usize + 1 >= self.offsets.len() {
            return &[];
        }
        let r = r as usize;
        &self.runs[self.offsets[r] as usize..self.offsets[r + 1] as usize]
    }
}

/// The boundary counts of disjoint runs on row `y`.
pub(crate) fn run_counts(maps: &FeatureMaps, y: i32, runs: &[(i32, i32)], w: i32) -> PartCounts {
    let mut counts = PartCounts::default();
    for &(r0, r1) in runs {
        add_run(maps, y, r0, r1, w, &mut counts);
    }
    counts
}

/// `a \ b` for inclusive integer intervals, pushed into `out` (up to two pieces).
pub(crate) fn subtract(a: (i32, i32), b: Option<(i32, i32)>, out: &mut Vec<(i32, i32)>) {
    match b {
        None => out.push(a),
        Some((b0, b1)) => {
            if b1 < a.0 || b0 > a.1 {
                out.push(a);
            } else {
                if a.0 < b0 {
                    out.push((a.0, b0 - 1));
                }
                if b1 < a.1 {
                    out.push((b1 + 1, a.1));
                }
            }
        }
    }
}

/// Sorts and merges overlapping or touching intervals in place.
pub(crate) fn merge(runs: &mut Vec<(i32, i32)>) {
    if runs.len() < 2 {
        return;
    }
    // A row holds a few runs: an insertion sort inline beats the library sort's call.
    if runs.len() <= 8 {
        for i in 1..runs.len() {
            let mut j = i;
            while j > 0 && runs[j] < runs[j - 1] {
                runs.swap(j, j - 1);
                j -= 1;
            }
        }
    } else {
        runs.sort_unstable();
    }
    let mut w = 0;
    for r in 0..runs.len() {
        if w > 0 && runs[r].0 <= runs[w - 1].1 + 1 {
            runs[w - 1].1 = runs[w - 1].1.max(runs[r].1);
        } else {
            runs[w] = runs[r];
            w += 1;
        }
    }
    runs.truncate(w);
}

/// Pixels of disjoint runs inside columns `0..w`.
pub(crate) fn clipped_len(runs: &[(i32, i32)], w: i32) -> u32 {
    runs.iter().map(|&(a, b)| (b.min(w - 1) - a.max(0) + 1).max(0) as u32).sum()
}

/// The boundary of span `(a, b)` between the spans `above` and `below` as `[a, l]` and
/// `[r, b]` (one run `[a, b]` when `r <= l + 1`): the span's ends and what the rows above and
/// below do not cover, pieces that start at `a` or end at `b`.
#[inline]
pub(crate) fn boundary_ends((a, b): (i32, i32), above: Option<(i32, i32)>, below: Option<(i32, i32)>) -> (i32, i32) {
    let (ua, ub) = above.unwrap_or((i32::MAX, i32::MIN));
    let (da, db) = below.unwrap_or((i32::MAX, i32::MIN));
    (a.max(b.min(ua.max(da).saturating_sub(1))), b.min(a.max(ub.min(db).saturating_add(1))))
}

/// `runs` less `cover`, in place.
pub(crate) fn subtract_from_all(runs: &mut Vec<(i32, i32)>, cover: (i32, i32), scratch: &mut Vec<(i32, i32)>) {
    scratch.clear();
    for &r in runs.iter() {
        subtract(r, Some(cover), scratch);
    }
    std::mem::swap(runs, scratch);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_arithmetic() {
        let mut out = Vec::new();
        subtract((0, 10), Some((3, 5)), &mut out);
        assert_eq!(out, [(0, 2), (6, 10)]);
        out.clear();
        subtract((0, 10), Some((-5, 20)), &mut out);
        assert!(out.is_empty());
        subtract((0, 10), None, &mut out);
        subtract((4, 4), Some((0, 3)), &mut out);
        assert_eq!(out, [(0, 10), (4, 4)]);
        let mut runs = vec![(5, 5), (0, 2), (3, 4), (9, 9), (1, 1)];
        merge(&mut runs);
        assert_eq!(runs, [(0, 5), (9, 9)]);
    }
}
