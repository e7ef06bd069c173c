//! `pwac diff` reads like the edit (issue 26): on three one-number edits of each of two
//! examples (a region bound, a mode matrix entry, a spec deadline) the report opens with the
//! edit named exactly; each controller's coverage change and its winning area gained and
//! lost agree with an independent computation (the compile-time coverage, and a grid of
//! points located in the files' cells); no state reported added, removed or reshaped has a
//! twin with the same polytope on the other side; a spec renamed without other change is a
//! rename; a settings-only difference says so; the Markdown is snapshotted; a state whose
//! polytope, mode and labels an edit leaves alone keeps its name (and across orders).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

fn pwac() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pwac"))
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn compile(file: &Path, dir: &Path, flags: &[&str]) {
    let o = pwac()
        .arg("compile")
        .arg(file)
        .args(flags)
        .arg("--out-dir")
        .arg(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn diff(old: &Path, new: &Path, format: &str) -> String {
    diff_with(old, new, &["--format", format])
}

/// `pwac diff OLD NEW FLAGS…`, which must find a difference: its stdout.
fn diff_with(old: &Path, new: &Path, flags: &[&str]) -> String {
    let o = pwac()
        .arg("diff")
        .arg(old)
        .arg(new)
        .args(flags)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

fn read(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// One edit: a name, the text replaced, its replacement, the lines the diff must open with.
struct Edit {
    name: &'static str,
    from: &'static str,
    to: &'static str,
    opening: &'static [&'static str],
}

/// Builds the example and its edited copy, returns both output directories.
fn build(example_name: &str, e: &Edit) -> (PathBuf, PathBuf) {
    let root = scratch(&format!("diff_edits_{}_{}", example_name, e.name));
    let file = example(example_name);
    let text = std::fs::read_to_string(&file).unwrap();
    let edited = text.replacen(e.from, e.to, 1);
    assert_ne!(edited, text, "{}: the edit does not apply", e.name);
    let ef = root.join(format!("edited_{example_name}"));
    std::fs::write(&ef, edited).unwrap();
    let (a, b) = (root.join("old"), root.join("new"));
    compile(&file, &a, &["--emit", "json"]);
    compile(&ef, &b, &["--emit", "json"]);
    (a, b)
}

/// Is `x` in the cell `{A x <= b}` (the files' rounding as slack)?
fn inside(cell: &Value, x: &[f64]) -> bool {
    let a = cell["A"].as_array().unwrap();
    let b = cell["b"].as_array().unwrap();
    a.iter().zip(b).all(|(r, c)| {
        let dot: f64 = r
            .as_array()
            .unwrap()
            .iter()
            .zip(x)
            .map(|(k, v)| k.as_f64().unwrap() * v)
            .sum();
        dot <= c.as_f64().unwrap() + 1e-9
    })
}

/// The winning cells of a controller file, by the replay's rule (docs/formats.md): `game`,
/// the cells whose `(cell, δ(q0, L(cell)))` has an entry; `paper`, the cells with an entry.
fn winning_cells(c: &Value) -> Vec<Value> {
    let entries: BTreeSet<(String, u64)> = c["entries"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["state"].as_str().unwrap().to_string(),
                e["q"].as_u64().unwrap(),
            )
        })
        .collect();
    let q0 = c["automaton"]["initial"][0].as_u64().unwrap();
    let paper = c["semantics"] == "paper";
    c["cells"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|cell| {
            let name = cell["name"].as_str().unwrap();
            if paper {
                return entries.iter().any(|(n, _)| n == name);
            }
            let labels: Vec<&str> = cell["labels"]
                .as_array()
                .unwrap()
                .iter()
                .map(|l| l.as_str().unwrap())
                .collect();
            let holds = |lit: &Value| {
                let l = lit.as_str().unwrap();
                match l.strip_prefix('!') {
                    Some(p) => !labels.contains(&p),
                    None => labels.contains(&l),
                }
            };
            let q = c["automaton"]["transitions"]
                .as_array()
                .unwrap()
                .iter()
                .find(|t| {
                    t["from"].as_u64() == Some(q0)
                        && t["guard"]
                            .as_array()
                            .unwrap()
                            .iter()
                            .any(|conj| conj.as_array().unwrap().iter().all(holds))
                })
                .and_then(|t| t["to"].as_u64());
            q.is_some_and(|q| entries.contains(&(name.to_string(), q)))
        })
        .cloned()
        .collect()
}

/// Points of the grid (cell centres, `n` per axis) over X's box.
fn grid(c: &Value, n: usize) -> Vec<[f64; 2]> {
    let x = &c["model"]["X"];
    let (mut lo, mut hi) = ([f64::MIN; 2], [f64::MAX; 2]);
    // X is a box in both examples: its rows are ±e_i.
    for (r, b) in x["A"]
        .as_array()
        .unwrap()
        .iter()
        .zip(x["b"].as_array().unwrap())
    {
        let r: Vec<f64> = r
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let b = b.as_f64().unwrap();
        for i in 0..2 {
            if r[i] > 0.0 {
                hi[i] = hi[i].min(b / r[i]);
            } else if r[i] < 0.0 {
                lo[i] = lo[i].max(b / r[i]);
            }
        }
    }
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            out.push([
                lo[0] + (hi[0] - lo[0]) * (i as f64 + 0.5) / n as f64,
                lo[1] + (hi[1] - lo[1]) * (j as f64 + 0.5) / n as f64,
            ]);
        }
    }
    out
}

