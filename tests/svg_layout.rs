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
    let o = Command::new(env!("CARGO_BIN_EXE_pwac"))
        .args([
            "compile",
            "--semantics",
            "game",
            "--emit",
            "svg",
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
    std::fs::read_to_string(out.join(name)).expect("the picture")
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
