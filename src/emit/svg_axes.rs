//! The axes of a picture of `svg.rs` (ticks on X's range, in 1-D the time axis of a
//! trajectory's panel) and the trajectory of `pwac simulate --svg`.

use super::svg::Scene;
use super::svg::{esc, fmt_num, Frame, MARGIN, TRAJECTORY};
use std::fmt::Write as _;

/// "Nice" tick positions (steps of 1, 2 or 5 times a power of ten) covering `[lo, hi]`.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return vec![lo];
    }
    let raw = span / 6.0;
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| span / s <= 8.0)
        .unwrap_or(10.0 * p);
    let first = (lo / step).ceil();
    let mut out = Vec::new();
    let mut k = first;
    while k * step <= hi + step * 1e-9 {
        out.push(k * step);
        k += 1.0;
    }
    out
}

/// Axes with ticks on X's range (and, in 1-D with a trajectory, the time axis).
pub(super) fn axes(s: &mut String, sys: &Scene, f: &Frame, panel: f64, steps: usize) {
    let _ = writeln!(s, "  <g font-size=\"11\" fill=\"#333333\" stroke=\"none\">");
    let bottom = MARGIN + f.height;
    let xv = sys.state_vars.first().map_or("x1", String::as_str);
    for t in ticks(f.x0, f.x1) {
        let x = f.px(t);
        let _ = writeln!(
            s,
            "    <line x1=\"{x:.2}\" y1=\"{bottom:.2}\" x2=\"{x:.2}\" y2=\"{:.2}\" stroke=\"#333333\"/>\
             <text x=\"{x:.2}\" y=\"{:.2}\" text-anchor=\"middle\">{}</text>",
            bottom + 5.0,
            bottom + 17.0,
            fmt_num(t)
        );
    }
    let _ = writeln!(
        s,
        "    <text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\" font-size=\"13\">{}</text>",
        f.px((f.x0 + f.x1) / 2.0),
        bottom + 32.0,
        esc(xv)
    );
    if !f.one_d {
        let yv = sys.state_vars.get(1).map_or("x2", String::as_str);
        for t in ticks(f.y0, f.y1) {
            let y = f.py(t);
            let _ = writeln!(
                s,
                "    <line x1=\"{:.2}\" y1=\"{y:.2}\" x2=\"{MARGIN:.2}\" y2=\"{y:.2}\" stroke=\"#333333\"/>\
                 <text x=\"{:.2}\" y=\"{y:.2}\" text-anchor=\"end\" dominant-baseline=\"middle\">{}</text>",
                MARGIN - 5.0,
                MARGIN - 7.0,
                fmt_num(t)
            );
        }
        let _ = writeln!(
            s,
            "    <text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\" font-size=\"13\" transform=\"rotate(-90 {:.2} {:.2})\">{}</text>",
            MARGIN - 40.0,
            MARGIN + f.height / 2.0,
            MARGIN - 40.0,
            MARGIN + f.height / 2.0,
            esc(yv)
        );
    } else if panel > 0.0 && steps > 1 {
        let top = bottom + 40.0;
        let _ = writeln!(
            s,
            "    <text x=\"{:.2}\" y=\"{top:.2}\" text-anchor=\"end\">t = 0</text>\
             <text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\">t = {}</text>",
            MARGIN - 5.0,
            MARGIN - 5.0,
            top + panel,
            steps - 1
        );
    }
    let _ = writeln!(s, "  </g>");
}

/// The trajectory: a polyline through the states with the start marked (2-D), or x against
/// time in a panel under the strip (1-D).
pub(super) fn trajectory_svg(s: &mut String, f: &Frame, traj: &[Vec<f64>], panel: f64) {
    if traj.is_empty() {
        return;
    }
    let top = MARGIN + f.height + 40.0;
    let dt = if traj.len() > 1 {
        panel / (traj.len() - 1) as f64
    } else {
        0.0
    };
    let pts: Vec<(f64, f64)> = traj
        .iter()
        .enumerate()
        .map(|(t, x)| {
            if f.one_d {
                (f.px(x[0]), top + t as f64 * dt)
            } else {
                (f.px(x[0]), f.py(x.get(1).copied().unwrap_or(0.0)))
            }
        })
        .collect();
    let line: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.2},{y:.2}")).collect();
    let _ = writeln!(
        s,
        "  <g stroke=\"{TRAJECTORY}\" fill=\"{TRAJECTORY}\">\n    <polyline points=\"{}\" fill=\"none\" stroke-width=\"2\"/>",
        line.join(" ")
    );
    for (i, (x, y)) in pts.iter().enumerate() {
        let r = if i == 0 { 5.0 } else { 2.5 };
        let _ = writeln!(
            s,
            "    <circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"{r}\"><title>x({i})</title></circle>"
        );
    }
    let _ = writeln!(s, "  </g>");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(ticks(-3.0, 3.0), vec![-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0]);
        assert_eq!(ticks(0.0, 10.0), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        let t = ticks(-2.0, 2.0);
        assert!(t.len() >= 4 && t.first() == Some(&-2.0) && t.last() == Some(&2.0));
    }
}