/// Grid points per axis of the independent estimate of the winning area.
const GRID: usize = 400;

/// Largest gap, in percentage points of X, between the grid estimate and the exact area: a
/// cell boundary crosses about 4·GRID points per unit of perimeter, so well below 1 point.
const GRID_TOL: f64 = 0.6;

/// Checks the controllers' summaries of one report against the files.
fn check_controllers(old: &Path, new: &Path, report: &Value) {
    for f in report["files"].as_array().unwrap() {
        if f["detail"]["kind"] != "controller" {
            continue;
        }
        let name = f["file"].as_str().unwrap();
        let (a, b) = (read(&old.join(name)), read(&new.join(name)));
        let d = &f["detail"];
        // Coverage before → after, as the files say.
        let cov = |v: &Value| v["coverage"].as_f64().unwrap() * 100.0;
        assert!((d["coverage_percent"][0].as_f64().unwrap() - cov(&a)).abs() < 1e-9);
        assert!((d["coverage_percent"][1].as_f64().unwrap() - cov(&b)).abs() < 1e-9);
        let w = &d["winning"];
        assert_eq!(w["method"], "exact", "{name}");
        let (g, l) = (
            w["total"]["gained_percent"].as_f64().unwrap(),
            w["total"]["lost_percent"].as_f64().unwrap(),
        );
        // vol W_new - vol W_old = gained - lost, against the coverage of compile (an exact
        // union volume, another code path).
        assert!(
            (cov(&b) - cov(&a) - (g - l)).abs() < 1e-4,
            "{name}: coverage {} → {}, gained {g} lost {l}",
            cov(&a),
            cov(&b)
        );
        // And point by point on a grid, with the winning cells found here.
        let (wa, wb) = (winning_cells(&a), winning_cells(&b));
        let pts = grid(&b, GRID);
        let (mut gained, mut lost) = (0usize, 0usize);
        for x in &pts {
            let ia = wa.iter().any(|c| inside(c, x));
            let ib = wb.iter().any(|c| inside(c, x));
            gained += usize::from(ib && !ia);
            lost += usize::from(ia && !ib);
        }
        let share = |k: usize| k as f64 / pts.len() as f64 * 100.0;
        assert!(
            (share(gained) - g).abs() < GRID_TOL,
            "{name}: gained {g} vs grid {}",
            share(gained)
        );
        assert!(
            (share(lost) - l).abs() < GRID_TOL,
            "{name}: lost {l} vs grid {}",
            share(lost)
        );
    }
}

