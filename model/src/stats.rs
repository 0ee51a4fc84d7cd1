//! Order statistics shared by the tracker's status, the demo, the benchmarks and the evaluation.

/// The `qs` quantiles (0 to 1) of `samples`, nearest rank (`round((n - 1) q)`), sorted once;
/// zeros when there are no samples.
pub fn quantiles<const N: usize>(samples: impl IntoIterator<Item = f64>, qs: [f64; N]) -> [f64; N] {
    let mut v: Vec<f64> = samples.into_iter().collect();
    v.sort_by(f64::total_cmp);
    qs.map(|q| v.get(((v.len() as f64 - 1.0) * q).round() as usize).copied().unwrap_or(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_quantiles() {
        let samples = [5.0, 1.0, 4.0, 2.0, 3.0];
        assert_eq!(quantiles(samples, [0.0, 0.5, 0.9, 1.0]), [1.0, 3.0, 5.0, 5.0]);
        assert_eq!(quantiles((1..=100).map(f64::from), [0.5, 0.99]), [51.0, 99.0]);
        assert_eq!(quantiles(std::iter::empty(), [0.5]), [0.0]);
    }
}
