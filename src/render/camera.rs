//! The orbit camera: a target point, a distance and two angles, z up (the machine frame).
//!
//! The same matrices serve drawing ([`Camera::view_proj`]), projecting points to pixels
//! ([`Camera::project`]) and casting picking rays from pixels ([`Camera::ray`]), so a test
//! can compute where anything lands on screen and a click can find what is under it.
//!
//! The picture can be framed in a part of the target ([`Camera::viewport`]: the window's
//! central panel, beside the side panel and between the bars): the projection is then
//! centred on that rectangle and scaled to it (an off-centre frustum), the scene still
//! covers the whole target, and fitting, panning, projecting and picking all use it.

use crate::geometry::mesh::Aabb;
use crate::math::{Point, Vector};
use crate::na::{Matrix4, Vector4};
use std::f64::consts::FRAC_PI_2;

/// The highest and lowest elevation, just short of the poles so "up" stays defined.
const MAX_PITCH: f64 = FRAC_PI_2 - 1.0e-3;

/// A named viewing direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewPreset {
    /// From the operator's side (−Y), looking at +Y.
    Front,
    /// From above, looking down.
    Top,
    /// From +X, looking at −X.
    Side,
    /// Isometric: from (+X, −Y, +Z).
    Iso,
}

impl ViewPreset {
    /// All presets, for buttons.
    pub const ALL: [ViewPreset; 4] = [
        ViewPreset::Front,
        ViewPreset::Top,
        ViewPreset::Side,
        ViewPreset::Iso,
    ];

    /// "front", "top", "side", "iso".
    pub fn name(&self) -> &'static str {
        match self {
            ViewPreset::Front => "front",
            ViewPreset::Top => "top",
            ViewPreset::Side => "side",
            ViewPreset::Iso => "iso",
        }
    }

    /// (yaw, pitch) in radians: the eye lies at azimuth `yaw` from +X, elevation `pitch`.
    fn angles(&self) -> (f64, f64) {
        match self {
            ViewPreset::Front => (-FRAC_PI_2, 0.0),
            ViewPreset::Top => (-FRAC_PI_2, MAX_PITCH),
            ViewPreset::Side => (0.0, 0.0),
            ViewPreset::Iso => (-std::f64::consts::FRAC_PI_4, (1.0f64 / 2f64.sqrt()).atan()),
        }
    }
}

impl std::str::FromStr for ViewPreset {
    type Err = String;
    fn from_str(s: &str) -> Result<ViewPreset, String> {
        ViewPreset::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("unknown view '{s}' (expected front, top, side or iso)"))
    }
}

/// A rectangle of the target, in pixels from its top-left corner (x right, y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewRect {
    pub x: f64,
    pub y: f64,
    pub width: f64,
    pub height: f64,
}

impl ViewRect {
    /// The whole `width × height` target.
    pub fn full(width: u32, height: u32) -> ViewRect {
        ViewRect {
            x: 0.0,
            y: 0.0,
            width: width.max(1) as f64,
            height: height.max(1) as f64,
        }
    }

    /// Width / height.
    pub fn aspect(&self) -> f64 {
        self.width / self.height
    }

    /// The centre pixel.
    pub fn center(&self) -> [f64; 2] {
        [self.x + self.width * 0.5, self.y + self.height * 0.5]
    }

    /// Whether pixel (x, y) lies inside (edges included).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.x && x <= self.x + self.width && y >= self.y && y <= self.y + self.height
    }

    fn usable(&self) -> bool {
        [self.x, self.y, self.width, self.height]
            .iter()
            .all(|v| v.is_finite())
            && self.width >= 1.0
            && self.height >= 1.0
    }
}

