use std::path::Path;

use super::model::Scene;
use crate::error::SceneError;

/// Reads and parses a scene file (not yet validated: overrides may follow).
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
        path: path.to_owned(),
        source,
    })?;
    parse(path, &text)
}

/// Parses scene text; `path` is only used to locate errors.
pub fn parse(path: &Path, text: &str) -> Result<Scene, SceneError> {
    ron::Options::default()
        .from_str::<Scene>(text)
        .map_err(|e| SceneError::Parse {
            path: path.to_owned(),
            line: e.span.start.line,
            col: e.span.start.col,
            message: e.code.to_string(),
        })
}
