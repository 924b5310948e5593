//! Workspace mapping between a device's frame (mm) and the machine frame, and the clutch
//! that lets the operator re-centre the workspace, as haptic users expect.
//!
//! `machine = scale · R · device + offset` for positions, `scale · R · v` for velocities,
//! and `device_force = Rᵀ · machine_force` (forces are not scaled: the operator feels the
//! force the servo computed). `R` is a signed axis permutation given as, for each machine
//! axis, the device axis it follows (`"x,-z,y"`: machine x = device x, machine y = −device
//! z, machine z = device y).

use crate::math::{Point, Vector};
use crate::na::Matrix3;

/// Device frame → machine frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorkspaceMap {
    /// Machine mm per device mm.
    pub scale: f64,
    /// Signed axis permutation, device → machine.
    pub rotation: Matrix3<f64>,
    /// Machine position of the device origin, mm.
    pub offset: Vector,
}

/// An axis specification that is not a signed permutation of x, y, z.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("bad axis mapping `{0}`: expected three of x, y, z, each once, optionally signed (e.g. `x,-z,y`)")]
pub struct AxesError(pub String);

impl WorkspaceMap {
    /// Identity axes, scale 1, the device origin at `offset`.
    pub fn identity(offset: Vector) -> WorkspaceMap {
        WorkspaceMap {
            scale: 1.0,
            rotation: Matrix3::identity(),
            offset,
        }
    }

    /// A map from an axis string such as `"x,-z,y"` (see the module docs).
    pub fn with_axes(axes: &str, scale: f64, offset: Vector) -> Result<WorkspaceMap, AxesError> {
        Ok(WorkspaceMap {
            scale,
            rotation: parse_axes(axes)?,
            offset,
        })
    }

    /// OpenHaptics devices: x right, y up, z towards the operator (HD API frame) → machine
    /// x right, y away from the operator, z up.
    pub fn openhaptics(offset: Vector) -> WorkspaceMap {
        WorkspaceMap {
            scale: 1.0,
            rotation: axes_matrix(AXES_OPENHAPTICS),
            offset,
        }
    }

    /// Force Dimension devices: x towards the operator, y right, z up (DHD frame) → machine.
    pub fn dhd(offset: Vector) -> WorkspaceMap {
        WorkspaceMap {
            scale: 1.0,
            rotation: axes_matrix(AXES_DHD),
            offset,
        }
    }

    /// A device position (mm, device frame) in the machine frame.
    pub fn position(&self, device_mm: &Point) -> Point {
        Point::from(self.rotation * device_mm.coords * self.scale + self.offset)
    }

    /// A device velocity (mm/s) in the machine frame.
    pub fn velocity(&self, device: &Vector) -> Vector {
        self.rotation * device * self.scale
    }

    /// A machine-frame force in the device frame.
    pub fn force_to_device(&self, machine: &Vector) -> Vector {
        self.rotation.transpose() * machine
    }

    /// Moves the offset so that `device_mm` maps to `machine` (re-centring).
    pub fn recentre(&mut self, device_mm: &Point, machine: &Point) {
        self.offset = machine.coords - self.rotation * device_mm.coords * self.scale;
    }
}

/// Axis string of [`WorkspaceMap::openhaptics`].
pub const AXES_OPENHAPTICS: [(usize, f64); 3] = [(0, 1.0), (2, -1.0), (1, 1.0)];
/// Axis string of [`WorkspaceMap::dhd`]: machine x = device y, machine y = −device x.
pub const AXES_DHD: [(usize, f64); 3] = [(1, 1.0), (0, -1.0), (2, 1.0)];

fn axes_matrix(axes: [(usize, f64); 3]) -> Matrix3<f64> {
    let mut m = Matrix3::zeros();
    for (row, (col, sign)) in axes.iter().enumerate() {
        m[(row, *col)] = *sign;
    }
    m
}