/// A perspective orbit camera in the machine frame (mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The point orbited around and looked at.
    pub target: Point,
    /// Eye–target distance, mm (> 0).
    pub distance: f64,
    /// Azimuth of the eye about +Z, from +X, radians.
    pub yaw: f64,
    /// Elevation of the eye, radians, within ±(π/2 − 0.001).
    pub pitch: f64,
    /// Vertical field of view, radians (of the framed rectangle).
    pub fov_y: f64,
    /// Where in the target the picture is framed (pixels); `None` or an empty rectangle:
    /// the whole target.
    pub viewport: Option<ViewRect>,
}

impl Default for Camera {
    fn default() -> Camera {
        let mut c = Camera {
            target: Point::origin(),
            distance: 500.0,
            yaw: 0.0,
            pitch: 0.0,
            fov_y: 35f64.to_radians(),
            viewport: None,
        };
        c.set_preset(ViewPreset::Iso);
        c
    }
}

impl Camera {
    /// Turns to a preset direction, keeping target and distance.
    pub fn set_preset(&mut self, preset: ViewPreset) {
        let (yaw, pitch) = preset.angles();
        self.yaw = yaw;
        self.pitch = pitch;
    }

    /// Unit vector from the target to the eye.
    pub fn eye_direction(&self) -> Vector {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vector::new(cp * cy, cp * sy, sp)
    }

    /// The eye position.
    pub fn eye(&self) -> Point {
        self.target + self.eye_direction() * self.distance
    }

    /// Centres on `bb` and backs off until its bounding sphere fills the view
    /// (the narrower of the two fields of view for `aspect` = width / height).
    pub fn fit(&mut self, bb: &Aabb, aspect: f64) {
        let radius = (bb.extents().norm() * 0.5).max(1.0e-3);
        let half_v = self.fov_y * 0.5;
        let half_h = (half_v.tan() * aspect.max(1.0e-3)).atan();
        let half = half_v.min(half_h);
        self.target = bb.center();
        self.distance = radius / half.sin() * 1.05;
    }

    /// Fits `bb` into the framed rectangle of a `width × height` target (see
    /// [`Camera::frame`]), centred there.
    pub fn fit_frame(&mut self, bb: &Aabb, width: u32, height: u32) {
        let aspect = self.frame(width, height).aspect();
        self.fit(bb, aspect);
    }

    /// The rectangle the picture is framed in: [`Camera::viewport`] when it is usable,
    /// else the whole target.
    pub fn frame(&self, width: u32, height: u32) -> ViewRect {
        self.viewport
            .filter(ViewRect::usable)
            .unwrap_or_else(|| ViewRect::full(width, height))
    }

