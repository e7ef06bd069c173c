//! `*.svg` pictures of 2-D controllers, like the paper's Figure 2: every cell of A_M drawn
//! in the plane, coloured by the rank of its initial product state when the controller wins
//! from it (grey when it could start the spec but loses, white when the spec cannot start
//! there), the regions outlined and named on top. Deterministic: coordinates are printed
//! with a fixed number of decimals.

use crate::abstraction::Abstraction;
use crate::model::{Semantics, System};
use crate::polytope::{Polytope, Result};
use crate::synthesis::Controller;
use std::fmt::Write as _;

/// Width of the drawing area in pixels (the height follows X's aspect ratio).
const PLOT_WIDTH: f64 = 640.0;
/// Margin around the plot (pixels), room for the title, the axes and the legend.
const MARGIN: f64 = 48.0;
/// Colour of cells that could start the spec but lose.
const LOSING: &str = "#d9d9d9";
/// Colour of cells where the spec cannot start (its automaton is in the rejecting sink).
const OUTSIDE: &str = "#ffffff";

/// The picture, or `None` when the system is not 2-D.
pub fn controller_svg(sys: &System, abs: &Abstraction, c: &Controller) -> Result<Option<String>> {
    if sys.x.dim() != 2 {
        return Ok(None);
    }
    let bb = sys.x.bounding_box()?;
    let (x0, x1, y0, y1) = (bb.lo[0], bb.hi[0], bb.lo[1], bb.hi[1]);
    let scale = PLOT_WIDTH / (x1 - x0).max(f64::MIN_POSITIVE);
    let height = (y1 - y0) * scale;
    let px = |x: f64| MARGIN + (x - x0) * scale;
    let py = |y: f64| MARGIN + (y1 - y) * scale;
    let points = |p: &Polytope| -> Result<String> {
        let mut s = String::new();
        for v in p.vertices()? {
            let _ = write!(s, "{:.2},{:.2} ", px(v[0]), py(v[1]));
        }
        Ok(s.trim_end().to_string())
    };
    let max_rank = c.initial_rank.iter().flatten().copied().max().unwrap_or(0);
    let w = PLOT_WIDTH + 2.0 * MARGIN + 150.0;
    let h = height + 2.0 * MARGIN;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" \
         viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"sans-serif\">"
    );
    let sem = match c.semantics {
        Semantics::Paper => "paper",
        Semantics::Game => "game",
    };
    let _ = writeln!(
        s,
        "  <title>{} — spec {} ({sem}), order {}, coverage {:.2} %</title>",
        esc(&sys.name),
        esc(&c.spec),
        c.order,
        c.coverage * 100.0
    );
    let _ = writeln!(s, "  <rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    let _ = writeln!(
        s,
        "  <text x=\"{MARGIN}\" y=\"{:.0}\" font-size=\"15\">{} — spec <tspan font-weight=\"bold\">{}</tspan> ({sem}), M = {}, coverage {:.2} %</text>",
        MARGIN * 0.55,
        esc(&sys.name),
        esc(&c.spec),
        c.order,
        c.coverage * 100.0
    );
    // Losing and outside cells first, then winning cells from the highest rank down, so
    // that the union of the winning cells (they overlap) shows on top in its best rank.
    let mut order: Vec<usize> = (0..abs.cells.len()).collect();
    order.sort_by_key(|&i| match c.initial_rank.get(i).copied().flatten() {
        None => (0, 0, i),
        Some(r) => (1, usize::MAX - r, i),
    });
    let _ = writeln!(s, "  <g stroke=\"#555555\" stroke-width=\"0.6\">");
    for i in order {
        let cell = &abs.cells[i];
        let fill = match c.initial_rank.get(i).copied().flatten() {
            Some(r) => rank_colour(r, max_rank, c.semantics),
            None if c.losing.binary_search(&i).is_ok() => LOSING.to_string(),
            None => OUTSIDE.to_string(),
        };
        let rank = c.initial_rank.get(i).copied().flatten();
        let tip = match rank {
            Some(r) => format!("{}: wins, rank {r}", esc(&cell.name)),
            None => format!("{}: loses", esc(&cell.name)),
        };
        let _ = writeln!(
            s,
            "    <polygon points=\"{}\" fill=\"{fill}\"><title>{tip}</title></polygon>",
            points(&cell.poly)?
        );
    }
    let _ = writeln!(s, "  </g>");
    let _ = writeln!(
        s,
        "  <g fill=\"none\" stroke=\"black\" stroke-width=\"2.2\" stroke-dasharray=\"7 4\">"
    );
    let mut names = String::new();
    for r in &sys.regions {
        for piece in &r.pieces {
            let p = piece.intersect(&sys.x)?;
            if !p.is_full_dim()? {
                continue;
            }
            let _ = writeln!(s, "    <polygon points=\"{}\"/>", points(&p)?);
            if let Some(cen) = p.centroid()? {
                let _ = writeln!(
                    names,
                    "    <text x=\"{:.2}\" y=\"{:.2}\">{}</text>",
                    px(cen[0]),
                    py(cen[1]),
                    esc(&r.name)
                );
            }
        }
    }
    let _ = writeln!(s, "  </g>");
    let _ = writeln!(
        s,
        "  <g font-size=\"20\" font-weight=\"bold\" text-anchor=\"middle\" dominant-baseline=\"middle\" \
         fill=\"black\" stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\">"
    );
    s.push_str(&names);
    let _ = writeln!(s, "  </g>");
    // Axes: X's bounds and the variable names.
    let _ = writeln!(s, "  <g font-size=\"12\" fill=\"#333333\">");
    let xv = sys.state_vars.first().map_or("x1", String::as_str);
    let yv = sys.state_vars.get(1).map_or("x2", String::as_str);
    let bottom = MARGIN + height;
    let _ = writeln!(
        s,
        "    <text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"start\">{}</text>",
        px(x0),
        bottom + 16.0,
        fmt_num(x0)
    );
    let _ = writeln!(
        s,
        "    <text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\">{}</text>",
        px(x1),
        bottom + 16.0,
        fmt_num(x1)
    );
    let _ = writeln!(
        s,
        "    <text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\">{}</text>",
        px((x0 + x1) / 2.0),
        bottom + 30.0,
        esc(xv)
    );
    let _ = writeln!(
        s,
        "    <text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\">{}</text>",
        MARGIN - 4.0,
        bottom,
        fmt_num(y0)
    );
    let _ = writeln!(
        s,
        "    <text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\" dominant-baseline=\"hanging\">{}</text>",
        MARGIN - 4.0,
        MARGIN,
        fmt_num(y1)
    );
    let _ = writeln!(
        s,
        "    <text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\">{}</text>",
        MARGIN - 4.0,
        MARGIN + height / 2.0,
        esc(yv)
    );
    let _ = writeln!(s, "  </g>");
    // Legend.
    let lx = PLOT_WIDTH + 2.0 * MARGIN;
    let mut ly = MARGIN;
    let _ = writeln!(s, "  <g font-size=\"12\">");
    let mut swatch = |s: &mut String, fill: &str, text: &str| {
        let _ = writeln!(
            s,
            "    <rect x=\"{lx:.0}\" y=\"{ly:.0}\" width=\"16\" height=\"16\" fill=\"{fill}\" stroke=\"#555555\"/>\n    <text x=\"{:.0}\" y=\"{:.0}\">{}</text>",
            lx + 22.0,
            ly + 12.0,
            esc(text)
        );
        ly += 22.0;
    };
    match c.semantics {
        Semantics::Paper => swatch(&mut s, &rank_colour(1, 1, c.semantics), "K_M ≠ ∅"),
        Semantics::Game => {
            for r in 0..=max_rank {
                if c.initial_rank.contains(&Some(r)) {
                    swatch(
                        &mut s,
                        &rank_colour(r, max_rank, c.semantics),
                        &format!("wins, rank {r}"),
                    );
                }
            }
        }
    }
    swatch(&mut s, LOSING, "loses");
    swatch(
        &mut s,
        OUTSIDE,
        match c.semantics {
            Semantics::Paper => "outside X^q",
            Semantics::Game => "spec cannot start",
        },
    );
    let _ = writeln!(s, "  </g>");
    s.push_str("</svg>\n");
    Ok(Some(s))
}

/// Rank 0 dark green to the highest rank light yellow-green (`game`); one blue (`paper`).
fn rank_colour(r: usize, max: usize, sem: Semantics) -> String {
    if sem == Semantics::Paper {
        return "#4a90d9".to_string();
    }
    let t = if max == 0 { 0.0 } else { r as f64 / max as f64 };
    let lerp = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    // #1a7f37 (rank 0) → #c7e9a0 (highest rank)
    format!(
        "#{:02x}{:02x}{:02x}",
        lerp(26.0, 199.0),
        lerp(127.0, 233.0),
        lerp(55.0, 160.0)
    )
}

fn fmt_num(x: f64) -> String {
    let r = (x * 1000.0).round() / 1000.0;
    if r == 0.0 {
        "0".into()
    } else {
        format!("{r}")
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
