//! Mutated seeds for the parsers' fuzz tests (feature `fuzz`): every parser of the workspace
//! is fed its own example files with bytes flipped, cut short, doubled or deleted, and with
//! tokens inserted that broke parsers before (huge and non-finite numbers, brackets, keywords,
//! paths). A parser must answer each with a value or an error, never a panic, and its
//! message must stay short ([`assert_bounded`]).
//!
//! ```
//! use proptest::prelude::*;
//! use trajeto_io::fuzz::{assert_bounded, config, mutated};
//!
//! proptest!(config(), |(text in mutated(vec![b"x = 1\n".to_vec()]))| {
//!     if let Err(e) = std::str::from_utf8(&text) {
//!         assert_bounded(&e.to_string());
//!     }
//! });
//! ```

use proptest::prelude::*;
use proptest::sample::{Index, select};
use proptest::test_runner::RngSeed;

/// Longest message a mutated input may provoke, bytes: a path, a position, a 40-character
/// excerpt and a 300-character parser message, with room to spare.
pub const MESSAGE_LIMIT: usize = 1024;

/// Tokens inserted into seeds: what made parsers misbehave before, and their keywords.
const TOKENS: &[&str] = &[
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "NaN",
    "1e999",
    "-0",
    "0x1F",
    "99999999999999999999999",
    "\"",
    "'",
    "[",
    "]",
    "{",
    "}",
    "=",
    ",",
    ";",
    ":",
    "*",
    "\n",
    "\r\n",
    "\t",
    "\u{0}",
    "\u{1a}",
    "é",
    "\u{202e}",
    "NULO____",
    "COMPOSE",
    "PAVE",
    "SPHERE",
    "CYLINDRE",
    "/etc/passwd;",
    "../../x",
    "[[segment]]",
    "[[panel]]",
    "file = \"x.def\"",
    "[INCOMPLETA]",
    "---   PONTOS   )   ---",
];

/// One change to a seed; positions are fractions of its length.
#[derive(Debug, Clone)]
enum Mutation {
    FlipBit {
        at: Index,
        bit: u8,
    },
    Truncate {
        at: Index,
    },
    Insert {
        at: Index,
        token: &'static str,
    },
    /// A run of digits long enough to overflow any number type.
    InsertDigits {
        at: Index,
        count: usize,
    },
    Delete {
        at: Index,
        len: usize,
    },
    Duplicate {
        at: Index,
        len: usize,
    },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<Index>(), 0u8..8).prop_map(|(at, bit)| Mutation::FlipBit { at, bit }),
        any::<Index>().prop_map(|at| Mutation::Truncate { at }),
        (any::<Index>(), select(TOKENS)).prop_map(|(at, token)| Mutation::Insert { at, token }),
        (any::<Index>(), 20usize..5000).prop_map(|(at, count)| Mutation::InsertDigits { at, count }),
        (any::<Index>(), 1usize..64).prop_map(|(at, len)| Mutation::Delete { at, len }),
        (any::<Index>(), 1usize..256).prop_map(|(at, len)| Mutation::Duplicate { at, len }),
    ]
}

impl Mutation {
    fn apply(&self, bytes: &mut Vec<u8>) {
        let at = |index: &Index| if bytes.is_empty() { 0 } else { index.index(bytes.len() + 1) };
        match self {
            Mutation::FlipBit { at: index, bit } => {
                if !bytes.is_empty() {
                    let i = index.index(bytes.len());
                    bytes[i] ^= 1 << bit;
                }
            }
            Mutation::Truncate { at: index } => bytes.truncate(at(index)),
            Mutation::Insert { at: index, token } => {
                let i = at(index);
                bytes.splice(i..i, token.bytes());
            }
            Mutation::InsertDigits { at: index, count } => {
                let i = at(index);
                bytes.splice(i..i, std::iter::repeat_n(b'9', *count));
            }
            Mutation::Delete { at: index, len } => {
                let i = at(index);
                bytes.drain(i..(i + len).min(bytes.len()));
            }
            Mutation::Duplicate { at: index, len } => {
                let i = at(index);
                let copy = bytes[i..(i + len).min(bytes.len())].to_vec();
                bytes.splice(i..i, copy);
            }
        }
    }
}

/// One of `seeds` with one to eight mutations applied.
pub fn mutated(seeds: Vec<Vec<u8>>) -> impl Strategy<Value = Vec<u8>> {
    (select(seeds), prop::collection::vec(mutation(), 1..8)).prop_map(|(seed, mutations)| {
        let mut bytes = seed;
        for m in &mutations {
            m.apply(&mut bytes);
        }
        bytes
    })
}

/// Every file in `dir` whose name ends with one of `extensions` (any case), as seeds.
pub fn seeds_in(dir: &std::path::Path, extensions: &[&str]) -> Vec<Vec<u8>> {
    let mut paths: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .map(|entries| entries.filter_map(Result::ok).map(|e| e.path()).collect())
        .unwrap_or_default();
    paths.retain(|p| {
        p.extension().and_then(|e| e.to_str()).is_some_and(|e| extensions.iter().any(|x| x.eq_ignore_ascii_case(e)))
    });
    paths.sort();
    paths.iter().filter_map(|p| std::fs::read(p).ok()).collect()
}

/// The seed of every property test's draws, unless `PROPTEST_RNG_SEED` gives another: a test
/// run gives the same verdict each time, and a longer pass with a new seed explores further.
pub const SEED: u64 = 0x0074_7261_6a65_746f; // "trajeto"

/// Cases per fuzz test: 1024, the short pass of the default test run (a second or so each);
/// `PROPTEST_CASES` sets another number for a longer pass. Draws come from [`SEED`].
pub fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(1024);
    seeded(cases)
}

/// `cases` draws from [`SEED`] (or `PROPTEST_RNG_SEED`), for property tests that are not
/// fuzzing a parser and need fewer cases.
pub fn seeded(cases: u32) -> ProptestConfig {
    let defaults = ProptestConfig::default(); // reads the PROPTEST_* variables
    let rng_seed = match defaults.rng_seed {
        RngSeed::Random => RngSeed::Fixed(SEED),
        given => given,
    };
    // A failure prints its smallest input; the tests live under tests/, where proptest's
    // files of past failures have no source file to sit beside.
    ProptestConfig { cases, rng_seed, failure_persistence: None, ..defaults }
}

/// Panics when `message` is longer than [`MESSAGE_LIMIT`] or spans several lines.
pub fn assert_bounded(message: &str) {
    let start: String = message.chars().take(200).collect();
    assert!(message.len() <= MESSAGE_LIMIT, "a {}-byte message: {start}…", message.len());
    assert!(!message.contains('\n'), "a message of several lines: {message}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;

    #[test]
    fn mutations_change_the_seed_within_bounds() {
        let mut runner = TestRunner::deterministic();
        let strategy = mutated(vec![b"robot = \"kraft\"\n".to_vec()]);
        let values: Vec<Vec<u8>> =
            (0..200).map(|_| strategy.new_tree(&mut runner).expect("a value").current()).collect();
        assert!(values.iter().any(|v| v != b"robot = \"kraft\"\n"));
        assert!(values.iter().all(|v| v.len() < 50_000));
    }
}
