//! The probe assembly as collision shapes, posed from the tip-centre position.
//!
//! # Geometry of the chain
//!
//! Let `u` be the unit stylus axis (tip → head, [`HeadAngles::stylus_axis`]) and `R`
//! the head rotation ([`HeadAngles::rotation`], probe frame: probe along −Z, so `R·Z = u`).
//! Distances below are measured from the tip-ball centre along `u`; `rt` is the tip
//! radius, `L` the stylus length (tip centre to mounting face), `le` the extension length
//! (0 without one), `lb` the probe body length, `rk` the knuckle radius.
//!
//! | component | shape | where |
//! |---|---|---|
//! | [`Component::Tip`] | ball `rt` | at the tip centre |
//! | [`Component::Stylus`] | capsule, shaft radius | segment `rt ..= L` |
//! | [`Component::Extension`] | capsule, extension radius | fills `L ..= L+le` |
//! | [`Component::ProbeBody`] | capsule, body radius | fills `L+le ..= L+le+lb` |
//! | [`Component::Head`] (knuckle) | ball `rk` | centre = pivot at `L+le+lb+rk` |
//! | [`Component::Head`] (housing) | capsule, vertical | fills `rk ..= rk+housing_length` above the pivot |
//! | [`Component::Ram`] | cuboid `ram_section × ram_length`, vertical | on top of the housing |
//!
//! The stylus segment starts at `rt`, so its rounded end lies inside the tip ball and,
//! since the shaft is thinner than the ball, the shaft never reaches a surface the ball
//! alone touches (for stylus axes at or above the horizontal). "Fills a..=b" means the
//! capsule's segment is inset by its radius at both ends, so the capsule's overall extent
//! along its axis is exactly `a..=b` (a part shorter than its diameter becomes a ball at
//! its middle). Only the knuckle and what hangs from it tilt with A/B: as in a PH10 the
//! housing is fixed and the A/B joints are in the knuckle, so the housing and the ram are
//! always vertical, above the pivot.
//!
//! Capsules are stored as `Capsule::new_z(half_height, radius)` (segment along local Z)
//! with a pose at the segment's midpoint whose rotation maps local Z to the part's axis;
//! cuboids are posed at their centres. [`to_parry`] hands exactly these to parry.

use super::catalog::ProbeAssemblySpec;
use super::frame::MachineFrame;
use super::head::HeadAngles;
use crate::math::{Isometry, Point, Vector};
use crate::na::{Translation3, UnitQuaternion};
use parry3d_f64::shape::{Ball, Capsule, Cuboid, SharedShape};
use std::fmt;

/// The most components an assembly has (tip, stylus, extension, probe body, knuckle,
/// housing, ram = 7).
pub const MAX_COMPONENTS: usize = 8;

/// Which physical part a collision shape belongs to (written by name in plan files).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Component {
    Tip,
    Stylus,
    Extension,
    ProbeBody,
    /// The probe head: both the knuckle and the housing.
    Head,
    Ram,
}

impl Component {
    /// Name for messages: "tip", "stylus", "extension", "probe body", "probe head", "ram".
    pub fn name(&self) -> &'static str {
        match self {
            Component::Tip => "tip",
            Component::Stylus => "stylus",
            Component::Extension => "extension",
            Component::ProbeBody => "probe body",
            Component::Head => "probe head",
            Component::Ram => "ram",
        }
    }
}

