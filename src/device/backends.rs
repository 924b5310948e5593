//! The device backends by name, and which of them can run on this machine.

use std::path::Path;

use super::dhd::{DhdDevice, DhdOptions};
use super::mapping::WorkspaceMap;
use super::openhaptics::{HdDevice, HdOptions};
use super::raw::MappedDevice;
use super::{dhd, openhaptics, DeviceError, HapticDevice};
use crate::math::Vector;

/// Backend names, in the order `hvcmm devices` lists them.
pub const NAMES: [&str; 4] = ["scripted", "mouse", "openhaptics", "dhd"];

/// One backend and whether it is usable here.
#[derive(Clone, Debug, PartialEq)]
pub struct BackendInfo {
    pub name: &'static str,
    pub description: &'static str,
    /// `Ok(detail)` when usable (e.g. the library found), `Err(why not)` otherwise.
    pub available: Result<String, String>,
}

/// Every backend with its availability. Vendor libraries are only loaded (`dlopen`), no
/// device is opened.
pub fn list() -> Vec<BackendInfo> {
    let probe = |spec: &super::dynlib::LibrarySpec| match spec.load(None) {
        Ok(l) => Ok(format!("library {}", l.path.display())),
        Err(e) => Err(e.to_string()),
    };
    vec![
        BackendInfo {
            name: "scripted",
            description: "plays the bundled demo session's trajectory (no hardware)",
            available: Ok("built in".into()),
        },
        BackendInfo {
            name: "mouse",
            description:
                "virtual stylus driven by the GUI's cursor and wheel; forces shown, not felt",
            available: Ok("built in".into()),
        },
        BackendInfo {
            name: "openhaptics",
            description: "3D Systems Touch / Touch X / PHANToM through OpenHaptics (libHD)",
            available: probe(&openhaptics::LIBRARY),
        },
        BackendInfo {
            name: "dhd",
            description: "Force Dimension devices and the Falcon through the DHD API (libdhd)",
            available: probe(&dhd::LIBRARY),
        },
    ]
}

/// A vendor device (`openhaptics` or `dhd`) with its default axis mapping, the device
/// origin placed at `origin` (machine frame, mm). Not started yet.
pub fn open_vendor(
    name: &str,
    library: Option<&Path>,
    origin: Vector,
) -> Result<Box<dyn HapticDevice>, DeviceError> {
    match name {
        "openhaptics" => Ok(Box::new(MappedDevice::new(
            HdDevice::new(HdOptions {
                library: library.map(Path::to_path_buf),
                fallback_max_force: None,
            }),
            WorkspaceMap::openhaptics(origin),
        ))),
        "dhd" => Ok(Box::new(MappedDevice::new(
            DhdDevice::new(DhdOptions {
                library: library.map(Path::to_path_buf),
                fallback_max_force: None,
            }),
            WorkspaceMap::dhd(origin),
        ))),
        other => Err(DeviceError::Unknown(other.to_string())),
    }
}
