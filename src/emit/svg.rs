//! `*.svg` pictures of controllers, like the paper's Figure 2: every cell of A_M drawn in the
//! plane (2-D) or along a strip (1-D), coloured by the rank of its initial product state when
//! the controller wins from it, grey when it could start the spec but loses, pale yellow where
//! the spec cannot start; the remainder `X \ ∪X_M` (no cell) hatched; task regions dashed
//! with bold names, mode domains solid with italic names; axes with ticks; optionally a
//! trajectory (`pwac simulate --svg`). Systems with more than two state variables get no
//! picture (the caller says so). Deterministic: coordinates are printed with a fixed number
//! of decimals, labels placed in declaration order.

use crate::abstraction::Abstraction;
use crate::model::{Semantics, System};
use crate::polytope::{Polytope, Result};
use crate::synthesis::Controller;
use std::fmt::Write as _;

/// Width of the drawing area in pixels (the height follows X's aspect ratio in 2-D).
const PLOT_WIDTH: f64 = 640.0;
/// Margin around the plot (pixels), room for the title and the axes.
const MARGIN: f64 = 56.0;
/// Width of the legend column (pixels).
const LEGEND_WIDTH: f64 = 210.0;
/// Height of the 1-D strip (pixels).
const STRIP_HEIGHT: f64 = 70.0;
/// The range of a 2-D plot's height in pixels. Within it both axes have one scale; an X
/// much wider than high (or higher than wide) is stretched to the nearer bound instead of
/// being drawn a few pixels thin, and the picture says that its axes are not to scale.
const PLOT_HEIGHT_RANGE: (f64, f64) = (160.0, 960.0);
/// The title's baseline in 1-D, above the bands of the regions and mode domains.
const TITLE_1D: f64 = 17.0;
/// Pixels per step of the 1-D trajectory panel, and its largest height.
const STEP_HEIGHT: f64 = 14.0;
const MAX_PANEL: f64 = 420.0;
/// Colour of cells that could start the spec but lose.
const LOSING: &str = "#d9d9d9";
/// Colour of cells where the spec cannot start (its automaton is in the rejecting sink).
const OUTSIDE: &str = "#fff4d6";
/// Colour of mode-domain outlines and names.
const MODE_COLOUR: &str = "#7b3294";
/// Colour of the trajectory.
const TRAJECTORY: &str = "#d7301f";
/// Font size of region names; their width is estimated at this fraction of it per character.
const LABEL_FONT: f64 = 18.0;
const CHAR_WIDTH: f64 = 0.62;

/// One cell of a picture.
#[derive(Debug, Clone)]
pub struct PicCell {
    /// Its stable name (the picture's tooltips).
    pub name: String,
    /// Its polytope.
    pub poly: Polytope,
    /// The rank of its initial product state when it wins.
    pub rank: Option<usize>,
    /// It could start the spec but loses (otherwise, without a rank, the spec cannot start).
    pub losing: bool,
}

/// What a picture shows: a controller's cells, or only the regions (`cells` empty).
#[derive(Debug, Clone)]
pub struct Picture {
    /// The title line (`spec tour (game), M = 4, coverage 0.59 %`); empty for none.
    pub title: String,
    /// The controller's semantics (`None`: no controller).
    pub semantics: Option<Semantics>,
    /// The cells.
    pub cells: Vec<PicCell>,
}

impl Picture {
    /// The picture of a controller on its abstraction.
    pub fn of_controller(abs: &Abstraction, c: &Controller) -> Picture {
        Picture {
            title: if abs.rounds.is_empty() {
                title(&c.spec, c.semantics, c.order, c.coverage)
            } else {
                // A refined cover: no order, its size instead.
                title(&c.spec, c.semantics, 0, c.coverage)
                    .replace("M = 0", &format!("refined, {} cells", abs.cells.len()))
            },
            semantics: Some(c.semantics),
            cells: abs
                .cells
                .iter()
                .enumerate()
                .map(|(i, cell)| PicCell {
                    name: cell.name.clone(),
                    poly: cell.poly.clone(),
                    rank: c.initial_rank.get(i).copied().flatten(),
                    losing: c.losing.binary_search(&i).is_ok(),
                })
                .collect(),
        }
    }

