//! Issue 8: parsing a cell is linear in its size. It was quadratic (every object's line was
//! found by rescanning the text: 5k entries 0.43 s, 20k 6.1 s). The bounds keep a cell at
//! 10 000 primitives, so the test compares 2 500 with 10 000: four times the text must take
//! about four times as long, far from the sixteen of a quadratic parser. The largest cell
//! allowed then compiles and draws into files of bounded size (a cell of 10 001 panels drew
//! a 299 MB SVG).

use std::path::Path;
use std::time::{Duration, Instant};

use trajeto_io::Memory;
use trajeto_scene::{Cell, Drawing, MAX_PARTS, RenderOptions, View};

/// A cell of one obstacle made of `parts` inline spheres, each with its own line.
fn cell_text(parts: usize) -> String {
    let mut text = String::from("robot = \"manutec-r3\"\n[[obstacle]]\nname = \"g\"\n");
    for i in 0..parts {
        text.push_str(&format!(
            "[[obstacle.part]]\nshape = {{ sphere = {{ radius_mm = 1 }} }}\npose = [{i}, 0, 0, 0, 0, 0]\n"
        ));
    }
    text
}

/// The fastest of a few parses of `text` (the least disturbed by the rest of the machine).
fn parse_time(text: &str) -> Duration {
    (0..3)
        .map(|_| {
            let started = Instant::now();
            let cell = Cell::parse(&Memory::new(), text, Path::new("big.toml")).expect("a valid cell");
            let elapsed = started.elapsed();
            assert_eq!(cell.objects.len(), 1);
            elapsed
        })
        .min()
        .expect("three runs")
}

#[test]
fn parsing_a_cell_is_linear_in_its_primitives() {
    let (small, large) = (cell_text(MAX_PARTS / 4), cell_text(MAX_PARTS));
    // Warm the allocator and caches once.
    parse_time(&small);
    let ratio = parse_time(&large).as_secs_f64() / parse_time(&small).as_secs_f64();
    assert!(ratio < 8.0, "4× the primitives took {ratio:.1}× as long (quadratic would be 16×)");
    assert!(Cell::parse(&Memory::new(), &cell_text(MAX_PARTS + 1), Path::new("big.toml")).is_err());
}

#[test]
fn the_largest_cell_allowed_compiles_and_draws_within_bounds() {
    let started = Instant::now();
    let cell = Cell::parse(&Memory::new(), &cell_text(MAX_PARTS), Path::new("big.toml")).expect("a valid cell");
    let compiled = serde_json::to_string(&cell.compile()).expect("JSON");
    let svg = Drawing::of_cell(&cell, None).to_svg(&View::ALL, &RenderOptions::default()).expect("a drawing");
    assert!(started.elapsed() < Duration::from_secs(10), "{:?}", started.elapsed());
    for (what, bytes) in [("compiled cell", compiled.len()), ("drawing", svg.len())] {
        assert!(bytes < 16 << 20, "{what}: {bytes} bytes");
    }
}
