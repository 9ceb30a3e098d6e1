//! The maps a dataset's logs were driven on, by town name (`<dir>/<Town>.xodr`, loaded
//! when first needed, or given directly).

use crate::error::{DatasetError, Result};
use priboot_map::Map;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Default)]
pub struct Maps {
    dir: Option<PathBuf>,
    loaded: HashMap<String, Arc<Map>>,
}

impl Maps {
    /// Maps read from `dir/<Town>.xodr`.
    pub fn from_dir(dir: impl Into<PathBuf>) -> Maps {
        Maps {
            dir: Some(dir.into()),
            loaded: HashMap::new(),
        }
    }

    /// No folder: only maps given with [`Maps::insert`].
    pub fn new() -> Maps {
        Maps::default()
    }

    pub fn insert(&mut self, town: impl Into<String>, map: Arc<Map>) {
        self.loaded.insert(town.into(), map);
    }

    /// The map of `town`; `needed_by` names the log in the error.
    pub fn get(&mut self, town: &str, needed_by: &str) -> Result<Arc<Map>> {
        if let Some(m) = self.loaded.get(town) {
            return Ok(Arc::clone(m));
        }
        let err = |detail: String| DatasetError::Map {
            town: town.to_string(),
            file: needed_by.to_string(),
            detail,
        };
        let Some(dir) = &self.dir else {
            return Err(err("no maps folder given and no map loaded for it".into()));
        };
        if town.is_empty() || town.contains(['/', '\\']) || town.starts_with('.') {
            return Err(err(format!("{town:?} is not a town name")));
        }
        let path = dir.join(format!("{town}.xodr"));
        if !path.is_file() {
            return Err(err(format!("{} does not exist", path.display())));
        }
        let map = Map::from_file(&path).map_err(|e| err(e.to_string()))?;
        let map = Arc::new(map);
        self.loaded.insert(town.to_string(), Arc::clone(&map));
        Ok(map)
    }
}