    /// The regions and mode domains only (an open-loop trajectory).
    pub fn regions_only(sys: &System) -> Picture {
        Picture {
            title: format!("{} — open loop", sys.name),
            semantics: None,
            cells: Vec::new(),
        }
    }
}

/// The title line of a controller's picture.
pub fn title(spec: &str, sem: Semantics, order: usize, coverage: f64) -> String {
    let sem = match sem {
        Semantics::Paper => "paper",
        Semantics::Game => "game",
    };
    format!(
        "spec {spec} ({sem}), M = {order}, coverage {:.2} %",
        coverage * 100.0
    )
}

/// The picture of a controller, or `None` when the system has more than two state variables.
pub fn controller_svg(sys: &System, abs: &Abstraction, c: &Controller) -> Result<Option<String>> {
    picture_svg(sys, &Picture::of_controller(abs, c), &[])
}

/// Maps model coordinates to pixels.
struct Frame {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    scale_x: f64,
    scale_y: f64,
    height: f64,
    one_d: bool,
}

impl Frame {
    fn px(&self, x: f64) -> f64 {
        MARGIN + (x - self.x0) * self.scale_x
    }
    fn py(&self, y: f64) -> f64 {
        MARGIN + (self.y1 - y) * self.scale_y
    }
    /// A polytope's outline as SVG points: its polygon in 2-D, its interval as a bar of the
    /// strip in 1-D (`band` = the bar's top and bottom in pixels).
    fn points(&self, p: &Polytope, band: (f64, f64)) -> Result<String> {
        let mut s = String::new();
        if self.one_d {
            let bb = p.bounding_box()?;
            let (l, h) = (self.px(bb.lo[0]), self.px(bb.hi[0]));
            let _ = write!(
                s,
                "{l:.2},{:.2} {h:.2},{:.2} {h:.2},{:.2} {l:.2},{:.2}",
                band.0, band.0, band.1, band.1
            );
            return Ok(s);
        }
        for v in p.vertices()? {
            let _ = write!(s, "{:.2},{:.2} ", self.px(v[0]), self.py(v[1]));
        }
        Ok(s.trim_end().to_string())
    }
    /// Where a name goes: the centroid (2-D), the middle of the interval at height `y` (1-D).
    fn anchor(&self, p: &Polytope, y: f64) -> Result<Option<(f64, f64)>> {
        if self.one_d {
            let bb = p.bounding_box()?;
            return Ok(Some((self.px((bb.lo[0] + bb.hi[0]) / 2.0), y)));
        }
        Ok(p.centroid()?.map(|c| (self.px(c[0]), self.py(c[1]))))
    }
}

/// Places labels so that their estimated boxes do not overlap: each goes at its anchor or,
/// if that box meets a placed one, one line lower (then higher), deterministically.
#[derive(Default)]
struct Labels {
    placed: Vec<(f64, f64, f64, f64)>,
}

impl Labels {
    fn place(&mut self, x: f64, y: f64, text: &str, font: f64) -> (f64, f64) {
        let w = text.chars().count() as f64 * font * CHAR_WIDTH;
        let h = font * 1.15;
        let meets = |cx: f64, cy: f64, placed: &[(f64, f64, f64, f64)]| {
            placed.iter().any(|&(a, b, c, d)| {
                cx - w / 2.0 < c && cx + w / 2.0 > a && cy - h / 2.0 < d && cy + h / 2.0 > b
            })
        };
        let mut at = (x, y);
        for k in 0..24 {
            // 0, +1, -1, +2, -2, … lines.
            let shift = if k % 2 == 0 {
                (k / 2) as f64
            } else {
                -(((k + 1) / 2) as f64)
            };
            let cy = y + shift * h;
            if !meets(x, cy, &self.placed) {
                at = (x, cy);
                break;
            }
        }
        self.placed.push((
            at.0 - w / 2.0,
            at.1 - h / 2.0,
            at.0 + w / 2.0,
            at.1 + h / 2.0,
        ));
        at
    }
}

