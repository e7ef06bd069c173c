//! `*.svg` pictures of controllers, like the paper's Figure 2: every cell of A_M drawn in the
//! plane (2-D) or along a strip (1-D), coloured by the rank of its initial product state when
//! the controller wins from it, grey when it could start the spec but loses, pale yellow where
//! the spec cannot start; the remainder `X \ ∪X_M` (no cell) hatched; task regions dashed
//! with bold names, mode domains solid with italic names; for a spec beyond co-safe, the set
//! its game is about ([`super::svg_forever`]); axes with ticks; optionally a
//! trajectory (`pwac simulate --svg`). Systems with more than two state variables get no
//! picture (the caller says so). Deterministic: coordinates are printed with a fixed number
//! of decimals, labels placed in declaration order.

use super::svg_axes::{axes, trajectory_svg};
use super::svg_forever::{forever_set, Forever, ForeverKind};
use super::svg_legend::{legend, rank_colour};
use crate::abstraction::Abstraction;
use crate::model::{Semantics, System};
use crate::polytope::{Polytope, Result};
use crate::synthesis::Controller;
use std::fmt::Write as _;

/// Width of the drawing area in pixels (the height follows X's aspect ratio in 2-D).
pub(super) const PLOT_WIDTH: f64 = 640.0;
/// Margin around the plot (pixels), room for the title and the axes.
pub(super) const MARGIN: f64 = 56.0;
/// Width of the legend column (pixels).
const LEGEND_WIDTH: f64 = 210.0;
/// Room under the legend's last entry (pixels), in pictures sized to hold their legend.
const LEGEND_FOOT: f64 = 12.0;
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
pub(super) const LOSING: &str = "#d9d9d9";
/// Colour of cells where the spec cannot start (its automaton is in the rejecting sink).
pub(super) const OUTSIDE: &str = "#fff4d6";
/// Colour of mode-domain outlines and names.
pub(super) const MODE_COLOUR: &str = "#7b3294";
/// Colour of the trajectory.
pub(super) const TRAJECTORY: &str = "#d7301f";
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
    /// Shapes drawn over the cells, in order, each with its legend entry (`pwac diff --svg`).
    pub layers: Vec<Layer>,
    /// For a spec beyond co-safe, the set its controller keeps runs in or returns to
    /// ([`super::svg_forever`]); `None` otherwise.
    pub forever: Option<Forever>,
}

/// Shapes drawn over a picture's cells: one fill, one outline, one legend entry.
#[derive(Debug, Clone)]
pub struct Layer {
    /// The legend's text.
    pub label: String,
    /// The fill colour (`none` for outlines only).
    pub fill: String,
    /// The outline colour.
    pub stroke: String,
    /// The fill's opacity.
    pub opacity: f64,
    /// Dashed outlines.
    pub dashed: bool,
    /// The shapes, each with its tooltip.
    pub shapes: Vec<(Polytope, String)>,
}

/// What a picture is drawn on: the system's name and variables, X, the mode domains and the
/// regions — from a [`System`] ([`Scene::of`]) or from the model a file embeds.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The system's name.
    pub name: String,
    /// The state variables (the axes).
    pub state_vars: Vec<String>,
    /// X.
    pub x: Polytope,
    /// Per mode, its name and domain.
    pub modes: Vec<(String, Polytope)>,
    /// Per region, its name and pieces.
    pub regions: Vec<(String, Vec<Polytope>)>,
    /// A note for the title (the disturbance's, [`super::abstraction::disturbance_note`]).
    pub note: Option<String>,
}

