//! The tip proxy (god-object): a ball of the tip's radius that follows the haptic interface
//! point (HIP) through free space and stops on the surface when the HIP goes inside, sliding
//! along up to three constraint planes. Every move is a continuous sphere sweep, so the
//! proxy never passes through a wall, however thin and however fast the HIP.

use super::scene::HapticScene;
use crate::geometry::query::local::near_radii;
use crate::geometry::query::Neighbourhood;
use crate::math::{Point, Vector};
use crate::na::Matrix3;

/// Gap kept between the proxy ball and any surface after a stop, mm. It keeps tangential
/// slides from re-hitting the face they slide on; it is far below the 1 µm MP tolerance
/// (MPs are computed by projection onto the mesh, not from the proxy).
pub const SKIN: f64 = 1.0e-6;

/// Sweep iterations per tick (each one can add a constraint plane).
const MAX_ITERATIONS: usize = 6;

/// What stopped the proxy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProxyStep {
    /// The new proxy (tip-centre) position, machine frame.
    pub position: Point,
    /// Number of constraint planes met this tick (0: the proxy reached the HIP).
    pub planes: usize,
    /// The part triangle the last stopping sweep hit, if any (a good hint for the next
    /// queries around the proxy).
    pub triangle: Option<u32>,
}

/// Moves the proxy from `from` towards `hip`, stopping on and sliding along the part and
/// the table. Allocation-free.
pub fn advance_proxy(scene: &HapticScene, from: &Point, hip: &Point) -> ProxyStep {
    advance_proxy_in(scene, &mut Neighbourhood::new(), from, hip, None)
}

/// Room the neighbourhood keeps beyond the proxy's travel, mm: more than the servo's
/// contact tolerance, for the contact query at the stopped proxy.
const CONTACT_ROOM: f64 = 2.0e-3;

/// Most of the HIP's step the neighbourhood is refilled to cover, mm (a hand moves the
/// proxy less than this a tick; a HIP pressed deeper into the surface does not make the
/// neighbourhood refill more often).
const LOOKAHEAD: f64 = 0.1;

/// [`LOOKAHEAD`] on a part so fine that the neighbourhood keeps subtrees only (see
/// [`near_radii`]): a HIP pressed deep moves the proxy in longer sweeps, and a refill of
/// subtrees is a short walk, so the neighbourhood covers more of them.
const SUBTREE_LOOKAHEAD: f64 = 0.5;

/// [`advance_proxy`] with temporal coherence: `near` caches the part's neighbourhood of the
/// proxy between ticks (refilled when the proxy leaves it), and `hint` names a part
/// triangle the proxy touched lately (tried first by the sweeps); the result is the same.
pub fn advance_proxy_in(
    scene: &HapticScene,
    near: &mut Neighbourhood,
    from: &Point,
    hip: &Point,
    hint: Option<u32>,
) -> ProxyStep {
    let radius = scene.assembly.tip_radius();
    let from_part = scene.part_pose_inv * from;
    // The neighbourhood covers the proxy's travel up to LOOKAHEAD (a sweep beyond it is
    // scanned up to where it leaves: pressed into the surface, the proxy stops at once)
    // and the contact query around the stopped proxy (radius + CONTACT_TOLERANCE).
    let radii = near_radii(scene.part.density(), radius, radius + SUBTREE_LOOKAHEAD);
    // Subtrees cost little to refill: they cover more of a long step.
    let lookahead = if radii.scan {
        LOOKAHEAD
    } else {
        SUBTREE_LOOKAHEAD
    };
    let ensure_reach = (hip - from).norm().min(lookahead) + radius + 1.0e-6 + CONTACT_ROOM;
    near.ensure_radii(&scene.part, &from_part, ensure_reach, &radii);
    let mut pos = *from;
    let mut planes = [Vector::zeros(); 3];
    let mut n_planes = 0usize;
    let mut goal = *hip;
    let mut hint = hint;
    let mut triangle = None;
    let floor = scene.table_top_z + radius + SKIN;
    for _ in 0..MAX_ITERATIONS {
        let motion = goal - pos;
        if motion.norm() < 1.0e-12 {
            break;
        }
        match first_hit(scene, near, &pos, &motion, radius, hint) {
            None => {
                pos = goal;
                break;
            }
            Some((t, normal, tri)) => {
                if tri.is_some() {
                    hint = tri;
                    triangle = tri;
                }
                pos += motion * t;
                // Off the face just hit by the skin, without backing into a face met
                // earlier this tick or below the table's skin (a wedge).
                let mut rules = [(Vector::zeros(), 0.0); 5];
                rules[0] = (normal, SKIN);
                rules[1] = (Vector::z(), floor - pos.z);
                for (rule, plane) in rules[2..].iter_mut().zip(&planes[..n_planes]) {
                    *rule = (*plane, 0.0);
                }
                pos += skin_push(&rules[..2 + n_planes], normal * SKIN);
                if !planes[..n_planes]
                    .iter()
                    .any(|p| p.dot(&normal) > 1.0 - 1.0e-9)
                {
                    if n_planes == planes.len() {
                        break;
                    }
                    planes[n_planes] = normal;
                    n_planes += 1;
                }
                goal = constrained_goal(hip, &pos, &planes[..n_planes]);
            }
        }
    }
    ProxyStep {
        position: pos,
        planes: n_planes,
        triangle,
    }
}

