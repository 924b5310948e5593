//! Probe, stylus and machine catalogs (RON, bundled from `assets/catalog.ron`).
//!
//! A catalog lists styli, extensions, probes, heads and machines by name; a probe
//! assembly is chosen by naming one probe, one stylus and optionally one extension
//! ([`Catalog::assembly`]). All numbers are millimetres; `modulus_e` is N/mm².
//! Catalogs are validated on load (positive finite sizes, shaft thinner than the tip
//! ball, unique names, at least one stylus, probe, head and machine).

use super::frame::MachineFrame;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};

/// The catalog shipped with HVCMM.
const BUNDLED_RON: &str = include_str!("../../assets/catalog.ron");

/// A stylus: ruby (or similar) tip ball on a cylindrical shaft.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StylusSpec {
    pub name: String,
    /// Tip-ball diameter, mm.
    pub tip_diameter: f64,
    /// Shaft diameter, mm (smaller than the tip ball).
    pub shaft_diameter: f64,
    /// Tip-ball centre to the mounting face, mm.
    pub length: f64,
    /// Young's modulus of the shaft, N/mm² (steel ≈ 210000, tungsten carbide ≈ 600000).
    pub modulus_e: f64,
}

/// A cylindrical stylus extension between the probe and the stylus.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExtensionSpec {
    pub name: String,
    pub diameter: f64,
    pub length: f64,
}

/// A touch-trigger probe body (TP20-like: ≈ ø13.5 × 50 mm including the stylus module).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    pub name: String,
    pub body_diameter: f64,
    /// Mounting face on the head to stylus mounting face, mm.
    pub body_length: f64,
}

/// An indexing probe head (PH10-like).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadSpec {
    pub name: String,
    /// A/B rotation centre to the probe mounting face, mm; the knuckle is a ball of this
    /// radius about the rotation centre.
    pub knuckle_radius: f64,
    /// The fixed (non-indexing) housing above the knuckle.
    pub housing_diameter: f64,
    pub housing_length: f64,
}

/// The moving bridge of a bridge CMM (for rendering).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BridgeSpec {
    /// Distance between the two legs' centre lines along X, mm.
    pub span_x: f64,
    /// Leg cross-section (x, y), mm.
    pub leg_section: [f64; 2],
    /// Beam cross-section (y depth, z height), mm; the beam spans the legs along X.
    pub beam_section: [f64; 2],
    /// Height of the beam's underside above the table top, mm.
    pub beam_bottom_z: f64,
}

/// A CMM. The machine frame's origin is the table-top centre.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MachineSpec {
    pub name: String,
    /// Table (x, y, thickness), mm.
    pub table_size: [f64; 3],
    /// Axis travel (x, y, z), mm.
    pub travel: [f64; 3],
    /// Ram cross-section (x, y), mm.
    pub ram_section: [f64; 2],
    /// Ram length, mm (it stands on the head housing).
    pub ram_length: f64,
    pub bridge: BridgeSpec,
}

/// Everything that can be put on the machine.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Catalog {
    pub styli: Vec<StylusSpec>,
    #[serde(default)]
    pub extensions: Vec<ExtensionSpec>,
    pub probes: Vec<ProbeSpec>,
    pub heads: Vec<HeadSpec>,
    pub machines: Vec<MachineSpec>,
}

/// The parts of one probe assembly, head to tip.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeAssemblySpec {
    pub head: HeadSpec,
    pub probe: ProbeSpec,
    pub extension: Option<ExtensionSpec>,
    pub stylus: StylusSpec,
}

/// Errors reading a catalog or picking from it.
#[derive(Debug, thiserror::Error)]
pub enum CatalogError {
    #[error("cannot read catalog {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
    #[error("unknown {kind} '{name}' (known: {})", .known.join(", "))]
    UnknownName {
        kind: &'static str,
        name: String,
        known: Vec<String>,
    },
}

impl Catalog {
    /// The catalog bundled into the binary (`assets/catalog.ron`, validated by a test).
    pub fn bundled() -> Catalog {
        match Catalog::parse(BUNDLED_RON, Path::new("<bundled catalog.ron>")) {
            Ok(c) => c,
            // The bundled file is part of the source tree and a unit test parses it.
            Err(e) => panic!("bundled catalog is broken: {e}"),
        }
    }

