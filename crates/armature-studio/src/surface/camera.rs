//! The orbit camera of the 3-D view: a target, yaw, pitch and distance.
//!
//! The same camera projects for the GPU ([`OrbitCamera::view_proj`], depth
//! in `[0, 1]` as wgpu wants) and on the CPU ([`OrbitCamera::project`]:
//! world point → egui point in the view's rectangle), so control points drawn
//! and picked on the CPU sit exactly over the rendered surface.

use glam::{DVec3, Mat4, Vec3};

/// An orbit camera looking at `target` from `distance` away.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    /// The point looked at (and orbited about).
    pub target: DVec3,
    /// Angle about the world y axis, radians.
    pub yaw: f64,
    /// Elevation above the xz plane, radians, within ±89°.
    pub pitch: f64,
    /// Distance from the eye to the target, positive.
    pub distance: f64,
    /// Vertical field of view, radians.
    pub fov_y: f64,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self { target: DVec3::ZERO, yaw: 0.7, pitch: 0.5, distance: 5.0, fov_y: 0.8 }
    }
}

const PITCH_LIMIT: f64 = 89.0 * std::f64::consts::PI / 180.0;

impl OrbitCamera {
    /// A camera framing a sphere of `radius` about `center`.
    #[must_use]
    pub fn framing(center: DVec3, radius: f64) -> Self {
        let mut c = Self { target: center, ..Self::default() };
        let r = if radius.is_finite() && radius > 1e-9 { radius } else { 1.0 };
        c.distance = r / (0.5 * c.fov_y).sin() * 1.1;
        c
    }

    /// Unit vector from the eye towards the target.
    #[must_use]
    pub fn forward(&self) -> DVec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        -DVec3::new(cp * sy, sp, cp * cy)
    }

    /// The eye position.
    #[must_use]
    pub fn eye(&self) -> DVec3 {
        self.target - self.forward() * self.distance
    }

    /// `(right, up)`: the view plane's unit axes in world space.
    #[must_use]
    pub fn right_up(&self) -> (DVec3, DVec3) {
        let f = self.forward();
        let right = f.cross(DVec3::Y).normalize();
        (right, right.cross(f))
    }

    /// Distances of the near and far planes.
    #[must_use]
    pub fn near_far(&self) -> (f64, f64) {
        (self.distance * 0.01, self.distance * 100.0)
    }

    /// World → clip for an `aspect` (width / height) view, depth in `[0, 1]`.
    #[must_use]
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let (near, far) = self.near_far();
        let view = Mat4::look_at_rh(
            self.eye().as_vec3(),
            self.target.as_vec3(),
            self.right_up().1.as_vec3(),
        );
        let proj =
            Mat4::perspective_rh(self.fov_y as f32, aspect.max(1e-3), near as f32, far as f32);
        proj * view
    }

    /// World units per egui point at view depth `depth` in a view
    /// `height` points tall.
    #[must_use]
    pub fn units_per_point(&self, depth: f64, height: f32) -> f64 {
        2.0 * depth * (0.5 * self.fov_y).tan() / f64::from(height.max(1.0))
    }

    /// Depth of `p` along the view direction (positive in front of the eye).
    #[must_use]
    pub fn depth(&self, p: DVec3) -> f64 {
        (p - self.eye()).dot(self.forward())
    }

    /// The point in `rect` (egui points) where `p` appears, `None` behind the
    /// eye or closer than the near plane.
    #[must_use]
    pub fn project(&self, p: DVec3, rect: egui::Rect) -> Option<egui::Pos2> {
        let depth = self.depth(p);
        if !(depth > self.near_far().0) {
            return None;
        }
        let (right, up) = self.right_up();
        let rel = p - self.eye();
        let scale = self.units_per_point(depth, rect.height());
        let x = rel.dot(right) / scale;
        let y = rel.dot(up) / scale;
        let c = rect.center();
        Some(egui::pos2(c.x + x as f32, c.y - y as f32))
    }

    /// The world displacement in the view plane at `depth` that moves a point
    /// by `delta` egui points on screen.
    #[must_use]
    pub fn screen_to_world_delta(&self, delta: egui::Vec2, depth: f64, height: f32) -> DVec3 {
        let (right, up) = self.right_up();
        let s = self.units_per_point(depth, height);
        (right * f64::from(delta.x) - up * f64::from(delta.y)) * s
    }

    /// Orbits by a drag of `delta` points (0.01 rad per point).
    pub fn orbit(&mut self, delta: egui::Vec2) {
        self.yaw -= f64::from(delta.x) * 0.01;
        self.pitch = (self.pitch + f64::from(delta.y) * 0.01).clamp(-PITCH_LIMIT, PITCH_LIMIT);
    }

    /// Pans so that the target follows a drag of `delta` points.
    pub fn pan(&mut self, delta: egui::Vec2, height: f32) {
        self.target -= self.screen_to_world_delta(delta, self.distance, height);
    }

    /// Zooms by `factor` (< 1 closer) towards the world point under
    /// `toward` (egui point in `rect`), keeping that point under the cursor.
    pub fn zoom(&mut self, factor: f64, toward: Option<egui::Pos2>, rect: egui::Rect) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let new_distance = (self.distance * factor).clamp(1e-3, 1e6);
        if let Some(pos) = toward {
            // The point on the target's view plane under the cursor stays put.
            let off = pos - rect.center();
            let before = self.screen_to_world_delta(off, self.distance, rect.height());
            let after = before * (new_distance / self.distance);
            self.target += before - after;
        }
        self.distance = new_distance;
    }

    /// The camera as `f32` values for the shader: eye position.
    #[must_use]
    pub fn eye_f32(&self) -> Vec3 {
        self.eye().as_vec3()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_projection_agrees_with_the_gpu_matrix() {
        let cam = OrbitCamera { target: DVec3::new(0.3, -0.2, 0.1), ..OrbitCamera::default() };
        let rect = egui::Rect::from_min_size(egui::pos2(10.0, 20.0), egui::vec2(400.0, 300.0));
        let m = cam.view_proj(400.0 / 300.0);
        for p in [DVec3::ZERO, DVec3::new(1.0, 0.5, -0.7), DVec3::new(-1.2, 0.9, 0.4)] {
            let clip = m * p.as_vec3().extend(1.0);
            let ndc = clip.truncate() / clip.w;
            let gpu = egui::pos2(
                rect.min.x + (ndc.x + 1.0) * 0.5 * rect.width(),
                rect.min.y + (1.0 - ndc.y) * 0.5 * rect.height(),
            );
            let cpu = cam.project(p, rect).unwrap();
            assert!((gpu - cpu).length() < 1e-3, "{gpu:?} vs {cpu:?}");
            assert!((0.0..=1.0).contains(&ndc.z));
        }
        // A view-plane move by the computed delta moves the projection by the drag.
        let p = DVec3::new(0.5, 0.2, 0.3);
        let d = cam.screen_to_world_delta(egui::vec2(12.0, -7.0), cam.depth(p), rect.height());
        assert!(d.dot(cam.forward()).abs() < 1e-12);
        let moved = cam.project(p + d, rect).unwrap() - cam.project(p, rect).unwrap();
        assert!((moved - egui::vec2(12.0, -7.0)).length() < 1e-3, "{moved:?}");
    }
}