    /// Turns the eye about the target by pixel motion (drag with the left button).
    pub fn orbit(&mut self, dx: f64, dy: f64) {
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Moves the target in the view plane so the scene follows the mouse by (dx, dy) pixels
    /// in a framed rectangle `height` pixels tall ([`Camera::frame`]'s height).
    pub fn pan(&mut self, dx: f64, dy: f64, height: f64) {
        let (right, up) = self.basis();
        let mm_per_px = 2.0 * self.distance * (self.fov_y * 0.5).tan() / height.max(1.0);
        self.target += (-right * dx + up * dy) * mm_per_px;
    }

    /// Multiplies the distance by `factor` (< 1 zooms in).
    pub fn zoom(&mut self, factor: f64) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).clamp(1.0e-2, 1.0e7);
        }
    }

    /// Screen right and up unit vectors.
    fn basis(&self) -> (Vector, Vector) {
        let back = self.eye_direction();
        let right = Vector::z().cross(&back).normalize();
        let up = back.cross(&right);
        (right, up)
    }

    /// World → view (right-handed, looking down −Z).
    pub fn view(&self) -> Matrix4<f64> {
        let (right, up) = self.basis();
        let back = self.eye_direction();
        let e = self.eye().coords;
        #[rustfmt::skip]
        let m = Matrix4::new(
            right.x, right.y, right.z, -right.dot(&e),
            up.x,    up.y,    up.z,    -up.dot(&e),
            back.x,  back.y,  back.z,  -back.dot(&e),
            0.0,     0.0,     0.0,     1.0,
        );
        m
    }

    /// Near and far clip distances: wide enough for a whole machine around the target.
    pub fn clip_range(&self) -> (f64, f64) {
        (self.distance * 0.01, self.distance * 50.0 + 5000.0)
    }

    /// View → clip, depth in [0, 1] as wgpu wants.
    pub fn projection(&self, aspect: f64) -> Matrix4<f64> {
        let (n, f) = self.clip_range();
        let t = 1.0 / (self.fov_y * 0.5).tan();
        let a = aspect.max(1.0e-6);
        #[rustfmt::skip]
        let m = Matrix4::new(
            t / a, 0.0, 0.0,          0.0,
            0.0,   t,   0.0,          0.0,
            0.0,   0.0, f / (n - f),  n * f / (n - f),
            0.0,   0.0, -1.0,         0.0,
        );
        m
    }

    /// World → clip for a `width × height` pixel target, the picture framed in
    /// [`Camera::frame`]: the centred projection of the framed rectangle, then scaled and
    /// moved from that rectangle's clip space to the target's.
    pub fn view_proj(&self, width: u32, height: u32) -> Matrix4<f64> {
        let r = self.frame(width, height);
        let (w, h) = (width.max(1) as f64, height.max(1) as f64);
        let (sx, sy) = (r.width / w, r.height / h);
        let tx = (2.0 * r.x + r.width) / w - 1.0;
        let ty = 1.0 - (2.0 * r.y + r.height) / h;
        #[rustfmt::skip]
        let to_target = Matrix4::new(
            sx,  0.0, 0.0, tx,
            0.0, sy,  0.0, ty,
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
        );
        to_target * self.projection(r.aspect()) * self.view()
    }

    /// The length (mm) one pixel of a picture `height_px` pixels high spans at `p` (at
    /// its depth in front of the eye; the near plane's for a point behind it).
    pub fn mm_per_pixel(&self, p: &Point, height_px: f64) -> f64 {
        let depth = (p - self.eye()).dot(&-self.eye_direction()).max(1e-3);
        2.0 * depth * (0.5 * self.fov_y).tan() / height_px.max(1.0)
    }

    /// Where `p` lands, in pixels from the top-left corner (x right, y down), with its
    /// depth in [0, 1]; `None` when it is behind the eye.
    pub fn project(&self, p: &Point, width: u32, height: u32) -> Option<[f64; 3]> {
        let c = self.view_proj(width, height) * Vector4::new(p.x, p.y, p.z, 1.0);
        if c.w <= 1.0e-9 {
            return None;
        }
        let (x, y, z) = (c.x / c.w, c.y / c.w, c.z / c.w);
        Some([
            (x + 1.0) * 0.5 * width as f64,
            (1.0 - y) * 0.5 * height as f64,
            z,
        ])
    }

    /// The picking ray through pixel (px, py) of a `width × height` target: its origin
    /// (the eye) and unit direction.
    pub fn ray(&self, px: f64, py: f64, width: u32, height: u32) -> (Point, Vector) {
        let (right, up) = self.basis();
        let back = self.eye_direction();
        let t = (self.fov_y * 0.5).tan();
        let r = self.frame(width, height);
        let aspect = r.aspect();
        let nx = ((px - r.x) / r.width) * 2.0 - 1.0;
        let ny = 1.0 - ((py - r.y) / r.height) * 2.0;
        let d = right * (nx * t * aspect) + up * (ny * t) - back;
        (self.eye(), d.normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pixel_spans_what_the_projection_moves_a_point_by_one_pixel() {
        let cam = Camera {
            target: Point::new(10.0, -5.0, 30.0),
            distance: 400.0,
            ..Camera::default()
        };
        let (w, h) = (1200u32, 800u32);
        for at in [cam.target, cam.target + cam.eye_direction() * 150.0] {
            let mpp = cam.mm_per_pixel(&at, h as f64);
            // A step of one pixel's length across the view moves its image one pixel.
            let across = cam.eye_direction().cross(&Vector::z()).normalize();
            let a = cam.project(&at, w, h).unwrap();
            let b = cam.project(&(at + across * mpp), w, h).unwrap();
            let moved = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
            assert!((moved - 1.0).abs() < 0.02, "{moved}");
        }
    }

    #[test]
    fn the_target_projects_to_the_centre_and_rays_pass_through_projected_points() {
        let mut cam = Camera {
            target: Point::new(10.0, -20.0, 30.0),
            distance: 400.0,
            ..Camera::default()
        };
        for preset in ViewPreset::ALL {
            cam.set_preset(preset);
            cam.orbit(37.0, -11.0);
            let c = cam.project(&cam.target, 800, 600).unwrap();
            assert!((c[0] - 400.0).abs() < 1e-9 && (c[1] - 300.0).abs() < 1e-9);
            for p in [
                Point::new(50.0, 10.0, 0.0),
                Point::new(-30.0, -60.0, 80.0),
                Point::new(0.0, 0.0, -40.0),
            ] {
                let s = cam.project(&p, 800, 600).unwrap();
                assert!(s[2] > 0.0 && s[2] < 1.0, "depth {}", s[2]);
                let (o, d) = cam.ray(s[0], s[1], 800, 600);
                let to = p - o;
                let off = (to - d * to.dot(&d)).norm();
                assert!(off < 1e-6, "{preset:?}: ray misses by {off}");
            }
        }
    }

    #[test]
    fn presets_look_the_way_they_say_and_up_is_up() {
        let mut cam = Camera {
            target: Point::origin(),
            distance: 100.0,
            ..Camera::default()
        };
        cam.set_preset(ViewPreset::Front);
        assert!((cam.eye() - Point::new(0.0, -100.0, 0.0)).norm() < 1e-9);
        // A point above the target is above the centre on screen.
        let up = cam.project(&Point::new(0.0, 0.0, 10.0), 100, 100).unwrap();
        assert!(up[1] < 50.0);
        // +X is to the right from the front.
        let right = cam.project(&Point::new(10.0, 0.0, 0.0), 100, 100).unwrap();
        assert!(right[0] > 50.0);
        cam.set_preset(ViewPreset::Top);
        assert!(cam.eye().z > 99.9);
        cam.set_preset(ViewPreset::Side);
        assert!(cam.eye().x > 99.9);
        assert!("ISO".parse::<ViewPreset>().is_ok() && "up".parse::<ViewPreset>().is_err());
    }

    #[test]
    fn fit_keeps_the_whole_box_on_screen_and_pan_zoom_move_as_asked() {
        let bb = Aabb {
            min: Point::new(-50.0, 20.0, 0.0),
            max: Point::new(150.0, 60.0, 40.0),
        };
        let mut cam = Camera::default();
        cam.fit(&bb, 1280.0 / 800.0);
        for i in 0..8 {
            let p = Point::new(
                if i & 1 == 0 { bb.min.x } else { bb.max.x },
                if i & 2 == 0 { bb.min.y } else { bb.max.y },
                if i & 4 == 0 { bb.min.z } else { bb.max.z },
            );
            let s = cam.project(&p, 1280, 800).unwrap();
            assert!((0.0..=1280.0).contains(&s[0]) && (0.0..=800.0).contains(&s[1]));
        }
        let before = cam.project(&bb.center(), 1280, 800).unwrap();
        cam.pan(40.0, -25.0, 800.0);
        let after = cam.project(&bb.center(), 1280, 800).unwrap();
        assert!((after[0] - before[0] - 40.0).abs() < 1e-6);
        assert!((after[1] - before[1] + 25.0).abs() < 1e-6);
        let d = cam.distance;
        cam.zoom(0.5);
        assert!((cam.distance - d * 0.5).abs() < 1e-9);
        cam.zoom(f64::NAN);
        assert!((cam.distance - d * 0.5).abs() < 1e-9);
    }

    fn corners(bb: &Aabb) -> impl Iterator<Item = Point> + '_ {
        (0..8).map(|i| {
            Point::new(
                if i & 1 == 0 { bb.min.x } else { bb.max.x },
                if i & 2 == 0 { bb.min.y } else { bb.max.y },
                if i & 4 == 0 { bb.min.z } else { bb.max.z },
            )
        })
    }

    #[test]
    fn fit_in_the_central_rect_beside_a_side_panel_keeps_the_part_inside_it_and_centred() {
        let (w, h) = (1400u32, 1000u32);
        // A 360 px side panel, a 30 px toolbar and a 24 px status bar.
        let central = ViewRect {
            x: 360.0,
            y: 30.0,
            width: 1040.0,
            height: 946.0,
        };
        for bb in [
            Aabb {
                min: Point::new(-50.0, 20.0, 0.0),
                max: Point::new(150.0, 60.0, 40.0),
            },
            Aabb {
                min: Point::new(0.0, 0.0, 0.0),
                max: Point::new(10.0, 400.0, 30.0),
            },
        ] {
            for preset in ViewPreset::ALL {
                let mut cam = Camera {
                    viewport: Some(central),
                    ..Camera::default()
                };
                cam.set_preset(preset);
                cam.fit_frame(&bb, w, h);
                let c = cam.project(&bb.center(), w, h).unwrap();
                let [cx, cy] = central.center();
                assert!(
                    (c[0] - cx).abs() < 1e-6 && (c[1] - cy).abs() < 1e-6,
                    "{c:?}"
                );
                let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
                for p in corners(&bb) {
                    let s = cam.project(&p, w, h).unwrap();
                    for k in 0..2 {
                        lo[k] = lo[k].min(s[k]);
                        hi[k] = hi[k].max(s[k]);
                    }
                    // Picking agrees with drawing in the framed rectangle.
                    let (o, d) = cam.ray(s[0], s[1], w, h);
                    let to = p - o;
                    assert!((to - d * to.dot(&d)).norm() < 1e-6);
                }
                assert!(
                    central.contains(lo[0], lo[1]) && central.contains(hi[0], hi[1]),
                    "{preset:?}: box spans {lo:?}..{hi:?}, central rect {central:?}"
                );
                // Fitted to the whole window instead, the same box reaches under the panel
                // for at least one of the boxes: checked below on the long one.
                let mut whole = cam;
                whole.viewport = None;
                whole.fit_frame(&bb, w, h);
                let s = whole.project(&bb.center(), w, h).unwrap();
                assert!((s[0] - 700.0).abs() < 1e-6);
            }
        }
        let long = Aabb {
            min: Point::new(0.0, 0.0, 0.0),
            max: Point::new(400.0, 10.0, 10.0),
        };
        let mut cam = Camera::default();
        cam.set_preset(ViewPreset::Front);
        cam.fit_frame(&long, w, h);
        let left = cam.project(&Point::new(0.0, 5.0, 5.0), w, h).unwrap();
        assert!(
            left[0] < central.x,
            "the whole-window fit puts the part's end under the panel"
        );
        // Panning by the framed rectangle's height moves the scene with the mouse there.
        let mut cam = Camera {
            viewport: Some(central),
            ..Camera::default()
        };
        cam.fit_frame(&long, w, h);
        let before = cam.project(&long.center(), w, h).unwrap();
        cam.pan(30.0, 12.0, cam.frame(w, h).height);
        let after = cam.project(&long.center(), w, h).unwrap();
        assert!((after[0] - before[0] - 30.0).abs() < 1e-6);
        assert!((after[1] - before[1] - 12.0).abs() < 1e-6);
        // An unusable rectangle falls back to the whole target.
        cam.viewport = Some(ViewRect {
            width: 0.0,
            ..central
        });
        assert_eq!(cam.frame(w, h), ViewRect::full(w, h));
    }
}
