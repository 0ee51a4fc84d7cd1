//! The static booth: floor, ceiling, walls with texture, the projection screen and the red
//! calibration dots (appendix B), all inside a box around the calibration frame.

use glam::DVec3;

/// Inside of the booth, mm.
pub const BOOTH_MIN_MM: DVec3 = DVec3::new(-1500.0, 0.0, -500.0);
/// Inside of the booth, mm.
pub const BOOTH_MAX_MM: DVec3 = DVec3::new(1500.0, 2700.0, 2800.0);
/// The screen panel, in the plane z = SCREEN_Z_MM just behind the ceiling camera.
const SCREEN_Z_MM: f64 = -320.0;
const SCREEN_X_MM: (f64, f64) = (-1100.0, 1100.0);
const SCREEN_Y_MM: (f64, f64) = (450.0, 2150.0);
/// Calibration dots are CD-sized.
pub const DOT_RADIUS_MM: f64 = 60.0;

/// Where a ray meets the booth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticHit {
    /// Ray parameter, mm.
    pub t: f64,
    /// The point, mm.
    pub point: DVec3,
    /// Surface normal toward the ray's side.
    pub normal: DVec3,
    /// Reflectance.
    pub albedo: DVec3,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Surface {
    Floor,
    Ceiling,
    WallNegX,
    WallPosX,
    BackWall,
    FrontWall,
    Screen,
}

/// Dot rows (y) on all three walls, dot columns (z) on the side walls and (x) on the back wall.
const DOT_Y_MM: [f64; 3] = [500.0, 1200.0, 1900.0];
const DOT_Z_MM: [f64; 3] = [700.0, 1400.0, 2100.0];
const DOT_X_MM: [f64; 3] = [-1000.0, 0.0, 1000.0];

/// The calibration dots' centres (on both side walls and the back wall).
pub fn calibration_dots() -> Vec<DVec3> {
    let mut dots = Vec::new();
    for y in DOT_Y_MM {
        for z in DOT_Z_MM {
            dots.push(DVec3::new(BOOTH_MIN_MM.x, y, z));
            dots.push(DVec3::new(BOOTH_MAX_MM.x, y, z));
        }
        for x in DOT_X_MM {
            dots.push(DVec3::new(x, y, BOOTH_MAX_MM.z));
        }
    }
    dots
}

fn on_dot(surface: Surface, p: DVec3) -> bool {
    let near = |a: f64, b: f64, ca: &[f64; 3], cb: &[f64; 3]| {
        ca.iter().any(|&u| cb.iter().any(|&v| (a - u).hypot(b - v) < DOT_RADIUS_MM))
    };
    match surface {
        Surface::WallNegX | Surface::WallPosX => near(p.y, p.z, &DOT_Y_MM, &DOT_Z_MM),
        Surface::BackWall => near(p.x, p.y, &DOT_X_MM, &DOT_Y_MM),
        _ => false,
    }
}

/// Traces a ray from inside the booth to the first static surface.
pub fn trace(o: DVec3, d: DVec3) -> Option<StaticHit> {
    let mut best: Option<(f64, Surface)> = None;
    let mut consider = |t: f64, s: Surface| {
        if t > 1e-6 && best.is_none_or(|(bt, _)| t < bt) {
            best = Some((t, s));
        }
    };
    let planes = [
        (1usize, BOOTH_MIN_MM.y, Surface::Floor),
        (1, BOOTH_MAX_MM.y, Surface::Ceiling),
        (0, BOOTH_MIN_MM.x, Surface::WallNegX),
        (0, BOOTH_MAX_MM.x, Surface::WallPosX),
        (2, BOOTH_MAX_MM.z, Surface::BackWall),
        (2, BOOTH_MIN_MM.z, Surface::FrontWall),
    ];
    for (axis, at, s) in planes {
        let dv = d[axis];
        if dv.abs() > 1e-12 {
            consider((at - o[axis]) / dv, s);
        }
    }
    if d.z.abs() > 1e-12 {
        let t = (SCREEN_Z_MM - o.z) / d.z;
        let p = o + d * t;
        if (SCREEN_X_MM.0..=SCREEN_X_MM.1).contains(&p.x) && (SCREEN_Y_MM.0..=SCREEN_Y_MM.1).contains(&p.y) {
            consider(t, Surface::Screen);
        }
    }
    let (t, surface) = best?;
    let point = o + d * t;
    let normal = match surface {
        Surface::Floor => DVec3::Y,
        Surface::Ceiling => DVec3::NEG_Y,
        Surface::WallNegX => DVec3::X,
        Surface::WallPosX => DVec3::NEG_X,
        Surface::BackWall => DVec3::NEG_Z,
        Surface::FrontWall => DVec3::Z,
        Surface::Screen => {
            if d.z < 0.0 {
                DVec3::Z
            } else {
                DVec3::NEG_Z
            }
        }
    };
    Some(StaticHit { t, point, normal, albedo: albedo_at(surface, point, normal) })
}

