//! Finding and loading a vendor library at run time, with an error that says which file
//! was looked for and where.

use std::path::{Path, PathBuf};

use libloading::Library;

use super::DeviceError;

/// Where a vendor library may be.
#[derive(Clone, Copy, Debug)]
pub struct LibrarySpec {
    /// Vendor API name for messages ("OpenHaptics HD", "Force Dimension DHD").
    pub api: &'static str,
    /// File names to try, most specific last (the first is the one named in messages).
    pub file_names: &'static [&'static str],
    /// Environment variable that may hold the library's full path.
    pub env_var: &'static str,
    /// Folders searched before the system loader's own path.
    pub dirs: &'static [&'static str],
}

/// A loaded library and the path (or bare name) it was loaded from.
pub struct LoadedLibrary {
    pub library: Library,
    pub path: PathBuf,
}

impl LibrarySpec {
    /// Loads the library: `explicit` (a `--lib PATH`) alone when given; otherwise the
    /// environment variable, then each folder, then the system loader's search path.
    pub fn load(&self, explicit: Option<&Path>) -> Result<LoadedLibrary, DeviceError> {
        if let Some(p) = explicit {
            if !p.exists() {
                return Err(DeviceError::LibraryNotFound {
                    message: format!("{} library: {} does not exist", self.api, p.display()),
                });
            }
            return open(p).map_err(|e| DeviceError::LibraryNotFound {
                message: format!("{} library: cannot load {}: {e}", self.api, p.display()),
            });
        }
        let mut failures = Vec::new();
        if let Some(p) = std::env::var_os(self.env_var) {
            let p = PathBuf::from(p);
            match open(&p) {
                Ok(lib) => return Ok(lib),
                Err(e) => failures.push(format!("{}: {e}", p.display())),
            }
        }
        for dir in self.dirs {
            for name in self.file_names {
                let p = Path::new(dir).join(name);
                if p.exists() {
                    match open(&p) {
                        Ok(lib) => return Ok(lib),
                        Err(e) => failures.push(format!("{}: {e}", p.display())),
                    }
                }
            }
        }
        for name in self.file_names {
            if let Ok(lib) = open(Path::new(name)) {
                return Ok(lib);
            }
        }
        Err(DeviceError::LibraryNotFound {
            message: self.not_found_message(&failures),
        })
    }

    /// The message for a library that could not be found anywhere.
    fn not_found_message(&self, failures: &[String]) -> String {
        let env = match std::env::var_os(self.env_var) {
            Some(v) => format!("${} ({})", self.env_var, Path::new(&v).display()),
            None => format!("${} (unset)", self.env_var),
        };
        let ld = std::env::var("LD_LIBRARY_PATH").unwrap_or_default();
        let mut m = format!(
            "{} library not found: looked for {} (also {}) in {}, {}, and the system library path \
             (LD_LIBRARY_PATH={:?} and the loader's cache); install the vendor's SDK, set ${} \
             or pass --lib PATH",
            self.api,
            self.file_names[0],
            self.file_names[1..].join(", "),
            env,
            self.dirs.join(", "),
            ld,
            self.env_var,
        );
        if !failures.is_empty() {
            m.push_str(&format!(
                "; found but could not load: {}",
                failures.join("; ")
            ));
        }
        m
    }
}

fn open(p: &Path) -> Result<LoadedLibrary, libloading::Error> {
    // SAFETY: loading a vendor library runs its initialisers; that is what the user asked
    // for by choosing this backend (or pointing --lib at it).
    let library = unsafe { Library::new(p) }?;
    Ok(LoadedLibrary {
        library,
        path: p.to_path_buf(),
    })
}

/// Looks up `name` and copies the function pointer out.
///
/// # Safety
/// `T` must be the function's true C signature.
pub unsafe fn symbol<T: Copy>(lib: &LoadedLibrary, name: &str) -> Result<T, DeviceError> {
    let mut bytes = name.as_bytes().to_vec();
    bytes.push(0);
    // SAFETY: the caller guarantees the signature.
    match unsafe { lib.library.get::<T>(&bytes) } {
        Ok(s) => Ok(*s),
        Err(e) => Err(DeviceError::MissingSymbol {
            library: lib.path.display().to_string(),
            symbol: name.to_string(),
            detail: e.to_string(),
        }),
    }
}
