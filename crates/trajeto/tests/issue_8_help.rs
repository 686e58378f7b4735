//! Issue 8, help and defaults: every argument and flag of every command has a help line,
//! every value is named or listed, and the defaults are the thesis's and the same everywhere.

mod common;

use common::{run, stdout};

/// The command paths (`["scene", "render"]`) of every command that does work.
fn leaf_commands() -> Vec<Vec<String>> {
    let mut leaves = Vec::new();
    let mut pending = vec![Vec::<String>::new()];
    while let Some(path) = pending.pop() {
        let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
        args.push("--help");
        let help = stdout(&run(&args, ""));
        let names = subcommands(&help);
        for name in &names {
            pending.push([path.clone(), vec![name.clone()]].concat());
        }
        if names.is_empty() {
            leaves.push(path);
        }
    }
    leaves.sort();
    leaves
}

/// The names in a help's `Commands:` section, but `help`.
fn subcommands(help: &str) -> Vec<String> {
    section(help, "Commands:")
        .iter()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|n| *n != "help")
        .map(str::to_string)
        .collect()
}

/// The lines of a help's section, up to the next blank-line-separated heading.
fn section<'a>(help: &'a str, heading: &str) -> Vec<&'a str> {
    help.lines().skip_while(|l| *l != heading).skip(1).take_while(|l| l.is_empty() || l.starts_with(' ')).collect()
}

/// One argument or flag of a help: its signature (`-o, --output <OUT.ref>`) and its text.
#[derive(Debug)]
struct Entry {
    signature: String,
    text: String,
}

/// The entries of an `Arguments:` or `Options:` section, in short (one line each) or long
/// (the text indented below) layout.
fn entries(lines: &[&str]) -> Vec<Entry> {
    let mut out: Vec<Entry> = Vec::new();
    for line in lines {
        let indent = line.len() - line.trim_start().len();
        let trimmed = line.trim();
        if indent <= 6 && (trimmed.starts_with('-') || trimmed.starts_with('<') || trimmed.starts_with('[')) {
            let (signature, text) = trimmed.split_once("  ").unwrap_or((trimmed, ""));
            out.push(Entry { signature: signature.to_string(), text: text.trim().to_string() });
        } else if let Some(last) = out.last_mut() {
            last.text.push(' ');
            last.text.push_str(trimmed);
        }
    }
    out
}

/// A value name that says nothing but the flag's own name (`--engine <ENGINE>`).
fn is_bare(flag: &str, value: &str) -> bool {
    flag.trim_start_matches('-').replace('-', "_").eq_ignore_ascii_case(value)
}

#[test]
fn every_argument_and_flag_is_explained_and_every_value_named_or_listed() {
    let leaves = leaf_commands();
    assert!(leaves.len() >= 17, "{leaves:?}");
    for path in leaves {
        let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
        args.push("--help");
        let help = stdout(&run(&args, ""));
        let arguments = entries(&section(&help, "Arguments:"));
        let options = entries(&section(&help, "Options:"));
        assert!(!options.is_empty(), "{path:?}:\n{help}");
        for e in arguments.iter().chain(&options) {
            assert!(!e.text.is_empty(), "{path:?}: `{}` has no help line", e.signature);
        }
        for a in &arguments {
            let name = a.signature.trim_matches(|c| "<>[].".contains(c));
            assert!(
                name.contains('.') || name.contains('|') || name.ends_with("_DEG"),
                "{path:?}: `{name}` names no kind"
            );
        }
        for o in &options {
            let Some((flags, value)) = o.signature.split_once(" <") else { continue };
            let flag = flags.split(", ").last().unwrap_or(flags);
            let value = value.split('>').next().unwrap_or(value);
            if is_bare(flag, value) {
                assert!(
                    o.text.to_lowercase().contains("possible values"),
                    "{path:?}: `{flag} <{value}>` lists no values"
                );
            }
            if flag == "--output" {
                assert!(value.contains('.'), "{path:?}: `-o <{value}>` names no file kind");
            }
        }
    }
}

/// The `[default: …]` of `flag` in `command`'s help.
fn default_of(command: &[&str], flag: &str) -> String {
    let help = stdout(&run(&[command, &["--help"]].concat(), ""));
    let options = entries(&section(&help, "Options:"));
    let entry = options.iter().find(|e| e.signature.contains(flag)).unwrap_or_else(|| panic!("{command:?} {flag}"));
    let text = &entry.text;
    let start = text.find("[default: ").unwrap_or_else(|| panic!("{command:?} {flag}: {text}")) + 10;
    text[start..].split(']').next().expect("a closing bracket").to_string()
}

#[test]
fn defaults_are_the_thesis_s_and_the_same_everywhere() {
    for command in [&["plan"][..], &["check"], &["scene", "collide"]] {
        assert_eq!(default_of(command, "--safety"), "0.05", "{command:?}");
        assert_eq!(default_of(command, "--engine"), "thesis", "{command:?}");
    }
    // 0.1 mrad, the step of the thesis's Tables 5.8–5.9.
    let step: f64 = default_of(&["interp"], "--step-deg").parse().unwrap();
    assert!((step - 1e-4_f64.to_degrees()).abs() < 1e-15, "{step}");
    // A single IK solve converges as tightly as the method allows.
    assert_eq!(default_of(&["ik"], "--position-tolerance-mm"), "0.000001");
    assert_eq!(default_of(&["ik"], "--orientation-tolerance-deg"), "0.000001");
}