/// A state's polytope, independent of names: mode, labels, vertices rounded and sorted.
fn shape(s: &Value) -> String {
    // The remainder has no polytope of its own.
    let Some(vertices) = s["vertices"].as_array() else {
        return "remainder".into();
    };
    let mut v: Vec<String> = vertices
        .iter()
        .map(|p| {
            p.as_array()
                .unwrap()
                .iter()
                .map(|x| format!("{:.6}", x.as_f64().unwrap()))
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect();
    v.sort();
    format!("{}{}{}", s["mode"], s["labels"], v.join(";"))
}

/// Of the states the report calls added, removed or reshaped, how many have a state of the
/// same polytope on the other side (goal 0), and how many it reports; and the states that
/// were renamed by the report.
fn unchanged_reported(old: &Path, new: &Path, report: &Value) -> (usize, usize, usize) {
    let file = report["files"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["detail"]["kind"] == "abstraction")
        .expect("the abstraction differs");
    let name = file["file"].as_str().unwrap();
    let shapes = |p: &Path| -> BTreeMap<String, String> {
        read(&p.join(name))["states"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| (s["name"].as_str().unwrap().to_string(), shape(s)))
            .collect()
    };
    let (sa, sb) = (shapes(old), shapes(new));
    let (va, vb): (BTreeSet<&String>, BTreeSet<&String>) =
        (sa.values().collect(), sb.values().collect());
    let (mut bad, mut reported, mut renamed) = (0, 0, 0);
    for g in file["detail"]["groups"].as_object().unwrap().values() {
        let list = |k: &str| -> Vec<String> {
            g[k].as_array()
                .unwrap()
                .iter()
                .map(|n| n.as_str().unwrap().to_string())
                .collect()
        };
        for n in list("added") {
            reported += 1;
            bad += usize::from(va.contains(&sb[&n]));
        }
        for n in list("removed") {
            reported += 1;
            bad += usize::from(vb.contains(&sa[&n]));
        }
        for n in list("changed") {
            reported += 1;
            bad += usize::from(sa[&n] == sb[&n]);
        }
        renamed += g["renamed"].as_array().unwrap().len();
    }
    (bad, reported, renamed)
}

/// The abstraction file of an output directory.
fn abstraction_file(dir: &Path) -> PathBuf {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().ends_with(".abstraction.json"))
        .expect("an abstraction file")
}

/// Of the states whose polytope (mode, labels, vertices to 6 decimals) is on both sides, how
/// many there are and how many keep their name (docs/formats.md, "State names": goal all).
fn names_kept(old: &Path, new: &Path) -> (usize, usize) {
    let by_shape = |d: &Path| -> BTreeMap<String, String> {
        read(&abstraction_file(d))["states"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| s["vertices"].is_array())
            .map(|s| (shape(s), s["name"].as_str().unwrap().to_string()))
            .collect()
    };
    let (sa, sb) = (by_shape(old), by_shape(new));
    let both: Vec<&String> = sa.keys().filter(|k| sb.contains_key(*k)).collect();
    let kept = both.iter().filter(|k| sa[**k] == sb[**k]).count();
    (both.len(), kept)
}

fn run_edits(example_name: &str, edits: &[Edit], snapshot: bool) {
    for e in edits {
        let (a, b) = build(example_name, e);
        let text = diff(&a, &b, "text");
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("model edit:"), "{}:\n{text}", e.name);
        for want in e.opening {
            assert_eq!(
                lines.next(),
                Some(format!("  {want}").as_str()),
                "{}:\n{text}",
                e.name
            );
        }
        assert_eq!(lines.next(), Some("controllers:"), "{}:\n{text}", e.name);
        let report: Value = serde_json::from_str(&diff(&a, &b, "json")).unwrap();
        check_controllers(&a, &b, &report);
        let (same, kept) = names_kept(&a, &b);
        eprintln!(
            "{example_name} {}: {same} states keep their polytope, {kept} of them their name",
            e.name
        );
        assert!(same > 0, "{}: no state kept its polytope", e.name);
        assert_eq!(
            kept, same,
            "{}: states renamed with an unchanged polytope",
            e.name
        );
        if report["files"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f["detail"]["kind"] == "abstraction")
        {
            let (bad, reported, renamed) = unchanged_reported(&a, &b, &report);
            eprintln!("{example_name} {}: {reported} states reported changed, {bad} of them with an unchanged polytope; {renamed} renamed", e.name);
            assert_eq!(
                bad, 0,
                "{}: states reported changed with an unchanged polytope",
                e.name
            );
        }
        if snapshot {
            let md = diff(&a, &b, "markdown");
            let stem = example_name.trim_end_matches(".pwa");
            insta::assert_snapshot!(format!("diff_markdown_{stem}_{}", e.name), md);
        }
    }
}

#[test]
fn double_integrator_edits_read_like_the_edit() {
    run_edits(
        "double_integrator.pwa",
        &[
            Edit {
                name: "region",
                from: "region target = { -0.25 <= x1 <= 0.25",
                to: "region target = { -0.3 <= x1 <= 0.25",
                opening: &["region `target`: -0.25 <= x1 → -0.3 <= x1"],
            },
            Edit {
                name: "mode",
                from: "x2' = 0.8 x2 + u;",
                to: "x2' = 0.7 x2 + u;",
                opening: &["mode `braking`: A[2,2] 0.8 → 0.7"],
            },
            Edit {
                name: "spec",
                from: "within_avoid(target, wall, 6)",
                to: "within_avoid(target, wall, 4)",
                opening: &[
                    "spec `settle`: within_avoid(target, wall, 6) → within_avoid(target, wall, 4)",
                ],
            },
        ],
        true,
    );
}