    /// Reads and validates a catalog file; parse errors name the file, line and column.
    pub fn load(path: &Path) -> Result<Catalog, CatalogError> {
        let text = std::fs::read_to_string(path).map_err(|source| CatalogError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Catalog::parse(&text, path)
    }

    /// Parses and validates catalog text; `path` is only used in error messages.
    pub fn parse(text: &str, path: &Path) -> Result<Catalog, CatalogError> {
        let catalog: Catalog = ron::from_str(text).map_err(|e| CatalogError::Parse {
            path: path.to_path_buf(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })?;
        catalog
            .validate()
            .map_err(|message| CatalogError::Invalid {
                path: path.to_path_buf(),
                message,
            })?;
        Ok(catalog)
    }

    /// Checks sizes, names and that every required list has an entry.
    pub fn validate(&self) -> Result<(), String> {
        non_empty("styli", &self.styli)?;
        non_empty("probes", &self.probes)?;
        non_empty("heads", &self.heads)?;
        non_empty("machines", &self.machines)?;
        unique("stylus", self.styli.iter().map(|s| s.name.as_str()))?;
        unique("extension", self.extensions.iter().map(|s| s.name.as_str()))?;
        unique("probe", self.probes.iter().map(|s| s.name.as_str()))?;
        unique("head", self.heads.iter().map(|s| s.name.as_str()))?;
        unique("machine", self.machines.iter().map(|s| s.name.as_str()))?;
        for s in &self.styli {
            let w = Where("stylus", &s.name);
            positive(&w, "tip_diameter", s.tip_diameter)?;
            positive(&w, "shaft_diameter", s.shaft_diameter)?;
            positive(&w, "length", s.length)?;
            positive(&w, "modulus_e", s.modulus_e)?;
            if s.shaft_diameter >= s.tip_diameter {
                return Err(format!(
                    "{w}: shaft_diameter {} must be smaller than tip_diameter {}",
                    s.shaft_diameter, s.tip_diameter
                ));
            }
            if s.length <= s.tip_diameter / 2.0 {
                return Err(format!(
                    "{w}: length {} must exceed the tip radius {}",
                    s.length,
                    s.tip_diameter / 2.0
                ));
            }
        }
        for e in &self.extensions {
            let w = Where("extension", &e.name);
            positive(&w, "diameter", e.diameter)?;
            positive(&w, "length", e.length)?;
        }
        for p in &self.probes {
            let w = Where("probe", &p.name);
            positive(&w, "body_diameter", p.body_diameter)?;
            positive(&w, "body_length", p.body_length)?;
        }
        for h in &self.heads {
            let w = Where("head", &h.name);
            positive(&w, "knuckle_radius", h.knuckle_radius)?;
            positive(&w, "housing_diameter", h.housing_diameter)?;
            positive(&w, "housing_length", h.housing_length)?;
        }
        for m in &self.machines {
            let w = Where("machine", &m.name);
            for (field, values) in [
                ("table_size", &m.table_size[..]),
                ("travel", &m.travel[..]),
                ("ram_section", &m.ram_section[..]),
                ("bridge.leg_section", &m.bridge.leg_section[..]),
                ("bridge.beam_section", &m.bridge.beam_section[..]),
            ] {
                for v in values {
                    positive(&w, field, *v)?;
                }
            }
            positive(&w, "ram_length", m.ram_length)?;
            positive(&w, "bridge.span_x", m.bridge.span_x)?;
            positive(&w, "bridge.beam_bottom_z", m.bridge.beam_bottom_z)?;
        }
        Ok(())
    }

    /// The assembly of the named probe, stylus and optional extension on the default
    /// (PH10-like) head. Unknown names give an error listing the known ones.
    pub fn assembly(
        &self,
        probe: &str,
        stylus: &str,
        extension: Option<&str>,
    ) -> Result<ProbeAssemblySpec, CatalogError> {
        let head = self.default_head();
        self.assembly_with_head(&head.name, probe, stylus, extension)
    }

    /// Like [`Catalog::assembly`] with the head named too.
    pub fn assembly_with_head(
        &self,
        head: &str,
        probe: &str,
        stylus: &str,
        extension: Option<&str>,
    ) -> Result<ProbeAssemblySpec, CatalogError> {
        let head = find("head", &self.heads, head, |h| &h.name)?;
        let probe = find("probe", &self.probes, probe, |p| &p.name)?;
        let stylus = find("stylus", &self.styli, stylus, |s| &s.name)?;
        let extension = match extension {
            Some(name) => Some(find("extension", &self.extensions, name, |e| &e.name)?.clone()),
            None => None,
        };
        Ok(ProbeAssemblySpec {
            head: head.clone(),
            probe: probe.clone(),
            extension,
            stylus: stylus.clone(),
        })
    }

    /// TP20 (or the first probe) with the first stylus, no extension, on the PH10 (or
    /// first) head. Falls back to the bundled catalog's entries for empty lists.
    pub fn default_assembly(&self) -> ProbeAssemblySpec {
        let bundled;
        let src = if self.styli.is_empty() || self.probes.is_empty() || self.heads.is_empty() {
            bundled = Catalog::bundled();
            &bundled
        } else {
            self
        };
        let probe = src
            .probes
            .iter()
            .find(|p| p.name.to_ascii_uppercase().starts_with("TP20"))
            .unwrap_or(&src.probes[0]);
        ProbeAssemblySpec {
            head: src.default_head().clone(),
            probe: probe.clone(),
            extension: None,
            stylus: src.styli[0].clone(),
        }
    }

    /// The named machine (the first one for `None`) as a [`MachineFrame`].
    pub fn machine(&self, name: Option<&str>) -> Result<MachineFrame, CatalogError> {
        let spec = match name {
            Some(n) => find("machine", &self.machines, n, |m| &m.name)?,
            None => self
                .machines
                .first()
                .ok_or_else(|| CatalogError::UnknownName {
                    kind: "machine",
                    name: "(default)".into(),
                    known: Vec::new(),
                })?,
        };
        Ok(MachineFrame::new(spec))
    }

    /// Names of all styli, for menus and error messages.
    pub fn stylus_names(&self) -> Vec<&str> {
        self.styli.iter().map(|s| s.name.as_str()).collect()
    }

    /// The PH10-like head, else the first head. Panics only on an empty head list,
    /// which [`Catalog::validate`] rejects and `default_assembly` avoids.
    fn default_head(&self) -> &HeadSpec {
        self.heads
            .iter()
            .find(|h| h.name.to_ascii_uppercase().starts_with("PH10"))
            .unwrap_or(&self.heads[0])
    }
}

impl Default for Catalog {
    fn default() -> Self {
        Catalog::bundled()
    }
}

/// Exact name match first, then case-insensitive.
fn find<'a, T>(
    kind: &'static str,
    items: &'a [T],
    name: &str,
    name_of: impl Fn(&T) -> &String,
) -> Result<&'a T, CatalogError> {
    items
        .iter()
        .find(|t| name_of(t) == name)
        .or_else(|| items.iter().find(|t| name_of(t).eq_ignore_ascii_case(name)))
        .ok_or_else(|| CatalogError::UnknownName {
            kind,
            name: name.to_string(),
            known: items.iter().map(|t| name_of(t).clone()).collect(),
        })
}

