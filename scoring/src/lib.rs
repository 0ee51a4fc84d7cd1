//! ww-scoring: per-frame scoring maps and the particle scorers (row intervals with prefix sums and a distance transform, and the per-pixel reference). Not implemented yet: issue 5.
