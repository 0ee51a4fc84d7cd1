//! What the page needs to know about the booth: where each camera is and how it projects, the
//! key expressions to subscribe to, and the shipped plugins it can switch to.

use glam::DMat4;
use serde::Serialize;
use ww_model::body::JOINT_NAMES;
use ww_model::config::Booth;
use ww_model::keys::Keys;

/// Version of the `booth.json` document.
pub const BOOTH_VIEW_VERSION: u16 = 1;

/// The booth as the page sees it (`/booth.json`).
#[derive(Debug, Clone, Serialize)]
pub struct BoothView {
    /// Schema version.
    pub version: u16,
    /// The router's REST plugin as the browser reaches it, e.g. `http://127.0.0.1:8000`.
    pub rest_url: String,
    /// The key prefix.
    pub prefix: String,
    /// The binary payloads' version (feature images).
    pub wire_version: u16,
    /// What to subscribe to and how to tell the samples apart.
    pub streams: Streams,
    /// Cameras in booth-file order.
    pub cameras: Vec<CameraView>,
    /// Plugins the page offers to switch to (served at `/plugins/{name}.wasm`).
    pub plugins: Vec<String>,
    /// Joint names of `ww/pose` (`joints_m`) and `ww/sim/truth` (`joints_mm`).
    pub joints: Vec<&'static str>,
    /// Joint pairs drawn as bones.
    pub bones: Vec<[&'static str; 2]>,
}

/// Key expressions: four subscriptions cover everything the page shows.
#[derive(Debug, Clone, Serialize)]
pub struct Streams {
    /// Subscriptions (server-sent event streams) to open.
    pub subscribe: Vec<String>,
    /// `ww/hands`.
    pub hands: String,
    /// `ww/head`.
    pub head: String,
    /// `ww/pose`.
    pub pose: String,
    /// `ww/tracker/status`.
    pub status: String,
    /// `ww/sim/truth`.
    pub truth: String,
}

/// One camera as the page draws it.
#[derive(Debug, Clone, Serialize)]
pub struct CameraView {
    /// Camera id.
    pub name: String,
    /// Undistorted (working) image size, pixels: the feature images' size.
    pub width_px: u32,
    /// Undistorted image height, pixels.
    pub height_px: u32,
    /// `K [R | T]`, rows: homogeneous undistorted pixel from a world point in mm.
    pub pixel_from_world: [[f64; 4]; 3],
    /// Camera centre, world mm.
    pub position_mm: [f64; 3],
    /// Its preview's key.
    pub preview: String,
    /// Its feature images' key.
    pub feature: String,
    /// Its plugin queryable (a query with wasm bytes swaps the plugin).
    pub plugin: String,
}

/// The bones of the upper body, by joint name.
const BONES: [[&str; 2]; 9] = [
    ["head", "neck"],
    ["neck", "left_shoulder"],
    ["left_shoulder", "left_elbow"],
    ["left_elbow", "left_wrist"],
    ["left_wrist", "left_palm"],
    ["neck", "right_shoulder"],
    ["right_shoulder", "right_elbow"],
    ["right_elbow", "right_wrist"],
    ["right_wrist", "right_palm"],
];

impl BoothView {
    /// The view of `booth` under `keys`, reached through `rest_url`; no plugins until the
    /// [`crate::Viewer`] that serves it fills them in.
    pub fn of(booth: &Booth, keys: &Keys, rest_url: &str) -> Self {
        let cameras = booth
            .cameras()
            .iter()
            .map(|camera| {
                let pinhole = booth.pinhole(camera);
                // K [R | T] is the top three rows of [K 0; 0 1] camera_from_world.
                let p = DMat4::from_mat3(pinhole.k()) * pinhole.camera_from_world();
                let rows = [0, 1, 2].map(|r| p.row(r).to_array());
                CameraView {
                    name: camera.name.clone(),
                    width_px: pinhole.width_px,
                    height_px: pinhole.height_px,
                    pixel_from_world: rows,
                    position_mm: camera.centre_in_world_mm().to_array(),
                    preview: keys.cam_preview(&camera.name),
                    feature: keys.cam_feature(&camera.name),
                    plugin: keys.cam_plugin(&camera.name),
                }
            })
            .collect();
        Self {
            version: BOOTH_VIEW_VERSION,
            rest_url: rest_url.trim_end_matches('/').to_owned(),
            prefix: keys.prefix().to_owned(),
            wire_version: ww_model::wire::WIRE_VERSION,
            streams: Streams {
                subscribe: vec![
                    keys.tracker_outputs(),
                    keys.status_and_truth(),
                    keys.cam_preview_all(),
                    keys.cam_feature_all(),
                ],
                hands: keys.hands(),
                head: keys.head(),
                pose: keys.pose(),
                status: keys.tracker_status(),
                truth: keys.sim_truth(),
            },
            cameras,
            plugins: Vec::new(),
            joints: JOINT_NAMES.to_vec(),
            bones: BONES.to_vec(),
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use glam::DVec3;
    use zenoh::key_expr::KeyExpr;

    use super::*;

    fn booth() -> Booth {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/booth.toml");
        Booth::load(&path).unwrap()
    }

    #[test]
    fn the_projection_matrix_projects_as_the_pinhole_camera() {
        let booth = booth();
        let view = BoothView::of(&booth, &Keys::default(), "http://127.0.0.1:8000/");
        assert_eq!(view.rest_url, "http://127.0.0.1:8000");
        assert_eq!(view.cameras.len(), booth.cameras().len());
        for (camera, cv) in booth.cameras().iter().zip(&view.cameras) {
            let pinhole = booth.pinhole(camera);
            for p in
                [DVec3::new(0.0, 1500.0, 1000.0), DVec3::new(-400.0, 900.0, 700.0), DVec3::new(300.0, 1700.0, 1300.0)]
            {
                let h: Vec<f64> =
                    cv.pixel_from_world.iter().map(|r| r[0] * p.x + r[1] * p.y + r[2] * p.z + r[3]).collect();
                let want = pinhole.project_world_to_pixel(p);
                assert!(h[2] > 0.0, "{} sees {p} in front", cv.name);
                assert!((h[0] / h[2] - want.x).abs() < 1e-6 && (h[1] / h[2] - want.y).abs() < 1e-6, "{}", cv.name);
            }
            // The centre projects to nothing: it is where every ray starts.
            let c = DVec3::from_array(cv.position_mm);
            assert!(pinhole.camera_point(c).length() < 1e-6, "{} centre {c}", cv.name);
        }
    }

    #[test]
    fn the_subscriptions_cover_what_the_page_shows_and_not_the_raw_frames() {
        let booth = booth();
        for keys in [Keys::default(), Keys::new("lab/booth1").unwrap()] {
            let view = BoothView::of(&booth, &keys, "http://127.0.0.1:8000");
            let subs: Vec<KeyExpr> = view.streams.subscribe.iter().map(|s| KeyExpr::new(s.clone()).unwrap()).collect();
            let covered = |key: &str| {
                let k = KeyExpr::new(key.to_owned()).unwrap();
                subs.iter().filter(|s| s.intersects(&k)).count()
            };
            let s = &view.streams;
            for key in [&s.hands, &s.head, &s.pose, &s.status, &s.truth] {
                assert_eq!(covered(key), 1, "{key}");
            }
            for cam in &view.cameras {
                assert_eq!(covered(&cam.preview), 1, "{}", cam.preview);
                assert_eq!(covered(&cam.feature), 1, "{}", cam.feature);
                for heavy in [keys.cam_raw(&cam.name), keys.cam_score(&cam.name), keys.cam_status(&cam.name)] {
                    assert_eq!(covered(&heavy), 0, "{heavy} is not streamed to the page");
                }
            }
        }
    }

    #[test]
    fn bones_join_known_joints() {
        for [a, b] in BONES {
            assert!(JOINT_NAMES.contains(&a) && JOINT_NAMES.contains(&b), "{a}-{b}");
        }
    }
}