impl fmt::Display for Component {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A component's shape in its local frame.
#[derive(Clone, Copy, Debug)]
pub enum ComponentShape {
    Ball(Ball),
    /// Segment along local Z, centred on the local origin.
    Capsule(Capsule),
    Cuboid(Cuboid),
}

/// A component's shape and its pose in the machine frame (or relative to the tip centre,
/// in an [`AssemblyTemplate`]).
#[derive(Clone, Copy, Debug)]
pub struct PosedComponent {
    pub component: Component,
    pub shape: ComponentShape,
    pub pose: Isometry,
}

impl PosedComponent {
    /// Lowest z of the posed shape (exact for balls, capsules and cuboids).
    pub fn lowest_z(&self) -> f64 {
        let c = self.pose.translation.vector;
        match &self.shape {
            ComponentShape::Ball(b) => c.z - b.radius,
            ComponentShape::Capsule(cap) => {
                let a = self.pose * cap.segment.a;
                let b = self.pose * cap.segment.b;
                a.z.min(b.z) - cap.radius
            }
            ComponentShape::Cuboid(q) => {
                let m = self.pose.rotation.to_rotation_matrix();
                let m = m.matrix();
                c.z - (0..3)
                    .map(|j| m[(2, j)].abs() * q.half_extents[j])
                    .sum::<f64>()
            }
        }
    }

    /// This component moved by `t`.
    fn translated(&self, t: &Vector) -> PosedComponent {
        PosedComponent {
            pose: Translation3::from(*t) * self.pose,
            ..*self
        }
    }
}

/// The shape and pose for parry queries (allocates: for use off the servo thread).
pub fn to_parry(c: &PosedComponent) -> (Isometry, SharedShape) {
    let shape = match c.shape {
        ComponentShape::Ball(b) => SharedShape::new(b),
        ComponentShape::Capsule(cap) => SharedShape::new(cap),
        ComponentShape::Cuboid(q) => SharedShape::new(q),
    };
    (c.pose, shape)
}

/// The assembly with the tip centre at the origin, for one head orientation.
/// Copy, fixed-size: posing it never allocates.
#[derive(Clone, Copy, Debug)]
pub struct AssemblyTemplate {
    parts: [PosedComponent; MAX_COMPONENTS],
    len: usize,
    head: HeadAngles,
    axis: Vector,
    pivot: Vector,
    tip_radius: f64,
    stylus_radius: f64,
    stylus_length: f64,
    stylus_modulus: f64,
}

/// The assembly posed in the machine frame at one tip position.
#[derive(Clone, Copy, Debug)]
pub struct PosedAssembly {
    parts: [PosedComponent; MAX_COMPONENTS],
    len: usize,
    tip: Point,
    pivot: Point,
}

/// Placeholder for unused array slots (never exposed: slices stop at `len`).
fn unused() -> PosedComponent {
    PosedComponent {
        component: Component::Tip,
        shape: ComponentShape::Ball(Ball::new(0.0)),
        pose: Isometry::identity(),
    }
}

impl AssemblyTemplate {
    /// Builds the chain described in the module doc. `spec` is assumed validated
    /// (as [`crate::machine::Catalog`] does); `head` gives the tilt of the tilted parts.
    pub fn new(
        spec: &ProbeAssemblySpec,
        head: HeadAngles,
        machine: &MachineFrame,
    ) -> AssemblyTemplate {
        let rot = head.rotation();
        let u = head.stylus_axis();
        let rt = spec.stylus.tip_diameter / 2.0;
        let rs = spec.stylus.shaft_diameter / 2.0;
        let l = spec.stylus.length;
        let mut parts = [unused(); MAX_COMPONENTS];
        let mut len = 0;
        let mut push = |p: PosedComponent| {
            parts[len] = p;
            len += 1;
        };
        push(PosedComponent {
            component: Component::Tip,
            shape: ComponentShape::Ball(Ball::new(rt)),
            pose: Isometry::identity(),
        });
        push(capsule_on_segment(
            Component::Stylus,
            u * rt,
            u * l,
            rs,
            rot,
        ));
        let mut d = l;
        if let Some(e) = &spec.extension {
            push(capsule_filling(
                Component::Extension,
                u * d,
                u * (d + e.length),
                e.diameter / 2.0,
                rot,
            ));
            d += e.length;
        }
        push(capsule_filling(
            Component::ProbeBody,
            u * d,
            u * (d + spec.probe.body_length),
            spec.probe.body_diameter / 2.0,
            rot,
        ));
        d += spec.probe.body_length;
        let rk = spec.head.knuckle_radius;
        let pivot = u * (d + rk);
        push(PosedComponent {
            component: Component::Head,
            shape: ComponentShape::Ball(Ball::new(rk)),
            pose: Isometry::from_parts(pivot.into(), rot),
        });
        let up = Vector::z();
        let housing_top = pivot + up * (rk + spec.head.housing_length);
        push(capsule_filling(
            Component::Head,
            pivot + up * rk,
            housing_top,
            spec.head.housing_diameter / 2.0,
            UnitQuaternion::identity(),
        ));
        let [sx, sy] = machine.ram_section();
        let ram_len = machine.ram_length();
        push(PosedComponent {
            component: Component::Ram,
            shape: ComponentShape::Cuboid(Cuboid::new(Vector::new(
                sx / 2.0,
                sy / 2.0,
                ram_len / 2.0,
            ))),
            pose: Isometry::translation(
                housing_top.x,
                housing_top.y,
                housing_top.z + ram_len / 2.0,
            ),
        });
        AssemblyTemplate {
            parts,
            len,
            head,
            axis: u,
            pivot,
            tip_radius: rt,
            stylus_radius: rs,
            stylus_length: l,
            stylus_modulus: spec.stylus.modulus_e,
        }
    }