/// Where a mode's name goes in 2-D: near the top-left corner of its domain `p`'s box, where
/// region names are not, when that point is in `p`; otherwise (a slanted domain) in the
/// upper half of the largest disc that fits in `p` on the picture.
fn mode_anchor(f: &Frame, p: &Polytope, text_width: f64) -> Result<(f64, f64)> {
    let bb = p.bounding_box()?;
    let corner = (
        f.px(bb.lo[0]) + 4.0 + text_width / 2.0,
        f.py(bb.hi[1]) + 12.0,
    );
    let data = [
        f.x0 + (corner.0 - MARGIN) / f.scale_x,
        f.y1 - (corner.1 - MARGIN) / f.scale_y,
    ];
    if p.contains_point(&data, 0.0) {
        return Ok(corner);
    }
    // The disc on the picture: the Chebyshev ball of p in pixel coordinates, whose axes
    // may have different scales.
    let (sx, sy) = (f.scale_x, f.scale_y);
    let a = p.a();
    let mut rows = nalgebra::DMatrix::zeros(a.nrows(), 2);
    for r in 0..a.nrows() {
        rows[(r, 0)] = a[(r, 0)] / sx;
        rows[(r, 1)] = a[(r, 1)] / sy;
    }
    let pix = Polytope::new(rows, p.b().clone())?;
    let Some(ball) = pix.chebyshev()? else {
        return Ok(corner);
    };
    // Pixel coordinates of the centre (the picture's y axis points down).
    let (cx, cy) = (f.px(ball.center[0] / sx), f.py(ball.center[1] / sy));
    Ok((cx, cy - 0.5 * ball.radius))
}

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

