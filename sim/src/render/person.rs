//! The person as shapes: head with hair and nose, neck, chest, abdomen, pelvis, shoulder line,
//! tapered arms and legs, hands and feet, in clothing colours. Richer than the tracker's six
//! ellipsoids on purpose.

use glam::{DMat3, DQuat, DVec3};

use super::shapes::{EllipsoidShape, RoundCone, Shape};
use crate::scenario::SubjectSpec;
use crate::subject::{Skeleton, SubjectDims};

/// Shoes are not in the scenario: dark grey.
const SHOES_RGB: [u8; 3] = [38, 36, 36];

/// A shape with its colour and a bounding sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Primitive {
    /// Geometry.
    pub shape: Shape,
    /// Reflectance per channel, 0 to 1.
    pub albedo: DVec3,
    /// Bounding sphere centre, mm.
    pub bound_centre: DVec3,
    /// Bounding sphere radius, mm.
    pub bound_radius: f64,
}

impl Primitive {
    fn new(shape: Shape, rgb: [u8; 3]) -> Self {
        let (bound_centre, bound_radius) = shape.bound();
        Self { shape, albedo: albedo(rgb), bound_centre, bound_radius }
    }
}

/// An sRGB-ish colour as reflectance.
pub fn albedo(rgb: [u8; 3]) -> DVec3 {
    DVec3::new(f64::from(rgb[0]), f64::from(rgb[1]), f64::from(rgb[2])) / 255.0
}

/// Builds the person's shapes for one skeleton into `out` (cleared first).
pub fn build(skeleton: &Skeleton, dims: &SubjectDims, colours: &SubjectSpec, out: &mut Vec<Primitive>) {
    out.clear();
    let h = dims.height_mm;
    let j = &skeleton.joints;
    let (skin, shirt, trousers, hair) = (colours.skin_rgb, colours.shirt_rgb, colours.trousers_rgb, colours.hair_rgb);
    let cone = |a: DVec3, b: DVec3, ra: f64, rb: f64| Shape::RoundCone(RoundCone::new(a, b, ra, rb));
    let ell = |c: DVec3, semi: DVec3, r: DQuat| EllipsoidShape::new(c, semi, r);

    // Head, hair (open at the face), nose.
    let head_semi = DVec3::new(0.044 * h, 0.5 * dims.head_mm, 0.056 * h);
    let hr = skeleton.head_rotation;
    out.push(Primitive::new(Shape::Ellipsoid(ell(j.head, head_semi, hr)), skin));
    let hair_centre = j.head + hr * DVec3::new(0.0, 0.006 * h, 0.006 * h);
    out.push(Primitive::new(
        Shape::Cap {
            ellipsoid: ell(hair_centre, head_semi * DVec3::new(1.07, 1.05, 1.07), hr),
            y_min: 0.15,
            z_min: 0.35,
        },
        hair,
    ));
    let nose = j.head + hr * DVec3::new(0.0, -0.15 * head_semi.y, -0.93 * head_semi.z);
    out.push(Primitive::new(Shape::Ellipsoid(ell(nose, DVec3::new(0.008, 0.014, 0.012) * h, hr)), skin));

    // Neck, up into the head.
    let head_dir = hr * DVec3::Y;
    out.push(Primitive::new(cone(j.neck, j.head - head_dir * (0.55 * head_semi.y), 0.034 * h, 0.03 * h), skin));

    // Torso: chest, abdomen, pelvis along the torso axis; a rounded shoulder line.
    let tr = skeleton.torso_rotation;
    let axis = (j.neck - skeleton.pelvis).normalize_or(DVec3::Y);
    out.push(Primitive::new(
        Shape::Ellipsoid(ell(j.neck - axis * (0.095 * h), DVec3::new(0.1, 0.105, 0.066) * h, tr)),
        shirt,
    ));
    out.push(Primitive::new(
        Shape::Ellipsoid(ell(j.neck - axis * (0.2 * h), DVec3::new(0.088, 0.08, 0.06) * h, tr)),
        shirt,
    ));
    out.push(Primitive::new(
        Shape::Ellipsoid(ell(skeleton.pelvis + axis * (0.012 * h), DVec3::new(0.1, 0.066, 0.066) * h, tr)),
        trousers,
    ));
    out.push(Primitive::new(cone(j.left_shoulder, j.right_shoulder, 0.041 * h, 0.041 * h), shirt));

    // Arms: shirt sleeves over the upper arms, bare forearms, flat hands.
    for i in 0..2 {
        let (s, e, w) = if i == 0 {
            (j.left_shoulder, j.left_elbow, j.left_wrist)
        } else {
            (j.right_shoulder, j.right_elbow, j.right_wrist)
        };
        out.push(Primitive::new(cone(s, e, 0.03 * h, 0.023 * h), shirt));
        out.push(Primitive::new(cone(e, w, 0.022 * h, 0.016 * h), skin));
        let fore = skeleton.fore_dirs[i];
        let frame = basis(fore, skeleton.palm_normals[i]);
        let hand_centre = w + fore * (0.5 * dims.hand_mm);
        out.push(Primitive::new(
            Shape::Ellipsoid(ell(hand_centre, DVec3::new(0.5 * dims.hand_mm, 0.026 * h, 0.011 * h), frame)),
            skin,
        ));
    }

    // Legs and shoes.
    let yaw = DQuat::from_rotation_arc(DVec3::NEG_Z, skeleton.forward);
    for i in 0..2 {
        out.push(Primitive::new(cone(skeleton.hips[i], skeleton.knees[i], 0.056 * h, 0.037 * h), trousers));
        out.push(Primitive::new(cone(skeleton.knees[i], skeleton.ankles[i], 0.035 * h, 0.024 * h), trousers));
        let foot = skeleton.ankles[i] + skeleton.forward * (0.045 * h) - DVec3::new(0.0, 0.45 * dims.ankle_mm, 0.0);
        out.push(Primitive::new(Shape::Ellipsoid(ell(foot, DVec3::new(0.03, 0.022, 0.07) * h, yaw)), SHOES_RGB));
    }
}

/// Rotation whose local x is `x` and local z is as close to `z` as orthogonality allows.
fn basis(x: DVec3, z: DVec3) -> DQuat {
    let x = x.normalize();
    let z = (z - x * z.dot(x)).normalize_or(x.any_orthonormal_vector());
    let y = z.cross(x);
    DQuat::from_mat3(&DMat3::from_cols(x, y, z)).normalize()
}