impl Scene {
    /// The scene of a system.
    pub fn of(sys: &System) -> Scene {
        Scene {
            name: sys.name.clone(),
            state_vars: sys.state_vars.clone(),
            x: sys.x.clone(),
            modes: sys
                .modes
                .iter()
                .map(|m| (m.name.clone(), m.domain.clone()))
                .collect(),
            regions: sys
                .regions
                .iter()
                .map(|r| (r.name.clone(), r.pieces.clone()))
                .collect(),
            note: super::abstraction::disturbance_note(sys),
        }
    }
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
            layers: Vec::new(),
            forever: None,
        }
    }

    /// The regions and mode domains only (an open-loop trajectory).
    pub fn regions_only(sys: &System) -> Picture {
        Picture {
            title: format!("{} — open loop", sys.name),
            semantics: None,
            cells: Vec::new(),
            layers: Vec::new(),
            forever: None,
        }
    }
}

/// The title line of a controller's picture.
pub fn title(spec: &str, sem: Semantics, order: usize, coverage: f64) -> String {
    let sem = sem.name();
    format!(
        "spec {spec} ({sem}), M = {order}, coverage {:.2} %",
        coverage * 100.0
    )
}

/// The picture of a controller, or `None` when the system has more than two state variables.
/// A controller of a spec beyond co-safe shows its set ([`super::svg_forever`]).
pub fn controller_svg(sys: &System, abs: &Abstraction, c: &Controller) -> Result<Option<String>> {
    let mut pic = Picture::of_controller(abs, c);
    pic.forever = forever_set(sys, abs, c);
    picture_svg(sys, &pic, &[])
}

/// Maps model coordinates to pixels.
pub(super) struct Frame {
    pub(super) x0: f64,
    pub(super) x1: f64,
    pub(super) y0: f64,
    pub(super) y1: f64,
    scale_x: f64,
    scale_y: f64,
    pub(super) height: f64,
    pub(super) one_d: bool,
}