/// The shortest move `d` with `n · d ≥ b` for every rule `(n, b)` (unit normals; at most
/// five rules, of which at most three bind): the god-object's push off the surfaces, by
/// trying the binding sets in order. `fallback` (the first rule's own push, `n₀ · b₀`) is
/// tried first and returned where no set is feasible (degenerate).
fn skin_push(rules: &[(Vector, f64)], fallback: Vector) -> Vector {
    let feasible = |d: &Vector| rules.iter().all(|(n, b)| n.dot(d) >= b - 1.0e-15);
    let zero = Vector::zeros();
    if feasible(&zero) {
        return zero;
    }
    // The common case: the push off the face just hit (the shortest move for its rule)
    // keeps every other rule, and no other set is shorter.
    if feasible(&fallback) {
        return fallback;
    }
    let mut best: Option<Vector> = None;
    let mut consider = |d: Vector| {
        if feasible(&d) && best.is_none_or(|x| d.norm() < x.norm()) {
            best = Some(d);
        }
    };
    let k = rules.len();
    for (n, b) in rules {
        if *b > 0.0 {
            consider(n * *b);
        }
    }
    for i in 0..k {
        for j in i + 1..k {
            let ((a, ba), (c, bc)) = (rules[i], rules[j]);
            let g = a.dot(&c);
            let det = 1.0 - g * g;
            if det > 1.0e-9 {
                let alpha = (ba - g * bc) / det;
                let beta = (bc - g * ba) / det;
                consider(a * alpha + c * beta);
            }
            for &(e, be) in &rules[j + 1..] {
                let m = Matrix3::from_rows(&[a.transpose(), c.transpose(), e.transpose()]);
                if m.determinant().abs() > 1.0e-9 {
                    if let Some(inv) = m.try_inverse() {
                        consider(inv * Vector::new(ba, bc, be));
                    }
                }
            }
        }
    }
    best.unwrap_or(fallback)
}

