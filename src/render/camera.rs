//! An orbit camera: turns around a target point, zooms along its view ray, pans in the view plane.
//! The home view looks at the scan's front (bodyfuse's bodies face +Z) from slightly above.

use glam::camera::rh::proj::directx::perspective;
use glam::camera::rh::view::look_at_mat4;
use glam::{Mat4, Vec3};

/// Vertical field of view, in radians.
const FOV_Y: f32 = 35.0 * std::f32::consts::PI / 180.0;
/// Elevation of the home view, in radians.
const HOME_PITCH: f32 = 0.12;
/// The pitch limit that keeps the camera off the poles (where "up" is undefined).
const MAX_PITCH: f32 = 1.5;

/// A camera orbiting a target at a distance; angles are in radians, lengths in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// The point looked at and orbited around.
    pub target: Vec3,
    /// Distance from the target to the eye.
    pub distance: f32,
    /// Rotation about +Y; 0 looks from +Z towards -Z.
    pub yaw: f32,
    /// Elevation above the XZ plane.
    pub pitch: f32,
    /// Radius of the sphere the home view frames; sets the clip planes.
    pub radius: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        OrbitCamera::framing(Vec3::new(-0.5, 0.0, -0.5), Vec3::new(0.5, 2.0, 0.5))
    }
}

impl OrbitCamera {
    /// The home view of the box `min..max`: the whole box in view, seen from the front.
    pub fn framing(min: Vec3, max: Vec3) -> OrbitCamera {
        let radius = ((max - min).length() * 0.5).max(1e-3);
        OrbitCamera {
            target: (min + max) * 0.5,
            distance: radius / (FOV_Y * 0.5).sin() * 1.05,
            yaw: 0.0,
            pitch: HOME_PITCH,
            radius,
        }
    }

    /// Where the eye is.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + Vec3::new(sy * cp, sp, cy * cp) * self.distance
    }

    /// Turns the camera by screen-space drag amounts (radians per unit).
    pub fn rotate(&mut self, d_yaw: f32, d_pitch: f32) {
        self.yaw = (self.yaw + d_yaw).rem_euclid(std::f32::consts::TAU);
        self.pitch = (self.pitch + d_pitch).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Moves closer (`steps` > 0) or further away, by a fixed ratio per step.
    pub fn zoom(&mut self, steps: f32) {
        let min = self.radius * 0.02;
        let max = self.radius * 50.0;
        self.distance = (self.distance * (-steps * 0.1).exp()).clamp(min, max);
    }

    /// Slides the target in the view plane by fractions of the viewport height
    /// (`dx` to the right, `dy` up), so the scene follows the pointer.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let forward = (self.target - self.eye()).normalize();
        let right = forward.cross(Vec3::Y).normalize();
        let up = right.cross(forward);
        let span = 2.0 * self.distance * (FOV_Y * 0.5).tan();
        self.target -= (right * dx + up * dy) * span;
    }

    /// Projection times view for a target of `aspect` = width / height (depth 0..1, as wgpu).
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let near = (self.distance - self.radius * 2.0).max(self.distance * 0.01);
        let far = self.distance + self.radius * 4.0;
        let proj = perspective(FOV_Y, aspect.max(1e-3), near, far);
        let view = look_at_mat4(self.eye(), self.target, Vec3::Y);
        proj * view
    }
}