#[test]
fn pola2013_edits_read_like_the_edit() {
    run_edits(
        "pola2013.pwa",
        &[
            // The regions are the modes' domains: moving the bound between X1 and X2 moves both
            // regions and both domains.
            Edit {
                name: "region",
                from: "region X1 = { -3 <= x1 <= -1, 0 <= x2 <= 2 };\n    region X2 = { -1 <= x1 <= 1,",
                to: "region X1 = { -3 <= x1 <= -1.5, 0 <= x2 <= 2 };\n    region X2 = { -1.5 <= x1 <= 1,",
                opening: &[
                    "mode `m1`: domain x1 <= -1 → x1 <= -1.5",
                    "mode `m2`: domain -1 <= x1 → -1.5 <= x1",
                    "region `X1`: x1 <= -1 → x1 <= -1.5",
                    "region `X2`: -1 <= x1 → -1.5 <= x1",
                ],
            },
            Edit {
                name: "mode",
                from: "[0.3 0.1; 0 0.2] x",
                to: "[0.3 0.15; 0 0.2] x",
                opening: &["mode `m2`: A[1,2] 0.1 → 0.15"],
            },
            // "X3 within two steps" → "within one step".
            Edit {
                name: "spec",
                from: "X1 & (X (X3 & X X1) | X (!X2 & X (X3 & X X1)));",
                to: "X1 & (X (X3 & X X1));",
                opening: &["spec `tour`: (X (X3 & X X1) | X (!X2 & X (X3 & X X1))) → (X (X3 & X X1))"],
            },
        ],
        false,
    );
}

