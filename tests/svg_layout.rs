//! The pictures as they were looked at (rendered to PNG): properties of the layout that a
//! rendering showed wrong, checked on the SVG text. In 1-D the task regions' and mode
//! domains' bands sat under the title and the mode names on the regions' band.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use std::process::Command;

fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let at = tag.find(&key)? + key.len();
    Some(tag[at..].split('"').next()?.to_string())
}

/// The y-range of every polygon inside the `<g>` groups whose opening tag contains `mark`.
fn band_ranges(svg: &str, mark: &str) -> Vec<(f64, f64)> {
    polygons(svg, mark)
        .iter()
        .map(|p| {
            let lo = p.iter().map(|q| q.1).fold(f64::INFINITY, f64::min);
            let hi = p.iter().map(|q| q.1).fold(f64::NEG_INFINITY, f64::max);
            (lo, hi)
        })
        .collect()
}

#[test]
fn one_d_title_bands_and_mode_names_do_not_overlap() {
    let out = std::env::temp_dir().join(format!("pwac_svg_layout_{}", std::process::id()));
    let f = format!("{}/tests/ok/one_dim.pwa", env!("CARGO_MANIFEST_DIR"));
    let svg = compile_svg(std::path::Path::new(&f), &out, "scalar.center.svg");
    let title = svg
        .lines()
        .find(|l| l.contains("font-size=\"15\""))
        .expect("a title");
    let title_y: f64 = attr(title, "y").expect("y").parse().expect("number");
    let regions = band_ranges(&svg, "stroke-dasharray");
    let modes = band_ranges(&svg, "stroke=\"#7b3294\"");
    assert!(!regions.is_empty() && !modes.is_empty());
    // The title's descenders (about a quarter of its 15 px) stay above every band.
    for &(lo, _) in regions.iter().chain(&modes) {
        assert!(
            title_y + 4.0 <= lo,
            "a band at y = {lo} crosses the title at {title_y}"
        );
    }
    // The mode names (12 px, centred on y) sit between the bands, on none of them.
    let names = svg
        .split("<g ")
        .find(|g| g.contains("font-style=\"italic\""))
        .expect("mode names");
    let mut n = 0;
    for t in names.split("<text").skip(1) {
        let y: f64 = attr(t, "y").expect("y").parse().expect("number");
        for &(lo, hi) in regions.iter().chain(&modes) {
            assert!(
                y + 6.0 <= lo || y - 6.0 >= hi,
                "a mode name at y = {y} lies on a band [{lo}, {hi}]"
            );
        }
        n += 1;
    }
    assert_eq!(n, 2, "the names of `left` and `right`");
    let _ = std::fs::remove_dir_all(&out);
}

/// The polygons of the `<g>` group whose opening tag contains `mark`, as pixel points.
fn polygons(svg: &str, mark: &str) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    for group in svg.split("<g ").skip(1) {
        let (open, body) = group.split_once('>').expect("a tag");
        if !open.contains(mark) {
            continue;
        }
        let body = body.split("</g>").next().unwrap_or("");
        for poly in body.split("<polygon").skip(1) {
            let pts = attr(poly, "points").expect("points");
            out.push(
                pts.split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').expect("x,y");
                        (x.parse().expect("number"), y.parse().expect("number"))
                    })
                    .collect(),
            );
        }
    }
    out
}

/// Whether `(x, y)` lies inside the convex polygon `p` (either orientation).
fn inside(p: &[(f64, f64)], (x, y): (f64, f64)) -> bool {
    let n = p.len();
    let sides: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0)
        })
        .collect();
    sides.iter().all(|&s| s >= 0.0) || sides.iter().all(|&s| s <= 0.0)
}

/// Runs `pwac compile --semantics game --emit svg` on the file `model` into `out`; the
/// picture `name`.
fn compile_svg(model: &std::path::Path, out: &std::path::Path, name: &str) -> String {
    compile_emit(model, out, "svg");
    std::fs::read_to_string(out.join(name)).expect("the picture")
}

