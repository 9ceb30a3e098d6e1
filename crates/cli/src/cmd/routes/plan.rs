//! Shared by the routes subcommands: maps per town, loaded once, from a maps folder.

use anyhow::Context;
use priboot_map::Map;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// `<dir>/<Town>.xodr` for a town.
pub fn map_path(dir: &Path, town: &str) -> PathBuf {
    dir.join(format!("{town}.xodr"))
}

/// Loads each town's map once; a town without a file in the folder is `None`.
pub struct Maps {
    dir: PathBuf,
    maps: BTreeMap<String, Option<Map>>,
}

impl Maps {
    pub fn new(dir: &Path) -> anyhow::Result<Maps> {
        if !dir.is_dir() {
            anyhow::bail!("--maps {}: not a folder", dir.display());
        }
        Ok(Maps {
            dir: dir.to_path_buf(),
            maps: BTreeMap::new(),
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Load `town` if it has a file; an unreadable or invalid file is an error.
    pub fn load(&mut self, town: &str) -> anyhow::Result<()> {
        if self.maps.contains_key(town) {
            return Ok(());
        }
        let path = map_path(&self.dir, town);
        let map = if path.is_file() {
            Some(Map::from_file(&path).with_context(|| format!("loading the map of {town}"))?)
        } else {
            None
        };
        self.maps.insert(town.to_string(), map);
        Ok(())
    }

    pub fn get(&self, town: &str) -> Option<&Map> {
        self.maps.get(town).and_then(Option::as_ref)
    }
}