/// A picture with an optional trajectory (a list of states), or `None` when the system has
/// more than two state variables.
pub fn picture_svg(sys: &System, pic: &Picture, trajectory: &[Vec<f64>]) -> Result<Option<String>> {
    let dim = sys.x.dim();
    if dim == 0 || dim > 2 {
        return Ok(None);
    }
    let one_d = dim == 1;
    let bb = sys.x.bounding_box()?;
    let (x0, x1) = (bb.lo[0], bb.hi[0]);
    let scale_x = PLOT_WIDTH / (x1 - x0).max(f64::MIN_POSITIVE);
    let (y0, y1, scale_y, height) = if one_d {
        (0.0, 1.0, STRIP_HEIGHT, STRIP_HEIGHT)
    } else {
        let (y0, y1) = (bb.lo[1], bb.hi[1]);
        let span = (y1 - y0).max(f64::MIN_POSITIVE);
        let height = (span * scale_x).clamp(PLOT_HEIGHT_RANGE.0, PLOT_HEIGHT_RANGE.1);
        (y0, y1, height / span, height)
    };
    let f = Frame {
        x0,
        x1,
        y0,
        y1,
        scale_x,
        scale_y,
        height,
        one_d,
    };
    // The strip's bars: cells fill it, regions and domains sit in bands above it.
    let strip = (MARGIN, MARGIN + STRIP_HEIGHT);
    let panel = if one_d && !trajectory.is_empty() {
        (trajectory.len() as f64 * STEP_HEIGHT).min(MAX_PANEL)
    } else {
        0.0
    };
    let extra_1d = if one_d { 40.0 + panel } else { 0.0 };
    let w = PLOT_WIDTH + 2.0 * MARGIN + LEGEND_WIDTH;
    let h = (f.height + 2.0 * MARGIN + extra_1d).max(MARGIN + 260.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" \
         viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"sans-serif\">"
    );
    let mut head = if pic.title.is_empty() {
        esc(&sys.name)
    } else {
        format!("{} — {}", esc(&sys.name), esc(&pic.title))
    };
    if let Some(note) = super::abstraction::disturbance_note(sys) {
        head = format!("{head} — {}", esc(&note));
    }
    let _ = writeln!(s, "  <title>{head}</title>");
    let _ = writeln!(
        s,
        "  <defs><pattern id=\"remainder\" width=\"8\" height=\"8\" patternUnits=\"userSpaceOnUse\" \
         patternTransform=\"rotate(45)\"><rect width=\"8\" height=\"8\" fill=\"#ffffff\"/>\
         <line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"8\" stroke=\"#e08080\" stroke-width=\"2\"/></pattern></defs>"
    );
    let _ = writeln!(s, "  <rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    let _ = writeln!(
        s,
        "  <text x=\"{MARGIN}\" y=\"{:.0}\" font-size=\"15\">{head}</text>",
        if one_d { TITLE_1D } else { MARGIN * 0.45 }
    );
    if !one_d && f.scale_y != f.scale_x {
        let _ = writeln!(
            s,
            "  <text x=\"{MARGIN}\" y=\"{:.0}\" font-size=\"11\" fill=\"#555555\">axes not to \
             scale: one unit of {} is drawn {} times as long as one of {}</text>",
            MARGIN * 0.45 + 16.0,
            esc(&sys.state_vars[1]),
            fmt_num(f.scale_y / f.scale_x),
            esc(&sys.state_vars[0])
        );
    }
    // X itself, hatched: whatever no cell covers (the remainder) shows through.
    let _ = writeln!(
        s,
        "  <polygon points=\"{}\" fill=\"{}\" stroke=\"#555555\"/>",
        f.points(&sys.x, strip)?,
        if pic.cells.is_empty() {
            "#ffffff"
        } else {
            "url(#remainder)"
        }
    );
    // Losing and outside cells first, then winning cells from the highest rank down, so
    // that the union of the winning cells (they overlap) shows on top in its best rank.
    let max_rank = pic.cells.iter().filter_map(|c| c.rank).max().unwrap_or(0);
    let sem = pic.semantics.unwrap_or(Semantics::Game);
    let mut order: Vec<usize> = (0..pic.cells.len()).collect();
    order.sort_by_key(|&i| match pic.cells[i].rank {
        None => (0, 0, i),
        Some(r) => (1, usize::MAX - r, i),
    });
    let _ = writeln!(s, "  <g stroke=\"#555555\" stroke-width=\"0.6\">");
    for i in order {
        let cell = &pic.cells[i];
        let fill = match cell.rank {
            Some(r) => rank_colour(r, max_rank, sem),
            None if cell.losing => LOSING.to_string(),
            None => OUTSIDE.to_string(),
        };
        let tip = match cell.rank {
            Some(r) => format!("{}: wins, rank {r}", esc(&cell.name)),
            None if cell.losing => format!("{}: loses", esc(&cell.name)),
            None => format!("{}: the spec cannot start here", esc(&cell.name)),
        };
        let _ = writeln!(
            s,
            "    <polygon points=\"{}\" fill=\"{fill}\"><title>{tip}</title></polygon>",
            f.points(&cell.poly, strip)?
        );
    }
    let _ = writeln!(s, "  </g>");
    let mut labels = Labels::default();
    // Mode domains: solid, thin, italic names (in 1-D a band just above the strip, the
    // regions' band above it, their names between the two and the title above all).
    let dom_band = (MARGIN - 12.0, MARGIN - 4.0);
    let reg_band = (MARGIN - 34.0, MARGIN - 26.0);
    let mut mode_names = String::new();
    if sys.modes.len() > 1 || one_d {
        let _ = writeln!(
            s,
            "  <g fill=\"none\" stroke=\"{MODE_COLOUR}\" stroke-width=\"1.6\">"
        );
        for m in &sys.modes {
            let p = m.domain.intersect(&sys.x)?;
            if !p.is_full_dim()? {
                continue;
            }
            let _ = writeln!(s, "    <polygon points=\"{}\"/>", f.points(&p, dom_band)?);
            let tw = m.name.chars().count() as f64 * 12.0 * CHAR_WIDTH;
            let (ax, ay) = if one_d {
                // In 1-D, near the domain's left end, in the band above the strip.
                let pb = p.bounding_box()?;
                (f.px(pb.lo[0]) + 4.0 + tw / 2.0, dom_band.0 - 7.0)
            } else {
                mode_anchor(&f, &p, tw)?
            };
            let (lx, ly) = labels.place(ax, ay, &m.name, 12.0);
            let _ = writeln!(
                mode_names,
                "    <text x=\"{lx:.2}\" y=\"{ly:.2}\">{}</text>",
                esc(&m.name)
            );
        }
        let _ = writeln!(s, "  </g>");
    }
    // Task regions: dashed, bold names at their centroids, moved apart when they collide.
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
            let _ = writeln!(s, "    <polygon points=\"{}\"/>", f.points(&p, reg_band)?);
            let y = if one_d {
                MARGIN + STRIP_HEIGHT / 2.0
            } else {
                0.0
            };
            if let Some((cx, cy)) = f.anchor(&p, y)? {
                let (lx, ly) = labels.place(cx, cy, &r.name, LABEL_FONT);
                let _ = writeln!(
                    names,
                    "    <text x=\"{lx:.2}\" y=\"{ly:.2}\">{}</text>",
                    esc(&r.name)
                );
            }
        }
    }
    let _ = writeln!(s, "  </g>");
    let _ = writeln!(
        s,
        "  <g font-size=\"{LABEL_FONT}\" font-weight=\"bold\" text-anchor=\"middle\" dominant-baseline=\"middle\" \
         fill=\"black\" stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\">"
    );
    s.push_str(&names);
    let _ = writeln!(s, "  </g>");
    if !mode_names.is_empty() {
        let _ = writeln!(
            s,
            "  <g font-size=\"12\" font-style=\"italic\" text-anchor=\"middle\" dominant-baseline=\"middle\" \
             fill=\"{MODE_COLOUR}\" stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\">"
        );
        s.push_str(&mode_names);
        let _ = writeln!(s, "  </g>");
    }
    axes(&mut s, sys, &f, panel, trajectory.len());
    trajectory_svg(&mut s, &f, trajectory, panel);
    legend(&mut s, pic, max_rank, sem, one_d, !trajectory.is_empty());
    s.push_str("</svg>\n");
    Ok(Some(s))
}

