//! Looking file names up as the thesis's DOS files need: without regard to case, with `\` or
//! `/` between directories, and with a default extension.

use std::path::{Path, PathBuf};

use crate::Source;

/// The directory a file is in, `.` for a bare name (`Path::parent` gives `""` for it, which
/// cannot be listed).
pub fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    }
}

/// The file `name` relative to `dir` (or absolute), found without regard to case
/// (`Cilind_M.Def` finds `CILIND_M.DEF`). Both `/` and `\` separate directories. With
/// `default_extension`, a name without an extension is also tried with it (`PAINEL31` finds
/// `PAINEL31.DEF`). An exact match is preferred to a match in another case.
pub fn find(source: &dyn Source, dir: &Path, name: &str, default_extension: Option<&str>) -> Option<PathBuf> {
    let name = name.trim();
    let found = find_ignoring_case(source, dir, name);
    match (found, default_extension) {
        (Some(p), _) => Some(p),
        (None, Some(ext)) if Path::new(name).extension().is_none() => {
            find_ignoring_case(source, dir, &format!("{name}.{ext}"))
        }
        (None, _) => None,
    }
}

fn find_ignoring_case(source: &dyn Source, dir: &Path, name: &str) -> Option<PathBuf> {
    if name.is_empty() {
        return None;
    }
    let absolute = name.starts_with(['/', '\\']);
    let mut at = if absolute { PathBuf::from("/") } else { dir.to_path_buf() };
    let components: Vec<&str> = name.split(['/', '\\']).filter(|c| !c.is_empty() && *c != ".").collect();
    for (i, component) in components.iter().enumerate() {
        if *component == ".." {
            at.push("..");
            continue;
        }
        let exact = at.join(component);
        let last = i + 1 == components.len();
        if last && source.is_file(&exact) || !last && !source.entries(&exact).is_empty() {
            at = exact;
            continue;
        }
        let listed = source.entries(if at.as_os_str().is_empty() { Path::new(".") } else { &at });
        let entry = listed.iter().find(|e| e.eq_ignore_ascii_case(component))?;
        at = at.join(entry);
    }
    source.is_file(&at).then_some(at)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Disk, Memory};

    #[test]
    fn finds_without_regard_to_case_and_with_a_default_extension() {
        let memory = Memory::new().with_file("cells/thesis/PAINEL31.DEF", "x").with_file("cells/Sub/CILIND_M.DEF", "y");
        let dir = Path::new("cells");
        assert_eq!(find(&memory, dir, "thesis/painel31.def", None), Some(PathBuf::from("cells/thesis/PAINEL31.DEF")));
        assert_eq!(
            find(&memory, dir, "THESIS\\Painel31", Some("DEF")),
            Some(PathBuf::from("cells/thesis/PAINEL31.DEF"))
        );
        assert_eq!(find(&memory, dir, "sub/cilind_m.def", None), Some(PathBuf::from("cells/Sub/CILIND_M.DEF")));
        assert_eq!(find(&memory, dir, "thesis/PAINEL99", Some("DEF")), None);
        assert_eq!(find(&memory, dir, "", None), None);
    }

    #[test]
    fn a_bare_name_is_found_in_the_current_directory() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("PAINEL_1.DEF"), "x").unwrap();
        let disk = Disk::within(dir.path()).unwrap();
        let file = Path::new("PAINEL31.DEF");
        assert_eq!(parent_dir(file), Path::new("."));
        assert_eq!(find(&disk, parent_dir(file), "Painel_1.Def", None), Some(PathBuf::from("./PAINEL_1.DEF")));
    }
}
