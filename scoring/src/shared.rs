//! The leading parts consecutive particles share, counted once per frame: every arm
//! hypothesis carries the same head and shoulders as occluders and for the body's union, so
//! their boundary runs (less the other shared parts) and their union are kept row by row,
//! and each particle only corrects the rows its own parts reach. Exact: the same pixel sets
//! as scoring each particle whole (the occlusion is a set difference, in any order).

use ww_model::quadric::Ellipsoid;
use ww_model::wire::{BodyCounts, PartCounts};

use crate::maps::FeatureMaps;
use crate::runs::{Rows, Runs, run_counts, subtract_from_all};
use crate::score::{PartSpans, add_union, live_rows, occluded_runs, row_union};

/// Adds to `body` the pixels of `run` (in the image) outside the sorted disjoint runs `cached`.
fn add_outside(maps: &FeatureMaps, y: i32, (a, b): (i32, i32), cached: &[(i32, i32)], body: &mut BodyCounts) {
    let mut from = a;
    for &(c0, c1) in cached {
        if c1 < from {
            continue;
        }
        if c0 > b {
            break;
        }
        if c0 > from {
            add_union(maps, y, &[(from, c0 - 1)], body);
        }
        from = c1 + 1;
        if from > b {
            return;
        }
    }
    add_union(maps, y, &[(from, b)], body);
}

/// The shared parts of the last particles and their counts against one build of the maps.
#[derive(Debug, Default, Clone)]
pub(crate) struct SharedParts {
    key: Vec<(Ellipsoid, i32)>,
    generation: u64,
    /// Each shared part's counts with only the shared parts as occluders.
    counts: Vec<PartCounts>,
    /// Each shared part's boundary runs, less the nearer shared parts.
    boundaries: Vec<Rows>,
    /// Their counts row by row (the boundary fields only).
    boundary_rows: Vec<Vec<PartCounts>>,
    /// The shared parts' union, and its counts.
    union: Rows,
    union_total: BodyCounts,
}

impl SharedParts {
    /// How many leading parts of `parts` the kept counts cover (0: none), rebuilding them when
    /// the `kept` leading parts (unchanged since the last particle) are not the ones kept.
    pub(crate) fn prepare(
        &mut self,
        parts: &[PartSpans],
        kept: usize,
        maps: &FeatureMaps,
        runs: &mut Vec<(i32, i32)>,
        scratch: &mut Vec<(i32, i32)>,
    ) -> usize {
        let k = self.key.len();
        let same = k > 0
            && k <= kept
            && self.generation == maps.generation()
            && self.key.iter().zip(parts).all(|(key, p)| p.source == Some(*key));
        if same {
            return k;
        }
        self.key.clear();
        if kept == 0 {
            return 0;
        }
        self.build(&parts[..kept], maps, runs, scratch);
        kept
    }

    /// The shared parts' counts, in part order.
    pub(crate) fn counts(&self) -> &[PartCounts] {
        &self.counts
    }

    fn build(
        &mut self,
        shared: &[PartSpans],
        maps: &FeatureMaps,
        runs: &mut Vec<(i32, i32)>,
        scratch: &mut Vec<(i32, i32)>,
    ) {
        let (w, h) = (maps.width() as i32, maps.height() as i32);
        self.key.extend(shared.iter().filter_map(|p| p.source));
        debug_assert_eq!(self.key.len(), shared.len(), "every scored part has a source");
        self.generation = maps.generation();
        self.counts.clear();
        self.boundaries.resize_with(shared.len(), Rows::default);
        self.boundary_rows.resize_with(shared.len(), Vec::new);
        for (i, p) in shared.iter().enumerate() {
            let mut counts = p.inside(maps);
            let rows = p.rows();
            let b = &mut self.boundaries[i];
            let row_counts = &mut self.boundary_rows[i];
            b.start(rows.start);
            row_counts.clear();
            for y in rows {
                counts.boundary_occluded += occluded_runs(shared, i, y, shared.len(), w, runs, scratch);
                let row = run_counts(maps, y, runs, w);
                counts.boundary += row.boundary;
                counts.boundary_matched += row.boundary_matched;
                counts.boundary_dist_sum += row.boundary_dist_sum;
                row_counts.push(row);
                b.push_row(runs);
            }
            self.counts.push(counts);
        }
        let rows = live_rows(shared, h);
        self.union.start(rows.start);
        self.union_total = BodyCounts::default();
        for y in rows {
            row_union(shared, y, w, runs);
            add_union(maps, y, runs, &mut self.union_total);
            self.union.push_row(runs);
        }
    }

    /// Takes from each shared part's counts in `out` (from part `from` on) its boundary pixels
    /// inside the nearer of the other parts of `parts` (those after the shared ones).
    pub(crate) fn occlude(
        &self,
        parts: &[PartSpans],
        maps: &FeatureMaps,
        from: usize,
        out: &mut [PartCounts],
        runs: &mut Vec<(i32, i32)>,
        scratch: &mut Vec<(i32, i32)>,
    ) {
        let w = maps.width() as i32;
        let k = self.key.len();
        let mut small = Runs::new();
        for (i, counts) in out.iter_mut().enumerate().take(k).skip(from) {
            let depth = parts[i].depth;
            let nearer = || parts[k..].iter().filter(move |p| p.projected() && p.depth < depth);
            let (mut covers, mut top, mut bottom) = (0, i32::MAX, i32::MIN);
            for p in nearer() {
                covers += 1;
                top = top.min(p.rows().start);
                bottom = bottom.max(p.rows().end);
            }
            let own = parts[i].rows();
            let (top, bottom) = (top.max(own.start), bottom.min(own.end));
            for y in top..bottom {
                let cached = self.boundaries[i].at(y);
                if cached.is_empty() {
                    continue;
                }
                let before = self.boundary_rows[i][(y - self.boundaries[i].first) as usize];
                let after = if small.set(cached, covers) {
                    let mut covered = false;
                    for p in nearer() {
                        if let Some(cover) = p.at(y).filter(|&c| small.touches(c)) {
                            small.subtract(cover);
                            covered = true;
                        }
                    }
                    if !covered {
                        continue;
                    }
                    run_counts(maps, y, small.as_slice(), w)
                } else {
                    runs.clear();
                    runs.extend_from_slice(cached);
                    for p in nearer() {
                        if let Some(cover) = p.at(y) {
                            subtract_from_all(runs, cover, scratch);
                        }
                    }
                    run_counts(maps, y, runs, w)
                };
                counts.boundary -= before.boundary - after.boundary;
                counts.boundary_occluded += before.boundary - after.boundary;
                counts.boundary_matched -= before.boundary_matched - after.boundary_matched;
                counts.boundary_dist_sum -= before.boundary_dist_sum - after.boundary_dist_sum;
            }
        }
    }

    /// The union of every part of `parts`: the shared union, with what the other parts add
    /// outside it on the rows they reach.
    pub(crate) fn union_with(&self, parts: &[PartSpans], maps: &FeatureMaps, runs: &mut Vec<(i32, i32)>) -> BodyCounts {
        let (w, h) = (maps.width() as i32, maps.height() as i32);
        let others = &parts[self.key.len()..];
        let mut body = self.union_total;
        for y in live_rows(others, h) {
            row_union(others, y, w, runs);
            let cached = self.union.at(y);
            for &run in runs.iter() {
                add_outside(maps, y, run, cached, &mut body);
            }
        }
        body
    }
}