/// Parses `"x,-z,y"` into the device → machine rotation.
pub fn parse_axes(s: &str) -> Result<Matrix3<f64>, AxesError> {
    let err = || AxesError(s.to_string());
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(err());
    }
    let mut axes = [(0usize, 1.0f64); 3];
    let mut seen = [false; 3];
    for (i, p) in parts.iter().enumerate() {
        let (sign, name) = match p.strip_prefix('-') {
            Some(rest) => (-1.0, rest),
            None => (1.0, p.strip_prefix('+').unwrap_or(p)),
        };
        let col = match name {
            "x" | "X" => 0,
            "y" | "Y" => 1,
            "z" | "Z" => 2,
            _ => return Err(err()),
        };
        if seen[col] {
            return Err(err());
        }
        seen[col] = true;
        axes[i] = (col, sign);
    }
    Ok(axes_matrix(axes))
}

/// The clutch: while its button is held the machine-frame HIP stays where it was and the
/// force is zero, so the operator can move the stylus back to a comfortable spot; on
/// release the map is re-centred so that the HIP continues from where it stopped.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Clutch {
    /// The machine HIP frozen while clutched.
    held: Option<Point>,
}

impl Clutch {
    /// True while the clutch is engaged.
    pub fn engaged(&self) -> bool {
        self.held.is_some()
    }

    /// Applies the clutch to one reading: returns the machine-frame position and velocity
    /// to report. `pressed` is the clutch button's state this tick.
    pub fn apply(
        &mut self,
        map: &mut WorkspaceMap,
        pressed: bool,
        device_mm: &Point,
        device_vel: &Vector,
    ) -> (Point, Vector) {
        match (self.held, pressed) {
            (None, false) => (map.position(device_mm), map.velocity(device_vel)),
            (None, true) => {
                let p = map.position(device_mm);
                self.held = Some(p);
                (p, Vector::zeros())
            }
            (Some(p), true) => (p, Vector::zeros()),
            (Some(p), false) => {
                map.recentre(device_mm, &p);
                self.held = None;
                (p, map.velocity(device_vel))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_string_and_presets_agree_and_round_trip_forces() {
        let m = WorkspaceMap::with_axes("x,-z,y", 2.0, Vector::new(1.0, 2.0, 3.0)).unwrap();
        assert_eq!(
            m.rotation,
            WorkspaceMap::openhaptics(Vector::zeros()).rotation
        );
        // device y (up) is machine z, device z (towards the operator) is machine −y
        let p = m.position(&Point::new(1.0, 10.0, 5.0));
        assert_eq!(p, Point::new(1.0 + 2.0, 2.0 - 10.0, 3.0 + 20.0));
        let f = Vector::new(0.3, -1.2, 2.5);
        let back = m.rotation * m.force_to_device(&f);
        assert!((back - f).norm() < 1e-12);
        assert!(parse_axes("x,x,y").is_err());
        assert!(parse_axes("x,y").is_err());
        assert!(parse_axes("x,y,w").is_err());
        let dhd = WorkspaceMap::with_axes("y,-x,z", 1.0, Vector::zeros()).unwrap();
        assert_eq!(dhd.rotation, WorkspaceMap::dhd(Vector::zeros()).rotation);
    }

    #[test]
    fn clutch_freezes_the_hip_and_recentres_on_release() {
        let mut map = WorkspaceMap::identity(Vector::new(0.0, 0.0, 100.0));
        let mut c = Clutch::default();
        let v = Vector::new(1.0, 0.0, 0.0);
        let (p0, _) = c.apply(&mut map, false, &Point::new(5.0, 0.0, 0.0), &v);
        assert_eq!(p0, Point::new(5.0, 0.0, 100.0));
        let (p1, v1) = c.apply(&mut map, true, &Point::new(6.0, 0.0, 0.0), &v);
        assert_eq!(p1, Point::new(6.0, 0.0, 100.0));
        assert_eq!(v1, Vector::zeros());
        assert!(c.engaged());
        // the hand moves back 40 mm while clutched: the HIP does not move
        let (p2, _) = c.apply(&mut map, true, &Point::new(-34.0, 0.0, 0.0), &v);
        assert_eq!(p2, p1);
        // release: the HIP continues from where it was, and follows the hand from there
        let (p3, _) = c.apply(&mut map, false, &Point::new(-34.0, 0.0, 0.0), &v);
        assert_eq!(p3, p1);
        let (p4, _) = c.apply(&mut map, false, &Point::new(-30.0, 0.0, 0.0), &v);
        assert!((p4 - Point::new(10.0, 0.0, 100.0)).norm() < 1e-12);
    }
}
