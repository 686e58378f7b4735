//! Embeds the front end: every file under `web/` becomes an entry of `FILES` (its path
//! relative to `web/`, and its bytes through `include_bytes!`), so `cargo build` alone builds
//! the console with its pages and nothing is read from disk at run time.

// A build script talks to cargo through its standard output.
#![allow(clippy::print_stdout)]

use std::path::{Path, PathBuf};

fn collect(dir: &Path, base: &Path, out: &mut Vec<(String, PathBuf)>) -> std::io::Result<()> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)?.collect::<Result<_, _>>()?;
    entries.sort_by_key(|e| e.file_name());
    for entry in entries {
        let path = entry.path();
        if entry.file_name().to_string_lossy().starts_with('.') {
            continue;
        }
        if entry.file_type()?.is_dir() {
            collect(&path, base, out)?;
        } else if let Ok(relative) = path.strip_prefix(base) {
            let name = relative.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/");
            out.push((name, path.clone()));
        }
    }
    Ok(())
}

fn main() -> std::io::Result<()> {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").map_err(std::io::Error::other)?);
    let web = manifest.join("../../web").canonicalize()?;
    let mut files = Vec::new();
    collect(&web, &web, &mut files)?;
    println!("cargo:rerun-if-changed={}", web.display());
    let mut code = String::from(
        "/// The front end's files: path under `web/`, bytes.\npub(crate) static FILES: &[(&str, &[u8])] = &[\n",
    );
    for (name, path) in &files {
        println!("cargo:rerun-if-changed={}", path.display());
        code.push_str(&format!("    ({name:?}, include_bytes!({:?})),\n", path.display().to_string()));
    }
    code.push_str("];\n");
    let out = PathBuf::from(std::env::var("OUT_DIR").map_err(std::io::Error::other)?).join("web_files.rs");
    std::fs::write(out, code)
}
