//! ww-sim: the synthetic booth (scenarios, a ray-cast person through the full Tsai model, ground truth). Not implemented yet: issue 3.