impl Frame {
    /// The pixel column of `x`.
    pub(super) fn px(&self, x: f64) -> f64 {
        MARGIN + (x - self.x0) * self.scale_x
    }
    /// The pixel row of `y` (the picture's y axis points down).
    pub(super) fn py(&self, y: f64) -> f64 {
        MARGIN + (self.y1 - y) * self.scale_y
    }
    /// A polytope's outline as SVG points: its polygon in 2-D, its interval as a bar of the
    /// strip in 1-D (`band` = the bar's top and bottom in pixels).
    pub(super) fn points(&self, p: &Polytope, band: (f64, f64)) -> Result<String> {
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

/// A picture with an optional trajectory (a list of states), or `None` when the system has
/// more than two state variables.
pub fn picture_svg(sys: &System, pic: &Picture, trajectory: &[Vec<f64>]) -> Result<Option<String>> {
    scene_svg(&Scene::of(sys), pic, trajectory)
}

/// [`picture_svg`] on a scene (the model a file embeds, for `pwac diff --svg`).
pub fn scene_svg(sys: &Scene, pic: &Picture, trajectory: &[Vec<f64>]) -> Result<Option<String>> {
    let dim = sys.x.dim();
    if dim == 0 || dim > 2 {
        return Ok(None);
    }
    let f = Frame::of(sys, dim == 1)?;
    let one_d = f.one_d;
    // The strip's bars: cells fill it, regions and domains sit in bands above it.
    let strip = (MARGIN, MARGIN + STRIP_HEIGHT);
    let panel = if one_d && !trajectory.is_empty() {
        (trajectory.len() as f64 * STEP_HEIGHT).min(MAX_PANEL)
    } else {
        0.0
    };
    let extra_1d = if one_d { 40.0 + panel } else { 0.0 };
    let w = PLOT_WIDTH + 2.0 * MARGIN + LEGEND_WIDTH;
    // The legend comes last in the file but is laid out first: a picture of a spec beyond
    // co-safe is made tall enough to hold it (co-safe pictures keep their fixed minimum,
    // so their bytes do not change).
    let max_rank = pic.cells.iter().filter_map(|c| c.rank).max().unwrap_or(0);
    let sem = pic.semantics.unwrap_or(Semantics::Game);
    let mut legend_s = String::new();
    let legend_end = legend(
        &mut legend_s,
        pic,
        max_rank,
        sem,
        one_d,
        !trajectory.is_empty(),
    );
    let mut h = (f.height + 2.0 * MARGIN + extra_1d).max(MARGIN + 260.0);
    if pic.forever.is_some() {
        h = h.max(legend_end + LEGEND_FOOT);
    }
    let mut s = String::new();
    header(&mut s, sys, pic, &f, (w, h));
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
    cells_svg(&mut s, &f, pic, strip, max_rank, sem)?;
    if let Some(set) = &pic.forever {
        super::svg_forever::draw(&mut s, &f, set, &pic.cells, strip)?;
    }
    layers_svg(&mut s, &f, pic, strip)?;
    outlines_svg(&mut s, sys, &f)?;
    axes(&mut s, sys, &f, panel, trajectory.len());
    trajectory_svg(&mut s, &f, trajectory, panel);
    s.push_str(&legend_s);
    s.push_str("</svg>\n");
    Ok(Some(s))
}

impl Frame {
    /// The frame of a scene: X's bounding box on the plot (in 1-D, along the strip).
    fn of(sys: &Scene, one_d: bool) -> Result<Frame> {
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
        Ok(Frame {
            x0,
            x1,
            y0,
            y1,
            scale_x,
            scale_y,
            height,
            one_d,
        })
    }
}

/// The `<svg>` element, the title, the hatch pattern of the remainder, the background and the
/// note when the axes are not to scale; `(w, h)` is the picture's size in pixels.
fn header(s: &mut String, sys: &Scene, pic: &Picture, f: &Frame, (w, h): (f64, f64)) {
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
    if let Some(note) = &sys.note {
        head = format!("{head} — {}", esc(note));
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
        if f.one_d { TITLE_1D } else { MARGIN * 0.45 }
    );
    if !f.one_d && f.scale_y != f.scale_x {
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
}

/// The mode domains (solid, thin, italic names; in 1-D a band just above the strip, the
/// regions' band above it, their names between the two and the title above all) and the task
/// regions (dashed, bold names at their centroids, moved apart when they collide).
fn outlines_svg(s: &mut String, sys: &Scene, f: &Frame) -> Result<()> {
    let one_d = f.one_d;
    let mut labels = Labels::default();
    let dom_band = (MARGIN - 12.0, MARGIN - 4.0);
    let reg_band = (MARGIN - 34.0, MARGIN - 26.0);
    let mut mode_names = String::new();
    if sys.modes.len() > 1 || one_d {
        let _ = writeln!(
            s,
            "  <g fill=\"none\" stroke=\"{MODE_COLOUR}\" stroke-width=\"1.6\">"
        );
        for (m_name, domain) in &sys.modes {
            let p = domain.intersect(&sys.x)?;
            if !p.is_full_dim()? {
                continue;
            }
            let _ = writeln!(s, "    <polygon points=\"{}\"/>", f.points(&p, dom_band)?);
            let tw = m_name.chars().count() as f64 * 12.0 * CHAR_WIDTH;
            let (ax, ay) = if one_d {
                // In 1-D, near the domain's left end, in the band above the strip.
                let pb = p.bounding_box()?;
                (f.px(pb.lo[0]) + 4.0 + tw / 2.0, dom_band.0 - 7.0)
            } else {
                mode_anchor(f, &p, tw)?
            };
            let (lx, ly) = labels.place(ax, ay, m_name, 12.0);
            let _ = writeln!(
                mode_names,
                "    <text x=\"{lx:.2}\" y=\"{ly:.2}\">{}</text>",
                esc(m_name)
            );
        }
        let _ = writeln!(s, "  </g>");
    }
    let _ = writeln!(
        s,
        "  <g fill=\"none\" stroke=\"black\" stroke-width=\"2.2\" stroke-dasharray=\"7 4\">"
    );
    let mut names = String::new();
    for (r_name, pieces) in &sys.regions {
        for piece in pieces {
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
                let (lx, ly) = labels.place(cx, cy, r_name, LABEL_FONT);
                let _ = writeln!(
                    names,
                    "    <text x=\"{lx:.2}\" y=\"{ly:.2}\">{}</text>",
                    esc(r_name)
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
    Ok(())
}

/// The cells, each filled by its rank (or as losing, outside, or in the invariant set) with
/// its tooltip.
fn cells_svg(
    s: &mut String,
    f: &Frame,
    pic: &Picture,
    strip: (f64, f64),
    max_rank: usize,
    sem: Semantics,
) -> Result<()> {
    // Losing and outside cells first, then winning cells from the highest rank down, so
    // that the union of the winning cells (they overlap) shows on top in its best rank.
    let mut order: Vec<usize> = (0..pic.cells.len()).collect();
    order.sort_by_key(|&i| match pic.cells[i].rank {
        None => (0, 0, i),
        Some(r) => (1, usize::MAX - r, i),
    });
    // A safety controller's winning cells are its invariant set, filled and named as such.
    let invariant = pic
        .forever
        .as_ref()
        .filter(|set| set.kind == ForeverKind::Invariant);
    let in_invariant = |i: usize| invariant.is_some_and(|set| set.cells.binary_search(&i).is_ok());
    let _ = writeln!(s, "  <g stroke=\"#555555\" stroke-width=\"0.6\">");
    for i in order {
        let cell = &pic.cells[i];
        let fill = match cell.rank {
            _ if in_invariant(i) => ForeverKind::Invariant.fill(),
            Some(r) => rank_colour(r, max_rank, sem),
            None if cell.losing => LOSING.to_string(),
            None => OUTSIDE.to_string(),
        };
        let tip = match cell.rank {
            _ if in_invariant(i) => {
                format!("{}: {}", esc(&cell.name), ForeverKind::Invariant.name())
            }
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
    Ok(())
}

/// The layers over the cells, each a group named by its legend text (`data-layer`).
fn layers_svg(s: &mut String, f: &Frame, pic: &Picture, strip: (f64, f64)) -> Result<()> {
    for l in &pic.layers {
        let dash = if l.dashed {
            " stroke-dasharray=\"4 3\""
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "  <g data-layer=\"{}\" fill=\"{}\" fill-opacity=\"{}\" stroke=\"{}\" stroke-width=\"0.8\"{dash}>",
            esc(&l.label),
            l.fill,
            l.opacity,
            l.stroke
        );
        for (p, tip) in &l.shapes {
            let _ = writeln!(
                s,
                "    <polygon points=\"{}\"><title>{}</title></polygon>",
                f.points(p, strip)?,
                esc(tip)
            );
        }
        let _ = writeln!(s, "  </g>");
    }
    Ok(())
}

/// Pictures stacked top to bottom in one SVG (each a nested `<svg>` at its offset); the
/// width is the widest's.
pub fn stack(panels: &[String]) -> String {
    let size = |p: &str, key: &str| -> f64 {
        let at = format!(" {key}=\"");
        p.find(&at)
            .and_then(|i| p[i + at.len()..].split('"').next())
            .and_then(|v| v.parse().ok())
            .unwrap_or(0.0)
    };
    let w = panels.iter().map(|p| size(p, "width")).fold(0.0, f64::max);
    let mut y = 0.0;
    let mut body = String::new();
    for p in panels {
        body.push_str(&p.replacen("<svg ", &format!("<svg x=\"0\" y=\"{y:.0}\" "), 1));
        y += size(p, "height");
    }
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{y:.0}\" \
         viewBox=\"0 0 {w:.0} {y:.0}\" font-family=\"sans-serif\">\n{body}</svg>\n"
    )
}

/// A tick label or ratio: rounded to 3 decimals, `0` without a sign.
pub(super) fn fmt_num(x: f64) -> String {
    let r = (x * 1000.0).round() / 1000.0;
    if r == 0.0 {
        "0".into()
    } else {
        format!("{r}")
    }
}

pub(super) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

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
