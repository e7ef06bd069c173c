//! The legend of a picture ([`super::svg`]): swatches of the ranks (or one colour bar when
//! there are many), of the set a controller of a spec beyond co-safe is about
//! ([`super::svg_forever`]), of the losing and outside cells, of the layers drawn over the
//! cells, and lines of the regions, mode domains and trajectory.

use super::svg::{esc, Picture, LOSING, MARGIN, MODE_COLOUR, OUTSIDE, PLOT_WIDTH, TRAJECTORY};
use super::svg_forever::ForeverKind;
use crate::model::Semantics;
use std::fmt::Write as _;

/// The legend, in its own column right of the plot; the `y` below its last entry.
pub(super) fn legend(
    s: &mut String,
    pic: &Picture,
    max_rank: usize,
    sem: Semantics,
    one_d: bool,
    traj: bool,
) -> f64 {
    let lx = PLOT_WIDTH + 2.0 * MARGIN - 16.0;
    let mut ly = MARGIN;
    let _ = writeln!(s, "  <g font-size=\"12\">");
    // Many ranks: one colour bar instead of a swatch per rank.
    let bar =
        pic.semantics.is_some() && sem == Semantics::Game && ranks_shown(pic) > MAX_RANK_SWATCHES;
    if bar {
        ly = rank_bar(s, lx, ly, max_rank);
    }
    let swatch = |s: &mut String, ly: &mut f64, fill: &str, text: &str| {
        let _ = writeln!(
            s,
            "    <rect x=\"{lx:.0}\" y=\"{ly:.0}\" width=\"16\" height=\"16\" fill=\"{fill}\" stroke=\"#555555\"/>\n    <text x=\"{:.0}\" y=\"{:.0}\">{}</text>",
            lx + 22.0,
            *ly + 12.0,
            esc(text)
        );
        *ly += 22.0;
    };
    // A spec beyond co-safe names its set: the invariant set in place of the ranks (a safety
    // controller's are all 0), the recurrent or stay set under them.
    let set = pic.forever.as_ref().map(|f| f.kind);
    let invariant = set == Some(ForeverKind::Invariant);
    if pic.semantics.is_some() {
        match sem {
            Semantics::Paper => swatch(s, &mut ly, &rank_colour(1, 1, sem), "K_M ≠ ∅"),
            Semantics::Game if bar || invariant => {}
            Semantics::Game => {
                for r in 0..=max_rank {
                    if pic.cells.iter().any(|c| c.rank == Some(r)) {
                        swatch(
                            s,
                            &mut ly,
                            &rank_colour(r, max_rank, sem),
                            &format!("wins, rank {r}"),
                        );
                    }
                }
            }
        }
        if let Some(kind) = set {
            ly = super::svg_forever::legend_entry(s, lx, ly, kind);
        }
        swatch(s, &mut ly, LOSING, "loses");
        if pic.cells.iter().any(|c| c.rank.is_none() && !c.losing) {
            swatch(
                s,
                &mut ly,
                OUTSIDE,
                match sem {
                    Semantics::Paper => "outside X^q",
                    Semantics::Game => "spec cannot start",
                },
            );
        }
        swatch(s, &mut ly, "url(#remainder)", "remainder: no cell");
    }
    ly = layer_entries(s, lx, ly, pic);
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
        ly += 22.0;
    }
    let _ = writeln!(s, "  </g>");
    ly
}

/// The swatches of the layers drawn over the cells at `(lx, ly)`; the `ly` below them.
fn layer_entries(s: &mut String, lx: f64, mut ly: f64, pic: &Picture) -> f64 {
    for l in &pic.layers {
        let dash = if l.dashed {
            " stroke-dasharray=\"4 3\""
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "    <rect x=\"{lx:.0}\" y=\"{ly:.0}\" width=\"16\" height=\"16\" fill=\"{}\" fill-opacity=\"{}\" stroke=\"{}\"{dash}/>\n    <text x=\"{:.0}\" y=\"{:.0}\">{}</text>",
            l.fill,
            l.opacity,
            l.stroke,
            lx + 22.0,
            ly + 12.0,
            esc(&l.label)
        );
        ly += 22.0;
    }
    ly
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
pub(super) fn rank_colour(r: usize, max: usize, sem: Semantics) -> String {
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
