//! Resolving paths written inside configuration files: relative to the file
//! that names them, and never outside the project tree (docs/design.md §3).

use std::path::{Component, Path, PathBuf};

/// The project root of a file: the nearest ancestor holding both `missions/`
/// and `maps/`; else the file's own folder.
pub fn project_root_of(file: &Path) -> PathBuf {
    let abs = absolute(file);
    for dir in abs.ancestors().skip(1) {
        if dir.join("missions").is_dir() && dir.join("maps").is_dir() {
            return dir.to_path_buf();
        }
    }
    abs.parent().map(Path::to_path_buf).unwrap_or_default()
}

/// The project a file lies in, if any: the nearest ancestor holding both
/// `missions/` and `maps/`.
pub fn project_of(file: &Path) -> Option<PathBuf> {
    let abs = absolute(file);
    abs.ancestors()
        .skip(1)
        .find(|dir| dir.join("missions").is_dir() && dir.join("maps").is_dir())
        .map(Path::to_path_buf)
}

/// Whether `path`, every symbolic link followed, still lies inside `root`
/// (its links followed too). A path that cannot be resolved (it does not
/// exist yet) is judged by the lexical rule alone, elsewhere.
pub fn stays_inside(path: &Path, root: &Path) -> bool {
    match (std::fs::canonicalize(path), std::fs::canonicalize(root)) {
        (Ok(p), Ok(r)) => p.starts_with(r),
        _ => true,
    }
}

/// Why a path in a file cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PathError {
    #[error("`{written}` leaves the project tree ({root})")]
    OutsideProject { written: String, root: PathBuf },
    #[error("`{written}` does not exist (resolved to {resolved})")]
    Missing { written: String, resolved: PathBuf },
}

/// Resolves `written` relative to the folder of `from`, lexically normalised,
/// checking it stays inside `root` and exists.
pub fn resolve(from: &Path, written: &str, root: &Path) -> Result<PathBuf, PathError> {
    let base = absolute(from);
    let joined = base
        .parent()
        .map_or_else(|| PathBuf::from(written), |p| p.join(written));
    let resolved = normalise(&joined);
    let root = normalise(&absolute(root));
    if !resolved.starts_with(&root) {
        return Err(PathError::OutsideProject {
            written: written.to_string(),
            root: PathBuf::from("."),
        });
    }
    if !resolved.exists() {
        return Err(PathError::Missing {
            written: written.to_string(),
            resolved: relative_to(&resolved, &root),
        });
    }
    // Inside by its name, but a link may lead out: follow it.
    if !stays_inside(&resolved, &root) {
        return Err(PathError::OutsideProject {
            written: written.to_string(),
            root: PathBuf::from("."),
        });
    }
    Ok(resolved)
}

/// `path` shown relative to `root` when it is inside it.
pub fn relative_to(path: &Path, root: &Path) -> PathBuf {
    path.strip_prefix(root)
        .map_or_else(|_| path.to_path_buf(), Path::to_path_buf)
}

fn absolute(p: &Path) -> PathBuf {
    if p.is_absolute() {
        normalise(p)
    } else {
        std::env::current_dir().map_or_else(|_| p.to_path_buf(), |c| normalise(&c.join(p)))
    }
}

/// Removes `.` and folds `..` without touching the file system.
pub fn normalise(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

#[cfg(test)]
mod link_tests {
    use super::*;

    /// A link inside the tree to a file outside it is outside, by either
    /// route: named from a file, or read as found in the tree.
    #[cfg(unix)]
    #[test]
    fn a_link_out_of_the_tree_is_outside() {
        let base = std::env::temp_dir().join(format!("budde-links-{}", std::process::id()));
        let root = base.join("project");
        std::fs::create_dir_all(root.join("missions/profiles")).unwrap();
        std::fs::create_dir_all(root.join("maps")).unwrap();
        std::fs::write(base.join("secret.toml"), "x = 1\n").unwrap();
        std::fs::write(root.join("missions/profiles/inside.toml"), "x = 1\n").unwrap();
        std::os::unix::fs::symlink(
            base.join("secret.toml"),
            root.join("missions/profiles/out.toml"),
        )
        .unwrap();
        std::os::unix::fs::symlink(
            root.join("missions/profiles/inside.toml"),
            root.join("missions/profiles/in.toml"),
        )
        .unwrap();
        let mission = root.join("missions/m.toml");
        assert!(matches!(
            resolve(&mission, "profiles/out.toml", &root),
            Err(PathError::OutsideProject { .. })
        ));
        assert!(resolve(&mission, "profiles/in.toml", &root).is_ok());
        let out = root.join("missions/profiles/out.toml");
        assert_eq!(project_of(&out), Some(root.clone()));
        assert!(!stays_inside(&out, &root));
        assert!(stays_inside(&root.join("missions/profiles/in.toml"), &root));
        let _ = std::fs::remove_dir_all(&base);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_inside_and_rejects_outside() {
        let dir = tempfile::tempdir().expect("tempdir");
        let root = dir.path();
        std::fs::create_dir_all(root.join("missions/sites/s")).expect("mkdir");
        std::fs::create_dir_all(root.join("maps/s")).expect("mkdir");
        std::fs::write(root.join("maps/s/site.toml"), "").expect("write");
        let mission = root.join("missions/sites/s/m.toml");
        let ok = resolve(&mission, "../../../maps/s/site.toml", root).expect("inside");
        assert!(ok.ends_with("maps/s/site.toml"));
        assert!(matches!(
            resolve(&mission, "../../../../etc/passwd", root),
            Err(PathError::OutsideProject { .. })
        ));
        assert!(matches!(
            resolve(&mission, "../../../maps/s/none.toml", root),
            Err(PathError::Missing { .. })
        ));
        assert_eq!(project_root_of(&mission), normalise(root));
    }
}
