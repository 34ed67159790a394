//! The train library: vehicles and trains kept in a directory of TOML files (`trains/` in the
//! repository), referenced by id from any inventory.
//!
//! Each `*.toml` file of the directory holds `[[vehicle]]` and `[[train]]` tables of exactly the
//! inventory's shapes (see [`super::inventory`]), plus an optional `[library]` table (`name`,
//! `description`). The files are read in name order; a train may use a vehicle of any file of
//! the library. Ids are unique across the library, and an inventory that defines an id the
//! library also defines is an error naming both files
//! ([`super::inventory::load_with_library`]). Every error names file, line, key and what was
//! expected, as the inventory's do.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use super::inventory::{check_unique, validate_train, validate_vehicle, Ctx, RawTrain, RawVehicle};
use super::{Train, Vehicle};
use crate::error::{Error, Result};

/// The default library directory, relative to the working directory (`--trains DIR`).
pub const DEFAULT_DIR: &str = "trains";

/// A loaded train library.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainLibrary {
    /// The directory it was read from.
    pub dir: PathBuf,
    /// Its files, in load order.
    pub files: Vec<PathBuf>,
    /// Every vehicle with its file, in load order.
    pub vehicles: Vec<(Vehicle, PathBuf)>,
    /// Every train with its file, in load order; a train's coaches index
    /// [`TrainLibrary::vehicles`].
    pub trains: Vec<(Train, PathBuf)>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLibraryFile {
    /// Read for validation (unknown keys are errors); not kept.
    #[serde(default)]
    #[allow(dead_code)]
    library: Option<RawLibraryMeta>,
    #[serde(default, rename = "vehicle")]
    vehicles: Vec<Spanned<RawVehicle>>,
    #[serde(default, rename = "train")]
    trains: Vec<Spanned<RawTrain>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLibraryMeta {
    #[allow(dead_code)]
    name: Option<String>,
    #[allow(dead_code)]
    description: Option<String>,
}

impl TrainLibrary {
    /// Reads every `*.toml` file of `dir` (sorted by name).
    ///
    /// # Errors
    /// [`Error::Io`] if the directory or a file cannot be read; [`Error::Input`] naming file,
    /// line and key for a syntax error, an unknown key, an out-of-range value, a train using a
    /// vehicle no library file defines, or an id defined twice (naming both files).
    pub fn load_dir(dir: &Path) -> Result<Self> {
        let entries = std::fs::read_dir(dir).map_err(|source| Error::Io {
            action: "read the train library directory",
            path: dir.to_path_buf(),
            source,
        })?;
        let mut files = Vec::new();
        for e in entries {
            let e = e.map_err(|source| Error::Io {
                action: "read the train library directory",
                path: dir.to_path_buf(),
                source,
            })?;
            let p = e.path();
            if p.extension().is_some_and(|x| x == "toml") && p.is_file() {
                files.push(p);
            }
        }
        files.sort();
        let mut sources = Vec::with_capacity(files.len());
        for f in &files {
            let src = std::fs::read_to_string(f).map_err(|source| Error::Io {
                action: "read",
                path: f.clone(),
                source,
            })?;
            sources.push(src);
        }
        Self::parse(dir, &files, &sources)
    }

    /// Parses library files given as (path, text) pairs; `dir` is recorded as the library's
    /// directory. See [`TrainLibrary::load_dir`].
    ///
    /// # Errors
    /// As [`TrainLibrary::load_dir`], without the I/O errors.
    pub fn parse(dir: &Path, files: &[PathBuf], sources: &[String]) -> Result<Self> {
        let mut raws = Vec::with_capacity(files.len());
        for (path, src) in files.iter().zip(sources) {
            let cx = Ctx { path, src };
            let raw: RawLibraryFile = toml::from_str(src).map_err(|e| {
                cx.err_at(
                    e.span().map(|s| s.start),
                    String::new(),
                    format!("invalid train library TOML: {}", e.message()),
                )
            })?;
            raws.push(raw);
        }
        let mut lib = TrainLibrary {
            dir: dir.to_path_buf(),
            files: files.to_vec(),
            vehicles: Vec::new(),
            trains: Vec::new(),
        };
        // Vehicles of every file first, so that a train may use any of them.
        for ((path, src), raw) in files.iter().zip(sources).zip(&raws) {
            let cx = Ctx { path, src };
            for (i, v) in raw.vehicles.iter().enumerate() {
                let vehicle = validate_vehicle(&cx, i, v)?;
                lib.check_not_defined(&cx, "vehicle", &vehicle.id, &v.get_ref().id)?;
                lib.vehicles.push((vehicle, path.clone()));
            }
        }
        let vehicles: Vec<Vehicle> = lib.vehicles.iter().map(|(v, _)| v.clone()).collect();
        for ((path, src), raw) in files.iter().zip(sources).zip(&raws) {
            let cx = Ctx { path, src };
            for (i, t) in raw.trains.iter().enumerate() {
                let train = validate_train(&cx, i, t, &vehicles)?;
                lib.check_not_defined(&cx, "train", &train.id, &t.get_ref().id)?;
                lib.trains.push((train, path.clone()));
            }
        }
        Ok(lib)
    }

    /// The library train with this id and its file.
    #[must_use]
    pub fn train(&self, id: &str) -> Option<(&Train, &Path)> {
        self.trains
            .iter()
            .find(|(t, _)| t.id == id)
            .map(|(t, f)| (t, f.as_path()))
    }

    /// An error at `at` (in the file of `cx`) if the library already defines a `what`
    /// (`"vehicle"` or `"train"`) with this id, naming the library file that does.
    pub(super) fn check_not_defined(
        &self,
        cx: &Ctx<'_>,
        what: &str,
        id: &str,
        at: &Spanned<String>,
    ) -> Result<()> {
        let defined: Vec<(&String, &PathBuf)> = match what {
            "vehicle" => self.vehicles.iter().map(|(v, f)| (&v.id, f)).collect(),
            _ => self.trains.iter().map(|(t, f)| (&t.id, f)).collect(),
        };
        // Twice in one file: the inventory's own duplicate check.
        check_unique(
            cx,
            defined
                .iter()
                .filter(|(_, f)| f.as_path() == cx.path)
                .map(|(i, _)| *i),
            id,
            at,
            what,
        )?;
        if let Some((_, file)) = defined.iter().find(|(i, _)| i.as_str() == id) {
            return Err(cx.err_at(
                Some(at.span().start),
                format!("{what}.id"),
                format!(
                    "{what} id {id:?} is defined both here and in the train library file {}: ids \
                     must be unique across the inventory and the library (rename one)",
                    file.display()
                ),
            ));
        }
        Ok(())
    }
}

/// The library for a command: `dir` if given (it must exist), else [`DEFAULT_DIR`] if it exists
/// in the working directory, else none.
///
/// # Errors
/// As [`TrainLibrary::load_dir`]; an explicitly given directory that does not exist.
pub fn load_for_command(dir: Option<&Path>) -> Result<Option<TrainLibrary>> {
    match dir {
        Some(d) => TrainLibrary::load_dir(d).map(Some),
        None => {
            let d = Path::new(DEFAULT_DIR);
            if d.is_dir() {
                TrainLibrary::load_dir(d).map(Some)
            } else {
                Ok(None)
            }
        }
    }
}
