//! `pwac diff --svg OUT.svg`: the winning area each controller gained and lost, drawn over its
//! old and new covers (1-D and 2-D systems). One panel per changed controller whose winning
//! change is exact ([`super::winning`]), stacked: the new cover coloured by the new
//! controller's ranks (as `compile`'s picture), the old cover's cells outlined, the area
//! gained filled blue and the area lost filled red — the same pieces whose areas the report
//! gives, so the picture and the numbers cannot disagree.

use super::winning::{self, Pieces};
use super::{Detail, DiffError, Report};
use crate::document::{CellDoc, ControllerDoc, PolytopeDoc, SystemDoc};
use crate::emit::svg::{self, Layer, PicCell, Picture, Scene};
use crate::model::Semantics;
use crate::polytope::polygon::Polygon;
use crate::polytope::Polytope;
use std::path::Path;

/// Fill of the winning area gained.
const GAINED: &str = "#2166ac";
/// Fill of the winning area lost.
const LOST: &str = "#d7191c";
/// Opacity of both fills: the cells and regions under them stay visible.
const OVERLAY_OPACITY: f64 = 0.6;

/// Why no picture can be drawn.
fn no_picture(path: &Path, why: String) -> DiffError {
    DiffError::NoPicture {
        path: path.display().to_string(),
        why,
    }
}

/// The picture of a report's controllers: `old` and `new` are the paths the report compared
/// (two directories, or two controller files).
pub fn diff_svg(old: &Path, new: &Path, report: &Report) -> Result<String, DiffError> {
    let mut panels = Vec::new();
    let mut skipped = Vec::new();
    for f in &report.files {
        let Detail::Controller(d) = &f.detail else {
            continue;
        };
        let (pa, pb) = if new.is_dir() {
            (
                old.join(f.renamed_from.as_deref().unwrap_or(&f.file)),
                new.join(&f.file),
            )
        } else {
            (old.to_path_buf(), new.to_path_buf())
        };
        match d.winning.as_deref() {
            Some(w) if w.method == "exact" => {}
            Some(w) => {
                skipped.push(format!("`{}`: {}", f.file, w.method));
                continue;
            }
            None => {
                skipped.push(format!("`{}`: no cells or model embedded", f.file));
                continue;
            }
        }
        let (a, b) = (read(&pa)?, read(&pb)?);
        let Some(pieces) = winning::pieces(&a, &b) else {
            continue;
        };
        if let Some(p) = panel(&a, &b, &pieces)? {
            panels.push(p);
        }
    }
    if panels.is_empty() {
        let why = if skipped.is_empty() {
            "no controller differs between the two sides (pictures are of controllers)".into()
        } else {
            format!("no controller change can be drawn: {}", skipped.join("; "))
        };
        return Err(no_picture(new, why));
    }
    Ok(svg::stack(&panels))
}

/// A controller file, typed, read as a stream with its entries reduced (their ranks are all
/// a picture needs of them, [`super::reduced`]).
fn read(p: &Path) -> Result<ControllerDoc, DiffError> {
    let r = super::reduced::reduce_file(&p.display().to_string())?;
    serde_json::from_value(r.doc).map_err(|e| DiffError::Json {
        path: p.display().to_string(),
        reason: e.to_string(),
    })
}

