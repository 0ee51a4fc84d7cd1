//! `ww camera ...`: the camera model from the command line.

use std::process::ExitCode;

use anyhow::Context;
use clap::Subcommand;
use glam::{DVec2, DVec3};
use ww_model::camera::{CameraSummary, Ray, UP_REFERENCE_MM, triangulate};

use super::args::{self, BoothArg};

#[derive(Debug, Subcommand)]
pub enum CameraCommand {
    /// Project a world point (mm) to a distorted pixel; prints `column row`.
    Project {
        /// Camera name from the booth file.
        #[arg(long)]
        camera: String,
        /// World point in mm.
        #[arg(long, value_name = "X,Y,Z", value_parser = args::point3, allow_hyphen_values = true)]
        point: [f64; 3],
        #[command(flatten)]
        booth: BoothArg,
    },
    /// Cast the world ray through a distorted pixel; prints origin (mm) and unit direction.
    Ray {
        /// Camera name from the booth file.
        #[arg(long)]
        camera: String,
        /// Pixel column and row.
        #[arg(long, value_name = "U,V", value_parser = args::pixel, allow_hyphen_values = true)]
        pixel: [f64; 2],
        #[command(flatten)]
        booth: BoothArg,
    },
    /// Triangulate a world point (mm) from its pixels in two or more cameras.
    Triangulate {
        /// `NAME:U,V`, once per camera (at least two).
        #[arg(long = "pixel", value_name = "NAME:U,V", value_parser = args::named_pixel, required = true, allow_hyphen_values = true)]
        pixels: Vec<(String, [f64; 2])>,
        #[command(flatten)]
        booth: BoothArg,
    },
    /// Validate a booth file; print each camera's centre, field of view and where world up
    /// points in its image.
    Check {
        #[command(flatten)]
        booth: BoothArg,
    },
}

impl CameraCommand {
    pub fn run(self) -> anyhow::Result<ExitCode> {
        match self {
            CameraCommand::Project { camera, point, booth } => {
                let booth = booth.load()?;
                let cam = booth.camera(&camera)?;
                let p = DVec3::from_array(point);
                let px = cam.project_world_to_pixel(p);
                outln!("{:.6} {:.6}", px.x, px.y);
                if !cam.is_in_front(p) {
                    eprintln!("warning: the point is behind camera {camera}; the pixel is its mirror image");
                }
            }
            CameraCommand::Ray { camera, pixel, booth } => {
                let booth = booth.load()?;
                let cam = booth.camera(&camera)?;
                let ray = cam.ray_through_pixel(DVec2::from_array(pixel));
                let (o, d) = (ray.origin, ray.direction);
                outln!("origin_mm {:.6} {:.6} {:.6}", o.x, o.y, o.z);
                outln!("direction {:.9} {:.9} {:.9}", d.x, d.y, d.z);
            }
            CameraCommand::Triangulate { pixels, booth } => {
                let booth = booth.load()?;
                let rays = pixels
                    .iter()
                    .map(|(name, uv)| Ok(booth.camera(name)?.ray_through_pixel(DVec2::from_array(*uv))))
                    .collect::<anyhow::Result<Vec<Ray>>>()?;
                let p = triangulate(&rays).context("cannot triangulate these pixels")?;
                outln!("{:.6} {:.6} {:.6}", p.x, p.y, p.z);
                let worst = rays.iter().map(|r| r.distance_to(p)).fold(0.0, f64::max);
                eprintln!("largest ray distance {worst:.3} mm");
            }
            CameraCommand::Check { booth } => {
                let booth = booth.load()?;
                outln!("{}: {} cameras, valid", booth.source.display(), booth.cameras().len());
                for cam in booth.cameras() {
                    let s = CameraSummary::of(cam);
                    let c = s.centre_mm;
                    outln!("{}:", cam.name);
                    outln!("  centre_mm       {:.3} {:.3} {:.3}", c.x, c.y, c.z);
                    outln!(
                        "  fov_deg         {:.1} x {:.1} (pinhole), {:.1} x {:.1} (through the lens)",
                        s.fov_pinhole_deg.0,
                        s.fov_pinhole_deg.1,
                        s.fov_lens_deg.0,
                        s.fov_lens_deg.1
                    );
                    let u = s.up_px_per_100mm;
                    outln!(
                        "  world up        {} ({:+.1} columns, {:+.1} rows per 100 mm at {:.0},{:.0},{:.0})",
                        s.up_direction(cam),
                        u.x,
                        u.y,
                        UP_REFERENCE_MM.x,
                        UP_REFERENCE_MM.y,
                        UP_REFERENCE_MM.z
                    );
                    if !s.sees_reference {
                        outln!("  warning: this camera does not see a standing user's head at the booth centre");
                    }
                }
            }
        }
        Ok(ExitCode::SUCCESS)
    }
}
