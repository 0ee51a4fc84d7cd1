//! The leading parts consecutive particles share, counted once per frame: every arm
//! hypothesis carries the same head and shoulders as occluders and for the body's union, so
//! their boundary runs (less the other shared parts) and their union are kept row by row,
//! and each particle only corrects the rows its own parts reach. An own part repeated over a
//! run of particles (an elbow round's upper arm: the resampled shoulders come in runs of
//! copies) is added to them as a second layer, once a run. Exact: the same pixel sets as
//! scoring each particle whole (the occlusion is a set difference, in any order).

use ww_model::quadric::Ellipsoid;
use ww_model::wire::{BodyCounts, PartCounts};

use crate::maps::FeatureMaps;
use crate::runs::{Rows, Runs, merge, run_counts, subtract_from_all};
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

/// The leading parts of the last particles counted together, in two layers: the request's
/// shared parts (an arm round's head and shoulders, once a frame) and, on top of them, a
/// repeated first own part (an elbow round's upper arm, the same for each run of resampled
/// shoulders), built from the first layer once per run.
#[derive(Debug, Default, Clone)]
pub(crate) struct SharedParts {
    base: Cached,
    layer: Cached,
    layered: bool,
}

impl SharedParts {
    /// How many leading parts of `parts` the kept counts cover (0: none), rebuilding them when
    /// the `kept` leading parts (unchanged since the last particle) are not the ones kept. With
    /// `layer`, a part after the kept ones that repeats the last particle's is counted with
    /// them.
    pub(crate) fn prepare(
        &mut self,
        parts: &[PartSpans],
        kept: usize,
        layer: bool,
        maps: &FeatureMaps,
        runs: &mut Vec<(i32, i32)>,
        scratch: &mut Vec<(i32, i32)>,
    ) -> usize {
        self.layered = false;
        let k = self.base.prepare(parts, kept, maps, runs, scratch);
        if !layer || k == 0 || kept <= k {
            return k;
        }
        if !self.layer.holds(parts, k + 1, maps) {
            self.layer.extend(&self.base, parts, maps, runs, scratch);
        }
        self.layered = true;
        k + 1
    }

    /// Whether the last [`Self::prepare`] counted a repeated part with the shared ones.
    #[cfg(test)]
    pub(crate) fn layered(&self) -> bool {
        self.layered
    }

    /// The kept counts [`Self::prepare`] chose: the shared parts', or the second layer's.
    pub(crate) fn active(&self) -> &Cached {
        if self.layered { &self.layer } else { &self.base }
    }
}

/// Leading parts of the last particles and their counts against one build of the maps.
#[derive(Debug, Default, Clone)]
pub(crate) struct Cached {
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

impl Cached {
    /// How many leading parts of `parts` the kept counts cover (0: none), rebuilding them when
    /// the `kept` leading parts (unchanged since the last particle) are not the ones kept.
    fn prepare(
        &mut self,
        parts: &[PartSpans],
        kept: usize,
        maps: &FeatureMaps,
        runs: &mut Vec<(i32, i32)>,
        scratch: &mut Vec<(i32, i32)>,
    ) -> usize {
        let k = self.key.len();
        if k > 0 && k <= kept && self.holds(parts, k, maps) {
            return k;
        }
        self.key.clear();
        if kept == 0 {
            return 0;
        }
        self.build(&parts[..kept], maps, runs, scratch);
        kept
    }