/// One controller's panel, or `None` above two dimensions.
fn panel(a: &ControllerDoc, b: &ControllerDoc, p: &Pieces) -> Result<Option<String>, DiffError> {
    let geo = |e: crate::polytope::PolytopeError| DiffError::Shape {
        path: b.spec.clone(),
        format: "pwac-controller".into(),
        what: format!("a polytope cannot be drawn: {e}"),
    };
    let Some(model) = b.model.as_ref() else {
        return Ok(None);
    };
    let scene = scene(model).map_err(geo)?;
    let dim = p.dim;
    let ranks = winning::initial_ranks(b);
    let cells = b.cells.as_deref().unwrap_or_default();
    let mut pic_cells = Vec::with_capacity(cells.len());
    for (c, rank) in cells.iter().zip(ranks) {
        pic_cells.push(PicCell {
            name: c.name.clone(),
            poly: cell_poly(c).map_err(geo)?,
            rank,
            losing: rank.is_none(),
        });
    }
    let shapes =
        |ps: &[(String, Polygon)], what: &str| -> Result<Vec<(Polytope, String)>, DiffError> {
            ps.iter()
                .map(|(mode, g)| {
                    let tip = format!(
                        "{what} in mode {mode}: {} % of X",
                        fmt(g.area() / p.vol_x * 100.0)
                    );
                    Ok((polygon_poly(g, dim).map_err(geo)?, tip))
                })
                .collect()
        };
    let old_cells = a
        .cells
        .as_deref()
        .unwrap_or_default()
        .iter()
        .map(|c| {
            Ok((
                cell_poly(c).map_err(geo)?,
                format!("{} (old cover)", c.name),
            ))
        })
        .collect::<Result<Vec<_>, DiffError>>()?;
    let cov = |c: &ControllerDoc| c.coverage.0 * 100.0;
    let pic = Picture {
        title: format!(
            "spec {}: coverage {:.2} % → {:.2} %, winning area +{} % −{} %",
            b.spec,
            cov(a),
            cov(b),
            fmt(p.gained_area() / p.vol_x * 100.0),
            fmt(p.lost_area() / p.vol_x * 100.0)
        ),
        semantics: Some(b.semantics.parse().unwrap_or(Semantics::Game)),
        cells: pic_cells,
        layers: vec![
            Layer {
                label: "old cover (outlines)".into(),
                fill: "none".into(),
                stroke: "#222222".into(),
                opacity: 1.0,
                dashed: true,
                shapes: old_cells,
            },
            Layer {
                label: "winning area gained".into(),
                fill: GAINED.into(),
                stroke: GAINED.into(),
                opacity: OVERLAY_OPACITY,
                dashed: false,
                shapes: shapes(&p.gained, "gained")?,
            },
            Layer {
                label: "winning area lost".into(),
                fill: LOST.into(),
                stroke: LOST.into(),
                opacity: OVERLAY_OPACITY,
                dashed: false,
                shapes: shapes(&p.lost, "lost")?,
            },
        ],
        forever: None,
    };
    svg::scene_svg(&scene, &pic, &[]).map_err(geo)
}

/// Percent with two decimals, as the text report writes them.
fn fmt(x: f64) -> String {
    format!("{:.2}", x)
}

/// A polytope of a document.
fn poly_of(p: &PolytopeDoc) -> crate::polytope::Result<Polytope> {
    let (a, b) = p.rows();
    rows_poly(&a, &b)
}

fn rows_poly(a: &[Vec<f64>], b: &[f64]) -> crate::polytope::Result<Polytope> {
    let n = a.first().map_or(0, Vec::len);
    let m = nalgebra::DMatrix::from_fn(a.len(), n, |i, j| a[i][j]);
    Polytope::new(m, nalgebra::DVector::from_column_slice(b))
}

fn cell_poly(c: &CellDoc) -> crate::polytope::Result<Polytope> {
    let a: Vec<Vec<f64>> =
        c.a.iter()
            .map(|r| r.iter().map(|x| x.0).collect())
            .collect();
    let b: Vec<f64> = c.b.iter().map(|x| x.0).collect();
    rows_poly(&a, &b)
}

/// A piece of the planar kernel as a polytope of the system: in 1-D the interval under its
/// strip (`winning` lifts 1-D cells to `[lo, hi] × [0, 1]`).
fn polygon_poly(g: &Polygon, dim: usize) -> crate::polytope::Result<Polytope> {
    let (lo, hi) = g.bbox();
    if dim == 1 {
        return rows_poly(&[vec![1.0], vec![-1.0]], &[hi[0], -lo[0]]);
    }
    let rows = g.rows();
    let a: Vec<Vec<f64>> = rows.iter().map(|h| h.a.to_vec()).collect();
    let b: Vec<f64> = rows.iter().map(|h| h.b).collect();
    rows_poly(&a, &b)
}

/// The scene of the embedded model: X, the mode domains, the regions.
fn scene(m: &SystemDoc) -> crate::polytope::Result<Scene> {
    Ok(Scene {
        name: m.name.clone(),
        state_vars: m.state_variables.clone(),
        x: poly_of(&m.x)?,
        modes: m
            .modes
            .iter()
            .map(|md| Ok((md.name.clone(), poly_of(&md.domain)?)))
            .collect::<crate::polytope::Result<_>>()?,
        regions: m
            .regions
            .iter()
            .map(|r| {
                Ok((
                    r.name.clone(),
                    r.pieces
                        .iter()
                        .map(poly_of)
                        .collect::<crate::polytope::Result<_>>()?,
                ))
            })
            .collect::<crate::polytope::Result<_>>()?,
        note: None,
    })
}