/// Axes with ticks on X's range (and, in 1-D with a trajectory, the time axis).
fn axes(s: &mut String, sys: &System, f: &Frame, panel: f64, steps: usize) {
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
fn trajectory_svg(s: &mut String, f: &Frame, traj: &[Vec<f64>], panel: f64) {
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

/// The legend, in its own column right of the plot.
fn legend(s: &mut String, pic: &Picture, max_rank: usize, sem: Semantics, one_d: bool, traj: bool) {
    let lx = PLOT_WIDTH + 2.0 * MARGIN - 16.0;
    let mut ly = MARGIN;
    let _ = writeln!(s, "  <g font-size=\"12\">");
    // Many ranks: one colour bar instead of a swatch per rank.
    let bar =
        pic.semantics.is_some() && sem == Semantics::Game && ranks_shown(pic) > MAX_RANK_SWATCHES;
    if bar {
        ly = rank_bar(s, lx, ly, max_rank);
    }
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
    if pic.semantics.is_some() {
        match sem {
            Semantics::Paper => swatch(s, &rank_colour(1, 1, sem), "K_M ≠ ∅"),
            Semantics::Game if bar => {}
            Semantics::Game => {
                for r in 0..=max_rank {
                    if pic.cells.iter().any(|c| c.rank == Some(r)) {
                        swatch(
                            s,
                            &rank_colour(r, max_rank, sem),
                            &format!("wins, rank {r}"),
                        );
                    }
                }
            }
        }
        swatch(s, LOSING, "loses");
        if pic.cells.iter().any(|c| c.rank.is_none() && !c.losing) {
            swatch(
                s,
                OUTSIDE,
                match sem {
                    Semantics::Paper => "outside X^q",
                    Semantics::Game => "spec cannot start",
                },
            );
        }
        swatch(s, "url(#remainder)", "remainder: no cell");
    }
    let line = |s: &mut String, ly: f64, style: &str, text: &str, font: &str| {
        let _ = writeln!(
            s,
            "    <line x1=\"{lx:.0}\" y1=\"{:.0}\" x2=\"{:.0}\" y2=\"{:.0}\" {style}/>\n    <text x=\"{:.0}\" y=\"{:.0}\" {font}>{}</text>",
            ly + 8.0,
            lx + 16.0,
            ly + 8.0,
            lx + 22.0,
            ly + 12.0,
            esc(text)
        );
    };
    line(
        s,
        ly,
        "stroke=\"black\" stroke-width=\"2.2\" stroke-dasharray=\"5 3\"",
        if one_d {
            "task region (upper band)"
        } else {
            "task region"
        },
        "font-weight=\"bold\"",
    );
    ly += 22.0;
    line(
        s,
        ly,
        &format!("stroke=\"{MODE_COLOUR}\" stroke-width=\"1.6\""),
        if one_d {
            "mode domain (lower band)"
        } else {
            "mode domain"
        },
        &format!("font-style=\"italic\" fill=\"{MODE_COLOUR}\""),
    );
    ly += 22.0;
    if traj {
        line(
            s,
            ly,
            &format!("stroke=\"{TRAJECTORY}\" stroke-width=\"2\""),
            "trajectory (big dot: x(0))",
            "",
        );
    }
    let _ = writeln!(s, "  </g>");
}

/// Most ranks the legend lists as swatches; beyond, it draws a colour bar (a long list is cut
/// off at the bottom of the picture).
const MAX_RANK_SWATCHES: usize = 8;
/// Height of the legend's colour bar of ranks (pixels).
const RANK_BAR_HEIGHT: f64 = 120.0;

/// How many ranks the cells of `pic` show.
fn ranks_shown(pic: &Picture) -> usize {
    let ranks: std::collections::BTreeSet<usize> =
        pic.cells.iter().filter_map(|c| c.rank).collect();
    ranks.len()
}

/// The ranks `0..=max` as one vertical colour bar at `(lx, ly)`, rank 0 at the top, with the
/// end ranks and the middle one written beside it; the `ly` below it.
fn rank_bar(s: &mut String, lx: f64, ly: f64, max: usize) -> f64 {
    let stops: String = (0..=4)
        .map(|k| {
            let r = (max * k + 2) / 4;
            format!(
                "<stop offset=\"{}%\" stop-color=\"{}\"/>",
                k * 25,
                rank_colour(r, max, Semantics::Game)
            )
        })
        .collect();
    let _ = writeln!(
        s,
        "    <defs><linearGradient id=\"ranks\" x1=\"0\" y1=\"0\" x2=\"0\" y2=\"1\">{stops}</linearGradient></defs>\n    <rect x=\"{lx:.0}\" y=\"{ly:.0}\" width=\"16\" height=\"{RANK_BAR_HEIGHT:.0}\" fill=\"url(#ranks)\" stroke=\"#555555\"/>"
    );
    for (r, at) in [(0, 0.0), (max / 2, 0.5), (max, 1.0)] {
        let y = ly + 4.0 + at * (RANK_BAR_HEIGHT - 8.0);
        let text = if r == 0 {
            "wins, rank 0".to_string()
        } else {
            format!("rank {r}")
        };
        let _ = writeln!(
            s,
            "    <text x=\"{:.0}\" y=\"{:.0}\">{text}</text>",
            lx + 22.0,
            y + 4.0
        );
    }
    ly + RANK_BAR_HEIGHT + 6.0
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

    #[test]
    fn labels_at_the_same_anchor_do_not_overlap() {
        let mut l = Labels::default();
        let a = l.place(100.0, 100.0, "west", LABEL_FONT);
        let b = l.place(100.0, 100.0, "all_docks", LABEL_FONT);
        let c = l.place(100.0, 100.0, "east", LABEL_FONT);
        let h = LABEL_FONT * 1.15;
        for (p, q) in [(a, b), (a, c), (b, c)] {
            assert!((p.1 - q.1).abs() >= h - 1e-9, "{p:?} {q:?}");
        }
    }
}