/// Runs `pwac compile --semantics game --emit EMIT` on the file `model` into `out`.
fn compile_emit(model: &std::path::Path, out: &std::path::Path, emit: &str) {
    let o = Command::new(env!("CARGO_BIN_EXE_pwac"))
        .args([
            "compile",
            "--semantics",
            "game",
            "--emit",
            emit,
            "--out-dir",
        ])
        .arg(out)
        .arg(model)
        .output()
        .expect("pwac runs");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// [`compile_svg`] on a model written from `src`; the picture of its spec `reach`.
fn picture(name: &str, src: &str) -> String {
    let dir = std::env::temp_dir().join(format!("pwac_svg_layout_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("model.pwa");
    std::fs::write(&f, src).unwrap();
    let svg = compile_svg(&f, &dir.join("out"), "s.reach.svg");
    let _ = std::fs::remove_dir_all(&dir);
    svg
}

/// Issue 23, item 10: the name of a slanted mode domain is drawn inside it (it sat at the
/// top-left corner of the domain's box, outside the domain), and an X a hundred times wider
/// than high is drawn at a readable height with a note that the axes are not to scale (it
/// was 6 px high).
#[test]
fn two_d_mode_names_sit_in_their_domains_and_thin_x_is_stretched() {
    let slanted = "system s {
        state x1 in [0, 10], x2 in [0, 10];
        input u in [-1, 1];
        mode low on { x2 <= 10 - x1 } { x' = x + [1; 0] u; }
        mode high on { x2 >= 10 - x1 } { x' = x + [0; 1] u; }
        region goal = { x1 <= 2, x2 <= 2 };
    }
    spec reach for s = F goal;";
    let svg = picture("slanted", slanted);
    let domains = polygons(&svg, "stroke=\"#7b3294\"");
    assert_eq!(domains.len(), 2, "two mode domains");
    let names = svg
        .split("<g ")
        .find(|g| g.contains("font-style=\"italic\""))
        .expect("mode names");
    let mut n = 0;
    for (t, dom) in names.split("<text").skip(1).zip(&domains) {
        let x: f64 = attr(t, "x").expect("x").parse().expect("number");
        let y: f64 = attr(t, "y").expect("y").parse().expect("number");
        assert!(
            inside(dom, (x, y)),
            "a mode name at ({x}, {y}) outside {dom:?}"
        );
        n += 1;
    }
    assert_eq!(n, 2);
    assert!(!svg.contains("not to scale"), "equal ranges keep one scale");

    let thin = "system s {
        state x1 in [0, 100], x2 in [0, 1];
        input u in [-1, 1];
        mode m on { x1 <= 100 } { x' = x + [1; 0] u; }
        region goal = { x1 <= 20 };
    }
    spec reach for s = F goal;";
    let svg = picture("thin", thin);
    let x = polygons(&svg, "stroke=\"#555555\" stroke-width=\"0.6\"");
    let ys: Vec<f64> = x.iter().flatten().map(|p| p.1).collect();
    let h = ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - ys.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(h >= 159.0, "the cells span {h} px in height");
    assert!(
        svg.contains("axes not to scale: one unit of x2 is drawn 25 times as long as one of x1"),
        "{}",
        svg.lines().take(12).collect::<Vec<_>>().join("\n")
    );
}

/// A 1-D integrator on a grid of cells (half-plane regions `g…` cut X_0, as
/// tests/omega/patrol.pwa does) with one spec per game beyond co-safe.
const FOREVER: &str = "system line {
    state x in [0, 4];
    input u in [-1, 1];
    disturbance w in [-0.05, 0.05];
    region a = { x <= 1.5 };
    region b = { x >= 2.5 };
    region edge = { x >= 3.75 };
    region g1 = { x <= 0.5 };
    region g2 = { x <= 1 };
    region g4 = { x <= 2 };
    region g6 = { x <= 3 };
    region g7 = { x <= 3.5 };
    mode move on { x <= 4 } { x' = x + u + w; }
}
spec patrol for line = G F a & G F b & G !edge;
spec stay for line = F G b;
spec safe for line = G !edge;
abstraction for line { order 0; }
controller for line { inputs grid 8; }
";

/// The names of the cells whose tooltip says they are in `set` (`NAME: set`).
fn cells_drawn_in(svg: &str, set: &str) -> std::collections::BTreeSet<String> {
    let suffix = format!(": {set}");
    svg.lines()
        .filter_map(|l| {
            let tip = l.split("<title>").nth(1)?.split("</title>").next()?;
            Some(tip.strip_suffix(&suffix)?.to_string())
        })
        .collect()
}

/// Does a guard of the automaton's JSON (a disjunction of conjunctions of `p` / `!p`) hold
/// on a cell's labels?
fn guard_holds(guard: &serde_json::Value, labels: &[&str]) -> bool {
    guard.as_array().unwrap().iter().any(|conj| {
        conj.as_array().unwrap().iter().all(|lit| {
            let lit = lit.as_str().unwrap();
            match lit.strip_prefix('!') {
                Some(p) => !labels.contains(&p),
                None => labels.contains(&lit),
            }
        })
    })
}

/// The set a controller file's picture must show, computed from the file alone: for a
/// safety game the cells whose initial product state `(cell, δ(q0, L(cell)))` has an entry;
/// for a Büchi or co-Büchi game the cells of the accepting states among the product states
/// reached from those along the entries' successors.
fn set_of_file(c: &serde_json::Value) -> std::collections::BTreeSet<String> {
    use std::collections::{BTreeMap, BTreeSet};
    let aut = &c["automaton"];
    let q0 = aut["initial"][0].as_u64().unwrap();
    let step = |q: u64, labels: &[&str]| -> u64 {
        let to: Vec<u64> = aut["transitions"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|t| t["from"].as_u64() == Some(q) && guard_holds(&t["guard"], labels))
            .map(|t| t["to"].as_u64().unwrap())
            .collect();
        assert_eq!(to.len(), 1, "a deterministic, complete automaton");
        to[0]
    };
    let mut entries: BTreeMap<(String, u64), Vec<(String, u64)>> = BTreeMap::new();
    for e in c["entries"].as_array().unwrap() {
        let succ = e["successors"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| (s[0].as_str().unwrap().to_string(), s[1].as_u64().unwrap()))
            .collect();
        entries.insert(
            (
                e["state"].as_str().unwrap().to_string(),
                e["q"].as_u64().unwrap(),
            ),
            succ,
        );
    }
    let mut seen: BTreeSet<(String, u64)> = BTreeSet::new();
    for cell in c["cells"].as_array().unwrap() {
        let labels: Vec<&str> = cell["labels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l.as_str().unwrap())
            .collect();
        let start = (
            cell["name"].as_str().unwrap().to_string(),
            step(q0, &labels),
        );
        if entries.contains_key(&start) {
            seen.insert(start);
        }
    }
    if c["acceptance"] == "safety" {
        return seen.into_iter().map(|(s, _)| s).collect();
    }
    let mut todo: Vec<(String, u64)> = seen.iter().cloned().collect();
    while let Some(p) = todo.pop() {
        for n in &entries[&p] {
            if entries.contains_key(n) && seen.insert(n.clone()) {
                todo.push(n.clone());
            }
        }
    }
    let accepting = |q: u64| {
        let st = &aut["states"][q as usize];
        st["accepting"] == true && st["sink"] == false
    };
    seen.into_iter()
        .filter(|(_, q)| accepting(*q))
        .map(|(s, _)| s)
        .collect()
}

/// Issue 25, item 4: the picture of a controller of a spec beyond co-safe shows its set —
/// the invariant set of `G !edge`, the recurrent set of the patrol, the stay set of `F G b`
/// — and the cells drawn in it are exactly those the controller file says, computed here
/// from the file (its automaton, cells and entries) without the library.
#[test]
fn pictures_of_specs_that_hold_forever_show_their_sets() {
    let dir = std::env::temp_dir().join(format!("pwac_svg_forever_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("line.pwa");
    std::fs::write(&f, FOREVER).unwrap();
    let out = dir.join("out");
    compile_emit(&f, &out, "svg,json");
    let read = |name: &str| std::fs::read_to_string(out.join(name)).expect(name);
    for (spec, set, others) in [
        ("safe", "invariant set", ["recurrent set", "stay set"]),
        ("patrol", "recurrent set", ["invariant set", "stay set"]),
        ("stay", "stay set", ["invariant set", "recurrent set"]),
    ] {
        let svg = read(&format!("line.{spec}.svg"));
        let file: serde_json::Value =
            serde_json::from_str(&read(&format!("line.{spec}.controller.json"))).unwrap();
        let drawn = cells_drawn_in(&svg, set);
        let expected = set_of_file(&file);
        assert!(!expected.is_empty(), "{spec}: the set is empty");
        assert_eq!(drawn, expected, "{spec}: the cells drawn in the {set}");
        assert!(
            svg.contains(&format!("font-weight=\"bold\">{set}</text>")),
            "{spec}: the legend names the {set}"
        );
        for other in others {
            assert!(cells_drawn_in(&svg, other).is_empty(), "{spec}: no {other}");
        }
    }
    // The patrol's accepting states are those where a round of targets is complete, so its
    // set lies in b, the round's last target.
    let patrol = read("line.patrol.svg");
    let file: serde_json::Value =
        serde_json::from_str(&read("line.patrol.controller.json")).unwrap();
    for name in cells_drawn_in(&patrol, "recurrent set") {
        let cell = file["cells"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name.as_str())
            .unwrap();
        assert!(
            cell["labels"].as_array().unwrap().iter().any(|l| l == "b"),
            "{name} is not in b"
        );
    }
    insta::assert_snapshot!("svg_forever_patrol", patrol);
    let _ = std::fs::remove_dir_all(&dir);
}