fn albedo_at(surface: Surface, p: DVec3, normal: DVec3) -> DVec3 {
    let rgb = |r: f64, g: f64, b: f64| DVec3::new(r, g, b) / 255.0;
    if on_dot(surface, p) {
        return rgb(200.0, 30.0, 35.0);
    }
    match surface {
        Surface::Floor => {
            // Carpet tiles of 600 mm with a fine weave.
            let tile = hash2((p.x / 600.0).floor(), (p.z / 600.0).floor());
            let seam = ((p.x / 600.0).fract().abs() < 0.01) || ((p.z / 600.0).fract().abs() < 0.01);
            let weave = value_noise(p.x / 25.0, p.z / 25.0);
            let v = if seam { 0.75 } else { 0.92 + 0.08 * tile + 0.08 * weave };
            rgb(118.0, 114.0, 108.0) * v
        }
        Surface::Ceiling => rgb(214.0, 214.0, 208.0) * (0.96 + 0.04 * value_noise(p.x / 200.0, p.z / 200.0)),
        Surface::WallNegX | Surface::WallPosX => {
            let n = 0.6 * value_noise(p.y / 300.0, p.z / 300.0) + 0.4 * value_noise(p.y / 40.0, p.z / 40.0);
            rgb(196.0, 186.0, 164.0) * (0.9 + 0.12 * n)
        }
        Surface::BackWall => {
            // A curtain: vertical folds and some weave.
            let folds = 0.5 + 0.5 * (p.x / 90.0).sin();
            rgb(140.0, 150.0, 162.0) * (0.86 + 0.12 * folds + 0.04 * value_noise(p.x / 30.0, p.y / 30.0))
        }
        Surface::FrontWall => rgb(62.0, 62.0, 66.0),
        Surface::Screen => {
            if normal.z > 0.0 {
                // The projected scene: a soft vertical gradient.
                let u = ((p.y - SCREEN_Y_MM.0) / (SCREEN_Y_MM.1 - SCREEN_Y_MM.0)).clamp(0.0, 1.0);
                rgb(150.0 + 80.0 * u, 170.0 + 70.0 * u, 220.0)
            } else {
                rgb(48.0, 48.0, 50.0)
            }
        }
    }
}

/// A hash of a lattice point to `[0, 1)`.
fn hash2(x: f64, y: f64) -> f64 {
    let (xi, yi) = (x as i64 as u64, y as i64 as u64);
    let mut h = xi.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ yi.wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    h ^= h >> 29;
    h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h ^= h >> 32;
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// Smooth value noise in `[0, 1)`.
fn value_noise(x: f64, y: f64) -> f64 {
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (sx, sy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
    let a = hash2(x0, y0) + (hash2(x0 + 1.0, y0) - hash2(x0, y0)) * sx;
    let b = hash2(x0, y0 + 1.0) + (hash2(x0 + 1.0, y0 + 1.0) - hash2(x0, y0 + 1.0)) * sx;
    a + (b - a) * sy
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_from_inside_always_hit_something() {
        let o = DVec3::new(0.0, 1500.0, 1000.0);
        let mut rng = ww_model::rng::Rng::new(2);
        for _ in 0..1000 {
            let d = DVec3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
            let hit = trace(o, d).expect("the booth is closed");
            assert!(hit.normal.dot(d) < 0.0);
            assert!(hit.point.cmpge(BOOTH_MIN_MM - 1e-6).all() && hit.point.cmple(BOOTH_MAX_MM + 1e-6).all());
        }
    }

    #[test]
    fn dots_are_red_and_walls_are_not() {
        let o = DVec3::new(0.0, 1200.0, 1400.0);
        let dot = trace(o, DVec3::NEG_X).unwrap();
        assert!(dot.albedo.x > 0.7 && dot.albedo.y < 0.2, "{}", dot.albedo);
        let wall = trace(o, (DVec3::new(-1500.0, 1550.0, 1400.0) - o).normalize()).unwrap();
        assert!(wall.albedo.y > 0.5);
    }
}