/// Earliest contact of the ball moving from `pos` by `motion` with the part or the table:
/// the fraction of the motion, the contact normal (machine frame) and the part triangle
/// (`None` for the table).
fn first_hit(
    scene: &HapticScene,
    near: &mut Neighbourhood,
    pos: &Point,
    motion: &Vector,
    radius: f64,
    hint: Option<u32>,
) -> Option<(f64, Vector, Option<u32>)> {
    let pos_part = scene.part_pose_inv * pos;
    let motion_part = scene.part_pose_inv * motion;
    // The table first: the part matters only up to where the ball meets the table (a
    // tie goes to the part). A proxy resting on the table while the hand pushes below
    // it so searches the part along a stretch of zero length, not the whole motion.
    let table_hit = table_sweep(scene.table_top_z, pos, motion, radius).map(|(t, n)| (t, n, None));
    let t_part = table_hit.map_or(1.0, |h| h.0);
    let part_hit = near
        .cast_sphere_until(&scene.part, &pos_part, &motion_part, radius, hint, t_part)
        .map(|h| (h.t, scene.part_pose * h.normal, Some(h.triangle)));
    match (part_hit, table_hit) {
        (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
        (a, b) => a.or(b),
    }
}

/// Ball vs the table-top plane `z = top` (the table is larger than anything on it).
fn table_sweep(top: f64, pos: &Point, motion: &Vector, radius: f64) -> Option<(f64, Vector)> {
    if motion.z >= 0.0 {
        return None;
    }
    let gap = pos.z - radius - top;
    let t = (gap / -motion.z).max(0.0);
    // (a proxy already at the top, gap ≤ 0, stops at once: t = 0)
    (t <= 1.0).then_some((t, Vector::z()))
}

/// The point nearest `hip` that keeps in front of every plane through `pos` (normals
/// `planes`): the god-object's constrained goal, by trying the active sets in order.
pub fn constrained_goal(hip: &Point, pos: &Point, planes: &[Vector]) -> Point {
    let feasible = |x: &Point| planes.iter().all(|n| n.dot(&(x - pos)) >= -1.0e-12);
    if feasible(hip) {
        return *hip;
    }
    let mut best: Option<Point> = None;
    let mut consider = |x: Point| {
        if feasible(&x) && best.is_none_or(|b| (x - hip).norm() < (b - hip).norm()) {
            best = Some(x);
        }
    };
    for n in planes {
        consider(hip - n * n.dot(&(hip - pos)));
    }
    for i in 0..planes.len() {
        for j in i + 1..planes.len() {
            if let Some(dir) = planes[i].cross(&planes[j]).try_normalize(1.0e-9) {
                consider(pos + dir * dir.dot(&(hip - pos)));
            }
        }
    }
    best.unwrap_or(*pos)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goal_projects_on_one_plane_and_two() {
        let pos = Point::new(0.0, 0.0, 0.0);
        let hip = Point::new(1.0, 2.0, -3.0);
        let g = constrained_goal(&hip, &pos, &[Vector::z()]);
        assert!((g - Point::new(1.0, 2.0, 0.0)).norm() < 1e-12);
        // a corner: floor and a wall facing -x
        let g = constrained_goal(
            &Point::new(2.0, 2.0, -3.0),
            &pos,
            &[Vector::z(), -Vector::x()],
        );
        assert!((g - Point::new(0.0, 2.0, 0.0)).norm() < 1e-12);
        // a hip in front of every plane is the goal itself
        let free = Point::new(-1.0, 0.0, 1.0);
        assert_eq!(
            constrained_goal(&free, &pos, &[Vector::z(), -Vector::x()]),
            free
        );
        // three planes: stay
        let g = constrained_goal(
            &Point::new(2.0, -2.0, -3.0),
            &pos,
            &[Vector::z(), -Vector::x(), Vector::y()],
        );
        assert!((g - pos).norm() < 1e-12);
    }

    #[test]
    fn table_sweep_stops_the_ball_on_the_top() {
        let (t, n) = table_sweep(
            0.0,
            &Point::new(0.0, 0.0, 3.0),
            &Vector::new(0.0, 0.0, -4.0),
            1.0,
        )
        .unwrap();
        assert!((t - 0.5).abs() < 1e-12 && n == Vector::z());
        assert!(table_sweep(
            0.0,
            &Point::new(0.0, 0.0, 3.0),
            &Vector::new(0.0, 0.0, -1.0),
            1.0
        )
        .is_none());
        assert!(table_sweep(
            0.0,
            &Point::new(0.0, 0.0, 3.0),
            &Vector::new(0.0, 0.0, 1.0),
            1.0
        )
        .is_none());
    }
}
