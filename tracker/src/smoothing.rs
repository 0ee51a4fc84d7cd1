//! The One Euro filter (Casiez, Roussel and Vogel, 2012) for the points apps read: little lag
//! when moving fast, little jitter when still. The raw estimate is published beside it.

use glam::DVec3;

/// One Euro filter of a 3D point.
#[derive(Debug, Clone)]
pub struct OneEuro {
    min_cutoff_hz: f64,
    beta: f64,
    derivative_cutoff_hz: f64,
    last: Option<(f64, DVec3, DVec3)>,
}

fn alpha(cutoff_hz: f64, dt: f64) -> f64 {
    let tau = 1.0 / (std::f64::consts::TAU * cutoff_hz);
    1.0 / (1.0 + tau / dt)
}

impl OneEuro {
    /// A filter with a minimum cutoff (Hz) and a speed coefficient (per mm/s).
    pub fn new(min_cutoff_hz: f64, beta: f64) -> Self {
        Self { min_cutoff_hz, beta, derivative_cutoff_hz: 1.0, last: None }
    }

    /// Filters the point `x` seen at time `t_s`.
    pub fn filter(&mut self, t_s: f64, x: DVec3) -> DVec3 {
        let Some((t0, x0, dx0)) = self.last else {
            self.last = Some((t_s, x, DVec3::ZERO));
            return x;
        };
        let dt = (t_s - t0).max(1e-4);
        let dx = (x - x0) / dt;
        let dx = dx0.lerp(dx, alpha(self.derivative_cutoff_hz, dt));
        let cutoff = self.min_cutoff_hz + self.beta * dx.length();
        let y = x0.lerp(x, alpha(cutoff, dt));
        self.last = Some((t_s, y, dx));
        y
    }

    /// Forgets the history (after a lost track).
    pub fn reset(&mut self) {
        self.last = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smooths_jitter_and_follows_motion() {
        let mut f = OneEuro::new(1.5, 0.02);
        let mut rng = ww_model::rng::Rng::new(1);
        let (mut raw_dev, mut out_dev) = (0.0, 0.0);
        for k in 0..300 {
            let t = f64::from(k) / 30.0;
            let noisy = DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 10.0;
            let y = f.filter(t, noisy);
            if k > 30 {
                raw_dev += noisy.length();
                out_dev += y.length();
            }
        }
        // The jitter itself raises the cutoff above the 1.5 Hz floor (beta times its speed), so
        // it is damped, not removed: the bounds say "clearly smoothed" and "not frozen".
        assert!(out_dev < 0.65 * raw_dev && out_dev > 0.2 * raw_dev, "jitter is reduced: {out_dev} vs {raw_dev}");
        let mut g = OneEuro::new(1.5, 0.02);
        let mut y = DVec3::ZERO;
        for k in 0..60 {
            // 1 m/s motion: the output lags by little.
            let t = f64::from(k) / 30.0;
            y = g.filter(t, DVec3::new(1000.0 * t, 0.0, 0.0));
        }
        assert!((1000.0 * 59.0 / 30.0 - y.x).abs() < 60.0, "{}", y.x);
    }
}