/// "stylus 'name'" in validation messages.
struct Where<'a>(&'static str, &'a str);

impl fmt::Display for Where<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} '{}'", self.0, self.1)
    }
}

fn positive(w: &Where, field: &str, v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("{w}: {field} = {v} must be a positive number"))
    }
}

fn non_empty<T>(list: &str, items: &[T]) -> Result<(), String> {
    if items.is_empty() {
        Err(format!("the catalog lists no {list}"))
    } else {
        Ok(())
    }
}

fn unique<'a>(kind: &str, names: impl Iterator<Item = &'a str>) -> Result<(), String> {
    let mut seen = std::collections::HashSet::new();
    for n in names {
        if !seen.insert(n) {
            return Err(format!("{kind} name '{n}' appears twice"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_catalog_parses_and_has_the_required_entries() {
        let c = Catalog::parse(BUNDLED_RON, Path::new("catalog.ron")).unwrap();
        assert!(c.probes.iter().any(|p| p.name.starts_with("TP20")));
        assert!(c.heads.iter().any(|h| h.name.starts_with("PH10")));
        assert!(c.styli.len() >= 2 && !c.extensions.is_empty());
        // The worked example: r = 2 mm shaft, L = 100 mm.
        assert!(c
            .styli
            .iter()
            .any(|s| s.shaft_diameter == 4.0 && s.length == 100.0));
        let d = c.default_assembly();
        assert!(d.probe.name.starts_with("TP20"));
        assert_eq!(d.stylus, c.styli[0]);
        assert!(d.extension.is_none());
        let m = c.machine(None).unwrap();
        assert_eq!(m.table_top_z(), 0.0);
    }

    #[test]
    fn bad_file_reports_line_and_column() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("broken.ron");
        // Line 3 has a missing comma; the error must point there.
        std::fs::write(
            &path,
            "(\n    styli: [\n        (name: \"x\" tip_diameter: 2.0),\n    ],\n)\n",
        )
        .unwrap();
        match Catalog::load(&path) {
            Err(CatalogError::Parse {
                path: p,
                line,
                column,
                ..
            }) => {
                assert_eq!(p, path);
                assert_eq!(line, 3);
                assert!(column > 10, "column {column}");
                let msg = Catalog::load(&path).unwrap_err().to_string();
                assert!(msg.contains("broken.ron:3:"), "{msg}");
            }
            other => panic!("expected a parse error, got {other:?}"),
        }
    }

    #[test]
    fn missing_file_and_invalid_numbers_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        assert!(matches!(
            Catalog::load(&dir.path().join("nope.ron")),
            Err(CatalogError::Io { .. })
        ));
        let text = BUNDLED_RON.replace("shaft_diameter: 1.4", "shaft_diameter: 2.5");
        let err = Catalog::parse(&text, Path::new("c.ron")).unwrap_err();
        assert!(
            matches!(err, CatalogError::Invalid { .. }) && err.to_string().contains("shaft"),
            "{err}"
        );
    }

    #[test]
    fn unknown_names_list_the_known_ones() {
        let c = Catalog::bundled();
        let s = &c.styli[1].name;
        let ok = c.assembly("tp200", s, Some(&c.extensions[0].name)).unwrap();
        assert_eq!(ok.probe.name, "TP200");
        assert_eq!(&ok.stylus.name, s);
        assert_eq!(ok.extension.as_ref(), Some(&c.extensions[0]));
        let err = c.assembly("TP20", "no such stylus", None).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("no such stylus"), "{msg}");
        for known in c.stylus_names() {
            assert!(msg.contains(known), "{msg} lacks {known}");
        }
        assert!(c.assembly("TP99", s, None).is_err());
        assert!(c.assembly("TP20", s, Some("nope")).is_err());
        assert!(c.machine(Some("nope")).is_err());
    }
}