/// A spec renamed without other change is one rename (its files paired, none added or
/// removed), and outputs of the same model with other settings say that only the settings
/// differ.
#[test]
fn renames_and_settings_alone() {
    let root = scratch("diff_edits_rename");
    let file = example("double_integrator.pwa");
    let text = std::fs::read_to_string(&file).unwrap();
    let renamed = root.join("renamed.pwa");
    std::fs::write(&renamed, text.replace("spec settle for", "spec calm for")).unwrap();
    let (a, b, c) = (root.join("a"), root.join("b"), root.join("c"));
    compile(&file, &a, &["--emit", "json,dot,svg"]);
    compile(&renamed, &b, &["--emit", "json,dot,svg"]);
    let out = diff(&a, &b, "text");
    assert!(
        out.starts_with("model edit:\n  spec `settle` renamed `calm`\n"),
        "{out}"
    );
    let report: Value = serde_json::from_str(&diff(&a, &b, "json")).unwrap();
    let status: BTreeSet<&str> = report["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["status"].as_str().unwrap())
        .collect();
    assert!(
        !status.contains("added") && !status.contains("removed"),
        "{status:?}"
    );
    assert!(status.contains("renamed"), "{status:?}");
    compile(&file, &c, &["--emit", "json", "--order", "0"]);
    std::fs::remove_dir_all(&a).unwrap();
    compile(&file, &a, &["--emit", "json"]);
    let out = diff(&a, &c, "text");
    assert!(
        out.starts_with("model edit:\n  same model and spec; only the settings differ\n"),
        "{out}"
    );
    assert!(out.contains("  settings build.order: 1 → 0\n"), "{out}");
}

/// A cell of A_3 that is still a cell of A_4 (not split again) has the same name in both: a
/// name depends on the cell, not on the order it was built at.
#[test]
fn names_survive_one_more_order() {
    let root = scratch("diff_edits_orders");
    let file = example("pola2013.pwa");
    let (a, b) = (root.join("a3"), root.join("a4"));
    compile(&file, &a, &["--emit", "json", "--order", "3"]);
    compile(&file, &b, &["--emit", "json", "--order", "4"]);
    let (same, kept) = names_kept(&a, &b);
    eprintln!("pola2013 A_3 vs A_4: {same} states keep their polytope, {kept} of them their name");
    assert!(same > 0);
    assert_eq!(kept, same);
}

/// The polygons of one layer of a picture (`data-layer="…"`), in pixels.
fn layer_polygons(svg: &str, layer: &str) -> Vec<Vec<[f64; 2]>> {
    let open = format!("<g data-layer=\"{layer}\"");
    let Some(start) = svg.find(&open) else {
        return Vec::new();
    };
    let body = &svg[start..start + svg[start..].find("</g>").unwrap()];
    body.split("<polygon points=\"")
        .skip(1)
        .map(points)
        .collect()
}

/// The points of a `points="…"` attribute, from its first character.
fn points(attr: &str) -> Vec<[f64; 2]> {
    attr.split('"')
        .next()
        .unwrap()
        .split_whitespace()
        .map(|xy| {
            let (x, y) = xy.split_once(',').unwrap();
            [x.parse().unwrap(), y.parse().unwrap()]
        })
        .collect()
}

/// The area of a polygon (shoelace), in square pixels.
fn shoelace(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        .abs()
        / 2.0
}

/// Draws `pwac diff --svg` of two output directories and checks each panel against the
/// report; returns the shapes drawn gained and lost.
fn check_picture(a: &Path, b: &Path) -> (usize, usize) {
    let out = a.parent().unwrap().join("diff.svg");
    let svg_flag = out.to_str().unwrap();
    let report: Value =
        serde_json::from_str(&diff_with(a, b, &["--format", "json", "--svg", svg_flag])).unwrap();
    let svg = std::fs::read_to_string(&out).unwrap();
    // One panel per controller with an exact winning change, in the report's order.
    let panels: Vec<&str> = svg.split("<svg x=\"0\"").skip(1).collect();
    let controllers: Vec<&Value> = report["files"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["detail"]["kind"] == "controller")
        .collect();
    assert_eq!(panels.len(), controllers.len());
    let mut drawn = (0, 0);
    for (panel, f) in panels.iter().zip(&controllers) {
        let total = &f["detail"]["winning"]["total"];
        // X's outline is the picture's first polygon.
        let x_px = shoelace(&points(panel.split("<polygon points=\"").nth(1).unwrap()));
        for (layer, key) in [
            ("winning area gained", "gained_percent"),
            ("winning area lost", "lost_percent"),
        ] {
            let polys = layer_polygons(panel, layer);
            let pct = polys.iter().map(|p| shoelace(p)).sum::<f64>() / x_px * 100.0;
            let want = total[key].as_f64().unwrap();
            eprintln!(
                "{} {layer}: {} shapes, {pct:.4} % of X drawn, {want:.4} % reported",
                f["file"],
                polys.len()
            );
            // Pixel coordinates are written to 0.01 px on a 640 px wide plot.
            assert!(
                (pct - want).abs() < 0.02,
                "{}: {layer} {pct} % drawn, {want} % reported",
                f["file"]
            );
            assert_eq!(polys.is_empty(), want == 0.0, "{layer}");
            if key == "gained_percent" {
                drawn.0 += polys.len();
            } else {
                drawn.1 += polys.len();
            }
        }
        // The old cover is outlined, cell for cell.
        let old_cells = read(&a.join(f["file"].as_str().unwrap()))["cells"]
            .as_array()
            .unwrap()
            .len();
        assert_eq!(
            layer_polygons(panel, "old cover (outlines)").len(),
            old_cells
        );
    }
    drawn
}

/// `pwac diff --svg`: the gained and lost shapes it draws have, measured on the picture's
/// own pixels against X's outline (the first polygon), the areas the report gives; one panel
/// per changed controller; a 3-D system, and abstractions alone, get a coded error and no file.
#[test]
fn the_picture_draws_what_was_gained_and_lost() {
    let e = Edit {
        name: "svg",
        from: "region target = { -0.25 <= x1 <= 0.25",
        to: "region target = { -0.3 <= x1 <= 0.25",
        opening: &[],
    };
    let (a, b) = build("double_integrator.pwa", &e);
    // Both ways: what one direction gains the other loses.
    let (g, l) = check_picture(&a, &b);
    assert!(g > 0 && l == 0, "{g} gained, {l} lost shapes");
    assert_eq!(check_picture(&b, &a), (l, g));
    // Above two dimensions, and with no controller: pwac::diff::no_picture, no file.
    let e3 = Edit {
        name: "svg3d",
        from: "region goal = { -2 <= x1 <= 2",
        to: "region goal = { -2.5 <= x1 <= 2",
        opening: &[],
    };
    let root3 = scratch("diff_edits_svg_errors");
    let (a3, b3) = build("mpt_pwa3d.pwa", &e3);
    let abs = |d: &Path| abstraction_file(d);
    for (old, new) in [(a3.clone(), b3.clone()), (abs(&a), abs(&b))] {
        let out = root3.join("none.svg");
        let o = pwac()
            .args(["diff", "--svg"])
            .arg(&out)
            .arg(&old)
            .arg(&new)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("pwac::diff::no_picture"), "{err}");
        assert!(!out.exists());
    }
}