    /// Components relative to the tip centre at the origin, tip first.
    pub fn components(&self) -> &[PosedComponent] {
        &self.parts[..self.len]
    }

    /// Every component translated by `tip` (no allocation).
    pub fn posed_at(&self, tip: &Point) -> PosedAssembly {
        let t = tip.coords;
        let mut parts = self.parts;
        for p in &mut parts[..self.len] {
            *p = p.translated(&t);
        }
        PosedAssembly {
            parts,
            len: self.len,
            tip: *tip,
            pivot: tip + self.pivot,
        }
    }

    pub fn tip_radius(&self) -> f64 {
        self.tip_radius
    }

    /// Unit stylus axis, tip → head.
    pub fn stylus_axis(&self) -> Vector {
        self.axis
    }

    /// Stylus shaft radius, mm.
    pub fn stylus_radius(&self) -> f64 {
        self.stylus_radius
    }

    /// Stylus length, tip centre to mounting face, mm (without any extension).
    pub fn stylus_length(&self) -> f64 {
        self.stylus_length
    }

    /// Young's modulus of the stylus shaft, N/mm².
    pub fn stylus_modulus(&self) -> f64 {
        self.stylus_modulus
    }

    pub fn head_angles(&self) -> HeadAngles {
        self.head
    }

    /// Tip centre → head pivot (A/B rotation centre).
    pub fn pivot_offset(&self) -> Vector {
        self.pivot
    }
}

impl PosedAssembly {
    /// Components in the machine frame, tip first.
    pub fn components(&self) -> &[PosedComponent] {
        &self.parts[..self.len]
    }

    /// Lowest z over all components (over all but the tip with `skip_tip`).
    pub fn lowest_z(&self, skip_tip: bool) -> f64 {
        self.components()
            .iter()
            .filter(|c| !(skip_tip && c.component == Component::Tip))
            .map(PosedComponent::lowest_z)
            .fold(f64::INFINITY, f64::min)
    }

    /// The tip centre this assembly was posed at.
    pub fn tip(&self) -> Point {
        self.tip
    }