    /// Whether these are the counts of `parts[..len]` against `maps`.
    fn holds(&self, parts: &[PartSpans], len: usize, maps: &FeatureMaps) -> bool {
        self.key.len() == len
            && self.generation == maps.generation()
            && self.key.iter().zip(parts).all(|(key, p)| p.source == Some(*key))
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
        for i in 0..shared.len() {
            let rows = (&mut self.boundaries[i], &mut self.boundary_rows[i]);
            self.counts.push(kept_counts(shared, i, maps, rows, runs, scratch));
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

    /// These counts for `parts[..k + 1]` from `base`'s for `parts[..k]` (`k` its key's
    /// length): `parts[k]` taken out of the boundaries it is nearer than, its own boundary
    /// less the nearer of them, and its pixels added to their union. Exact, as [`Self::build`]
    /// of all `k + 1` (the occlusion is a set difference, in any order).
    fn extend(
        &mut self,
        base: &Cached,
        parts: &[PartSpans],
        maps: &FeatureMaps,
        runs: &mut Vec<(i32, i32)>,
        scratch: &mut Vec<(i32, i32)>,
    ) {
        let (w, h) = (maps.width() as i32, maps.height() as i32);
        let k = base.key.len();
        let new = &parts[k];
        self.key.clone_from(&base.key);
        self.key.extend(new.source);
        debug_assert_eq!(self.key.len(), k + 1, "every scored part has a source");
        self.generation = base.generation;
        self.counts.clone_from(&base.counts);
        self.boundaries.resize_with(k + 1, Rows::default);
        self.boundary_rows.resize_with(k + 1, Vec::new);
        for (i, part) in parts.iter().enumerate().take(k) {
            let (b, row_counts) = (&mut self.boundaries[i], &mut self.boundary_rows[i]);
            let (from, from_rows) = (&base.boundaries[i], &base.boundary_rows[i]);
            if !(new.projected() && new.depth < part.depth) {
                b.clone_from(from);
                row_counts.clone_from(from_rows);
                continue;
            }
            let counts = &mut self.counts[i];
            b.start(from.first);
            row_counts.clear();
            for (y, &before) in (from.first..).zip(from_rows) {
                let cached = from.at(y);
                let Some(cover) = new.at(y).filter(|_| !cached.is_empty()) else {
                    row_counts.push(before);
                    b.push_row(cached);
                    continue;
                };
                runs.clear();
                runs.extend_from_slice(cached);
                subtract_from_all(runs, cover, scratch);
                let after = run_counts(maps, y, runs, w);
                occlude_row(counts, before, after);
                row_counts.push(after);
                b.push_row(runs);
            }
        }
        let rows = (&mut self.boundaries[k], &mut self.boundary_rows[k]);
        self.counts.push(kept_counts(&parts[..=k], k, maps, rows, runs, scratch));
        let rows = live_rows(&parts[..=k], h);
        self.union.start(rows.start);
        self.union_total = base.union_total;
        for y in rows {
            let cached = base.union.at(y);
            runs.clear();
            runs.extend_from_slice(cached);
            if let Some((a, b)) = new.at(y).map(|(a, b)| (a.max(0), b.min(w - 1))).filter(|(a, b)| a <= b) {
                add_outside(maps, y, (a, b), cached, &mut self.union_total);
                runs.push((a, b));
                merge(runs);
            }
            self.union.push_row(runs);
        }
    }

    /// The kept parts' counts, in part order.
    pub(crate) fn counts(&self) -> &[PartCounts] {
        &self.counts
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
                occlude_row(counts, before, after);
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

/// The counts of `parts[i]` with the other `parts` as occluders, its boundary runs (less the
/// nearer ones) and their counts kept row by row in `rows`.
fn kept_counts(
    parts: &[PartSpans],
    i: usize,
    maps: &FeatureMaps,
    (b, row_counts): (&mut Rows, &mut Vec<PartCounts>),
    runs: &mut Vec<(i32, i32)>,
    scratch: &mut Vec<(i32, i32)>,
) -> PartCounts {
    let w = maps.width() as i32;
    let p = &parts[i];
    let mut counts = p.inside(maps);
    let rows = p.rows();
    b.start(rows.start);
    row_counts.clear();
    for y in rows {
        counts.boundary_occluded += occluded_runs(parts, i, y, parts.len(), w, runs, scratch);
        let row = run_counts(maps, y, runs, w);
        counts.boundary += row.boundary;
        counts.boundary_matched += row.boundary_matched;
        counts.boundary_dist_sum += row.boundary_dist_sum;
        row_counts.push(row);
        b.push_row(runs);
    }
    counts
}

/// Moves a row's boundary pixels that a nearer part now hides (its counts `before`, and
/// `after` without them) from `counts`'s boundary to its occluded count.
fn occlude_row(counts: &mut PartCounts, before: PartCounts, after: PartCounts) {
    counts.boundary -= before.boundary - after.boundary;
    counts.boundary_occluded += before.boundary - after.boundary;
    counts.boundary_matched -= before.boundary_matched - after.boundary_matched;
    counts.boundary_dist_sum -= before.boundary_dist_sum - after.boundary_dist_sum;
}