    /// The head pivot (A/B rotation centre), on the vertical axis of housing and ram.
    pub fn pivot(&self) -> Point {
        self.pivot
    }
}

/// A capsule whose segment runs from `a` to `b` (its rounded ends reach `radius` beyond).
fn capsule_on_segment(
    component: Component,
    a: Vector,
    b: Vector,
    radius: f64,
    rot: UnitQuaternion<f64>,
) -> PosedComponent {
    let half = (b - a).norm() / 2.0;
    PosedComponent {
        component,
        shape: ComponentShape::Capsule(Capsule::new_z(half, radius)),
        pose: Isometry::from_parts(((a + b) / 2.0).into(), rot),
    }
}

/// A capsule whose overall extent along its axis is exactly `a ..= b`.
fn capsule_filling(
    component: Component,
    a: Vector,
    b: Vector,
    radius: f64,
    rot: UnitQuaternion<f64>,
) -> PosedComponent {
    let half = ((b - a).norm() / 2.0 - radius).max(0.0);
    PosedComponent {
        component,
        shape: ComponentShape::Capsule(Capsule::new_z(half, radius)),
        pose: Isometry::from_parts(((a + b) / 2.0).into(), rot),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machine::Catalog;
    use parry3d_f64::bounding_volume::Aabb;
    use parry3d_f64::query;

    fn bundled_with_extension() -> (ProbeAssemblySpec, MachineFrame) {
        let c = Catalog::bundled();
        let spec = c
            .assembly(
                &c.probes[0].name,
                &c.styli[0].name,
                Some(&c.extensions[0].name),
            )
            .unwrap();
        (spec, c.machine(None).unwrap())
    }

    fn angles(a: f64, b: f64) -> HeadAngles {
        HeadAngles::new(a, b).unwrap()
    }

    fn aabb(c: &PosedComponent) -> Aabb {
        let (pose, shape) = to_parry(c);
        shape.compute_aabb(&pose)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn a0b0_chain_is_vertical_with_spec_extents() {
        let (spec, machine) = bundled_with_extension();
        let t = AssemblyTemplate::new(&spec, angles(0.0, 0.0), &machine);
        let rt = spec.stylus.tip_diameter / 2.0;
        let rs = spec.stylus.shaft_diameter / 2.0;
        let l = spec.stylus.length;
        let ext = spec.extension.clone().unwrap();
        let rk = spec.head.knuckle_radius;
        let p0 = l + ext.length;
        let p1 = p0 + spec.probe.body_length;
        let pivot = p1 + rk;
        let h1 = pivot + rk + spec.head.housing_length;
        let [sx, sy] = machine.ram_section();
        // (component, half width in x, half width in y, z min, z max)
        let expected = [
            (Component::Tip, rt, rt, -rt, rt),
            (Component::Stylus, rs, rs, rt - rs, l + rs),
            (
                Component::Extension,
                ext.diameter / 2.0,
                ext.diameter / 2.0,
                l,
                p0,
            ),
            (
                Component::ProbeBody,
                spec.probe.body_diameter / 2.0,
                spec.probe.body_diameter / 2.0,
                p0,
                p1,
            ),
            (Component::Head, rk, rk, pivot - rk, pivot + rk),
            (
                Component::Head,
                spec.head.housing_diameter / 2.0,
                spec.head.housing_diameter / 2.0,
                pivot + rk,
                h1,
            ),
            (
                Component::Ram,
                sx / 2.0,
                sy / 2.0,
                h1,
                h1 + machine.ram_length(),
            ),
        ];
        let comps = t.components();
        assert_eq!(comps.len(), expected.len());
        for (c, (kind, hx, hy, z0, z1)) in comps.iter().zip(expected) {
            let bb = aabb(c);
            assert_eq!(c.component, kind);
            assert!(
                close(bb.mins.x, -hx) && close(bb.maxs.x, hx),
                "{kind} x {bb:?}"
            );
            assert!(
                close(bb.mins.y, -hy) && close(bb.maxs.y, hy),
                "{kind} y {bb:?}"
            );
            assert!(
                close(bb.mins.z, z0) && close(bb.maxs.z, z1),
                "{kind} z {bb:?}"
            );
        }
        assert!((t.stylus_axis() - Vector::z()).norm() < 1e-12);
        assert!((t.pivot_offset() - Vector::z() * pivot).norm() < 1e-9);
        assert_eq!(t.tip_radius(), rt);
        assert_eq!(t.stylus_radius(), rs);
        assert_eq!(t.stylus_length(), l);
        assert_eq!(t.stylus_modulus(), spec.stylus.modulus_e);
        assert_eq!(t.head_angles(), angles(0.0, 0.0));
    }

    #[test]
    fn without_extension_the_body_starts_at_the_mounting_face() {
        let c = Catalog::bundled();
        let spec = c.default_assembly();
        let t = AssemblyTemplate::new(&spec, angles(0.0, 0.0), &c.machine(None).unwrap());
        let comps = t.components();
        assert_eq!(comps.len(), 6);
        assert!(comps.iter().all(|c| c.component != Component::Extension));
        let body = aabb(&comps[2]);
        assert_eq!(comps[2].component, Component::ProbeBody);
        assert!(close(body.mins.z, spec.stylus.length));
    }

    #[test]
    fn a90b0_probe_lies_along_minus_y_and_housing_stays_vertical() {
        let (spec, machine) = bundled_with_extension();
        let t = AssemblyTemplate::new(&spec, angles(90.0, 0.0), &machine);
        assert!((t.stylus_axis() - Vector::y()).norm() < 1e-12);
        let comps = t.components();
        let pivot = t.pivot_offset();
        assert!(pivot.x.abs() < 1e-9 && pivot.z.abs() < 1e-9 && pivot.y > 0.0);
        let body = aabb(&comps[3]);
        assert_eq!(comps[3].component, Component::ProbeBody);
        let rb = spec.probe.body_diameter / 2.0;
        let rk = spec.head.knuckle_radius;
        // The body runs from the knuckle surface towards −Y, centred on the pivot height.
        assert!(close(body.maxs.y, pivot.y - rk));
        assert!(close(body.mins.y, pivot.y - rk - spec.probe.body_length));
        assert!(close(body.mins.z, -rb) && close(body.maxs.z, rb));
        for c in &comps[5..] {
            let bb = aabb(c);
            let centre = bb.center();
            assert!(
                close(centre.x, 0.0) && close(centre.y, pivot.y),
                "{}",
                c.component
            );
            assert!(bb.mins.z >= pivot.z + rk - 1e-9, "{}", c.component);
        }
        let housing = aabb(&comps[5]);
        let rh = spec.head.housing_diameter / 2.0;
        assert!(close(housing.maxs.x - housing.mins.x, 2.0 * rh));
        assert!(close(
            housing.maxs.z - housing.mins.z,
            spec.head.housing_length
        ));
        let ram = aabb(&comps[6]);
        assert!(close(ram.maxs.z - ram.mins.z, machine.ram_length()));
        assert!(close(ram.mins.z, housing.maxs.z));
    }

    #[test]
    fn stylus_clears_a_plane_the_tip_touches() {
        let c = Catalog::bundled();
        let machine = c.machine(None).unwrap();
        let plane_pose = Isometry::translation(0.0, 0.0, -500.0);
        let plane = SharedShape::cuboid(5000.0, 5000.0, 500.0); // top face z = 0
        for stylus in &c.styli {
            let spec = c.assembly("TP20", &stylus.name, None).unwrap();
            let rt = stylus.tip_diameter / 2.0;
            let rs = stylus.shaft_diameter / 2.0;
            for step in 0..=12 {
                let a = step as f64 * 7.5;
                for b in [-90.0, 0.0, 45.0, 180.0] {
                    let t = AssemblyTemplate::new(&spec, angles(a, b), &machine);
                    // Tip ball pressed 1 µm into the plane.
                    let posed = t.posed_at(&Point::new(12.0, -7.0, rt - 1e-3));
                    let (tip_pose, tip) = to_parry(&posed.components()[0]);
                    assert!(
                        query::intersection_test(&tip_pose, &*tip, &plane_pose, &*plane).unwrap()
                    );
                    let shaft = &posed.components()[1];
                    assert_eq!(shaft.component, Component::Stylus);
                    let (pose, shape) = to_parry(shaft);
                    assert!(
                        !query::intersection_test(&pose, &*shape, &plane_pose, &*plane).unwrap(),
                        "{} at A{a}B{b}",
                        stylus.name
                    );
                    // Parry's gap equals the analytic one: the shaft's start is at
                    // rt·cos A above the tip centre.
                    let gap = query::distance(&pose, &*shape, &plane_pose, &*plane).unwrap();
                    let want = rt - 1e-3 + rt * a.to_radians().cos() - rs;
                    assert!((gap - want).abs() < 1e-6, "gap {gap} want {want}");
                }
            }
        }
    }

    #[test]
    fn posed_at_translates_every_component() {
        let (spec, machine) = bundled_with_extension();
        let t = AssemblyTemplate::new(&spec, angles(52.5, -127.5), &machine);
        let tip = Point::new(-210.5, 333.25, 47.0);
        let posed = t.posed_at(&tip);
        assert_eq!(posed.components().len(), t.components().len());
        assert_eq!(posed.tip(), tip);
        assert!((posed.pivot() - (tip + t.pivot_offset())).norm() < 1e-12);
        for (p, c) in posed.components().iter().zip(t.components()) {
            assert_eq!(p.component, c.component);
            let d = p.pose.translation.vector - c.pose.translation.vector;
            assert!((d - tip.coords).norm() < 1e-9);
            assert!(p.pose.rotation.angle_to(&c.pose.rotation) < 1e-12);
            let (pb, cb) = (aabb(p), aabb(c));
            assert!((pb.mins - (cb.mins + tip.coords)).norm() < 1e-9);
            assert!((pb.maxs - (cb.maxs + tip.coords)).norm() < 1e-9);
        }
    }

    #[test]
    fn to_parry_agrees_with_lowest_z_and_the_axis() {
        let (spec, machine) = bundled_with_extension();
        for (a, b) in [(0.0, 0.0), (30.0, 15.0), (90.0, 90.0), (105.0, -172.5)] {
            let t = AssemblyTemplate::new(&spec, angles(a, b), &machine);
            let posed = t.posed_at(&Point::new(5.0, 6.0, 70.0));
            let comps = posed.components();
            let parry_min = |skip: usize| {
                comps[skip..]
                    .iter()
                    .map(|c| aabb(c).mins.z)
                    .fold(f64::INFINITY, f64::min)
            };
            for c in comps {
                assert!(
                    (c.lowest_z() - aabb(c).mins.z).abs() < 1e-9,
                    "{}",
                    c.component
                );
            }
            assert!((posed.lowest_z(false) - parry_min(0)).abs() < 1e-9);
            assert!((posed.lowest_z(true) - parry_min(1)).abs() < 1e-9);
            // The stylus capsule reaches exactly rs beyond the mounting face along the axis.
            let u = t.stylus_axis();
            let (pose, shape) = to_parry(&comps[1]);
            let end = posed.tip() + u * (t.stylus_length() + t.stylus_radius());
            assert!(shape.contains_point(&pose, &(end - u * 1e-6)));
            assert!(!shape.contains_point(&pose, &(end + u * 1e-6)));
            // The knuckle is centred on the pivot.
            let (kp, _) = to_parry(&comps[4]);
            assert!((Point::from(kp.translation.vector) - posed.pivot()).norm() < 1e-9);
        }
    }

    #[test]
    fn component_names() {
        assert_eq!(Component::ProbeBody.to_string(), "probe body");
        assert_eq!(Component::Head.name(), "probe head");
        assert_eq!(Component::Ram.to_string(), "ram");
    }
}
