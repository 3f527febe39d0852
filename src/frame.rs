//! `brash frame`: one instant of a recording drawn as the Foxglove layout's 3D panel shows it —
//! the hull, the ice pieces, the bow panels' load arrows and the hot spots coloured by stress —
//! in plan (x–y) and profile (x–z), as an SVG made by the project (plotters), for where
//! Foxglove is not at hand (a report, a README, a terminal session).
//!
//! It draws the recording's own 3D views (`/view/*`, `/tf`): what is drawn is what Foxglove
//! shows, at the latest view message at or before the instant.

use std::path::Path;
use std::process::ExitCode;

use brash_recording::Recording;
use plotters::prelude::*;
use serde_json::Value;

use crate::error::CliError;

/// A point of a view, m.
type P3 = [f64; 3];

fn v3(v: &Value) -> P3 {
    [
        v["x"].as_f64().unwrap_or(0.0),
        v["y"].as_f64().unwrap_or(0.0),
        v["z"].as_f64().unwrap_or(0.0),
    ]
}

/// Rotates `p` by the quaternion `q` (a Foxglove `Quaternion` object).
fn rotate(q: &Value, p: P3) -> P3 {
    let (w, x, y, z) = (
        q["w"].as_f64().unwrap_or(1.0),
        q["x"].as_f64().unwrap_or(0.0),
        q["y"].as_f64().unwrap_or(0.0),
        q["z"].as_f64().unwrap_or(0.0),
    );
    // p' = p + 2w (u × p) + 2 u × (u × p), u = (x, y, z).
    let u = [x, y, z];
    let c = |a: P3, b: P3| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let t = c(u, p);
    let t2 = c(u, t);
    [
        p[0] + 2.0 * w * t[0] + 2.0 * t2[0],
        p[1] + 2.0 * w * t[1] + 2.0 * t2[1],
        p[2] + 2.0 * w * t[2] + 2.0 * t2[2],
    ]
}

fn add(a: P3, b: P3) -> P3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// The eight corners of a box of `size` centred on `centre`, rotated by `q` (null: not
/// rotated); corner k's x, y and z half-sizes are signed by bits 0, 1 and 2 of k.
fn box_corners(centre: P3, q: &Value, size: P3) -> [P3; 8] {
    std::array::from_fn(|k| {
        let half = |bit: usize, a: f64| if k & bit == 0 { -0.5 * a } else { 0.5 * a };
        add(
            centre,
            rotate(q, [half(1, size[0]), half(2, size[1]), half(4, size[2])]),
        )
    })
}

/// A triangle list's triangles (a Foxglove `TriangleListPrimitive`), in the world.
fn triangles(t: &Value, to_world: impl Fn(P3) -> P3) -> Vec<[P3; 3]> {
    let p: Vec<P3> = t["points"]
        .as_array()
        .into_iter()
        .flatten()
        .map(v3)
        .collect();
    p.chunks_exact(3)
        .map(|c| [to_world(c[0]), to_world(c[1]), to_world(c[2])])
        .collect()
}

/// The latest message of `topic` at or before `t_ns`, as JSON.
fn latest(rec: &Recording, topic: &str, t_ns: u64) -> Option<Value> {
    let id = rec.channels().iter().find(|c| c.topic == topic)?.id;
    rec.messages()
        .filter(|m| m.channel_id == id && m.log_time_ns <= t_ns)
        .last()
        .and_then(|m| serde_json::from_slice(&m.data).ok())
}

/// What is drawn, in world coordinates.
#[derive(Default)]
struct Scene {
    hull: Vec<[P3; 3]>,
    loaded: Vec<([P3; 3], RGBColor)>,
    ice: Vec<[P3; 8]>,
    arrows: Vec<(P3, P3)>,
    hot_spots: Vec<(P3, RGBColor, String)>,
}

fn colour(c: &Value) -> RGBColor {
    let k = |key: &str| (c[key].as_f64().unwrap_or(0.0).clamp(0.0, 1.0) * 255.0) as u8;
    RGBColor(k("r"), k("g"), k("b"))
}

fn scene_at(rec: &Recording, t_ns: u64) -> Result<Scene, CliError> {
    let path = rec.path().display();
    let tf = latest(rec, "/tf", t_ns).ok_or_else(|| {
        CliError::Input(format!(
            "{path}: no hull pose (/tf) at or before the instant"
        ))
    })?;
    let offset = v3(&tf["translation"]);
    let rotation = tf["rotation"].clone();
    let to_world = |p: P3| add(rotate(&rotation, p), offset);
    let mut s = Scene::default();
    let entities = |v: &Option<Value>| -> Vec<Value> {
        v.as_ref()
            .and_then(|v| v["entities"].as_array().cloned())
            .unwrap_or_default()
    };
    for e in entities(&latest(rec, "/view/hull_mesh", t_ns)) {
        for t in e["triangles"].as_array().into_iter().flatten() {
            s.hull.extend(triangles(t, to_world));
        }
    }
    for e in entities(&latest(rec, "/view/ice", t_ns)) {
        for c in e["cubes"].as_array().into_iter().flatten() {
            s.ice.push(box_corners(
                v3(&c["pose"]["position"]),
                &c["pose"]["orientation"],
                v3(&c["size"]),
            ));
        }
        for sp in e["spheres"].as_array().into_iter().flatten() {
            // A sphere by its bounding cube.
            let d = sp["size"]["x"].as_f64().unwrap_or(0.0);
            s.ice.push(box_corners(
                v3(&sp["pose"]["position"]),
                &Value::Null,
                [d, d, d],
            ));
        }
    }
    for e in entities(&latest(rec, "/view/ice_load_panels", t_ns)) {
        for a in e["arrows"].as_array().into_iter().flatten() {
            let tail = v3(&a["pose"]["position"]);
            let length = a["shaft_length"].as_f64().unwrap_or(0.0)
                + a["head_length"].as_f64().unwrap_or(0.0);
            let dir = rotate(&a["pose"]["orientation"], [length, 0.0, 0.0]);
            s.arrows.push((to_world(tail), to_world(add(tail, dir))));
        }
        for t in e["triangles"].as_array().into_iter().flatten() {
            let c = colour(&t["color"]);
            s.loaded
                .extend(triangles(t, to_world).into_iter().map(|q| (q, c)));
        }
    }
    for e in entities(&latest(rec, "/view/hot_spot_stress", t_ns)) {
        let texts: Vec<String> = e["texts"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|t| t["text"].as_str().unwrap_or("").to_string())
            .collect();
        for (k, sp) in e["spheres"].as_array().into_iter().flatten().enumerate() {
            s.hot_spots.push((
                to_world(v3(&sp["pose"]["position"])),
                colour(&sp["color"]),
                texts.get(k).cloned().unwrap_or_default(),
            ));
        }
    }
    if s.hull.is_empty() {
        return Err(CliError::Input(format!(
            "{path}: no hull view (/view/hull_mesh): record hull_mesh as \"exact+view\" or \"view\""
        )));
    }
    Ok(s)
}

/// Draws one projection (axes `a`, `b` of the world) of `s` into `area`.
fn draw_projection<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    s: &Scene,
    (a, b): (usize, usize),
    title: &str,
    window: ([f64; 2], [f64; 2]),
) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let names = ["x (m)", "y (m)", "z (m)"];
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(window.0[0]..window.0[1], window.1[0]..window.1[1])
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc(names[a])
        .y_desc(names[b])
        .disable_mesh()
        .draw()
        .map_err(|x| e(&x))?;
    let p = |q: P3| (q[a], q[b]);
    let ice_fill = RGBColor(200, 225, 245).filled();
    for corners in &s.ice {
        // The footprint of a box in this projection: its projected corners' bounding polygon
        // (the four corners of the face most nearly in the plane).
        let face = [0usize, 1, 3, 2].map(|k| p(corners[k]));
        let side = [0usize, 1, 5, 4].map(|k| p(corners[k]));
        let area_of = |f: &[(f64, f64); 4]| {
            (0..4)
                .map(|i| f[i].0 * f[(i + 1) % 4].1 - f[(i + 1) % 4].0 * f[i].1)
                .sum::<f64>()
                .abs()
        };
        let f = if area_of(&face) >= area_of(&side) {
            face
        } else {
            side
        };
        chart
            .draw_series(std::iter::once(Polygon::new(f.to_vec(), ice_fill)))
            .map_err(|x| e(&x))?;
    }
    let hull_fill = RGBColor(140, 30, 25).mix(0.35).filled();
    chart
        .draw_series(
            s.hull
                .iter()
                .map(|t| Polygon::new(t.map(p).to_vec(), hull_fill)),
        )
        .map_err(|x| e(&x))?;
    chart
        .draw_series(
            s.loaded
                .iter()
                .map(|(t, c)| Polygon::new(t.map(p).to_vec(), c.filled())),
        )
        .map_err(|x| e(&x))?;
    let blue = RGBColor(25, 90, 230);
    chart
        .draw_series(
            s.arrows
                .iter()
                .map(|&(t, h)| PathElement::new(vec![p(t), p(h)], blue.stroke_width(2))),
        )
        .map_err(|x| e(&x))?;
    chart
        .draw_series(
            s.arrows
                .iter()
                .map(|&(_, h)| Circle::new(p(h), 3, blue.filled())),
        )
        .map_err(|x| e(&x))?;
    for (at, c, label) in &s.hot_spots {
        chart
            .draw_series(std::iter::once(Circle::new(p(*at), 6, c.filled())))
            .map_err(|x| e(&x))?;
        chart
            .draw_series(std::iter::once(Circle::new(
                p(*at),
                6,
                BLACK.stroke_width(1),
            )))
            .map_err(|x| e(&x))?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (p(*at).0, p(*at).1),
                ("sans-serif", 13).into_font().color(&BLACK),
            )))
            .map_err(|x| e(&x))?;
    }
    Ok(())
}

/// `brash frame RECORDING --at T --out FRAME.svg`.
pub fn frame(recording: &Path, at_s: Option<f64>, out: &Path) -> Result<ExitCode, CliError> {
    let rec = Recording::open(recording)?;
    let (first, last) = rec.messages().fold((u64::MAX, 0u64), |(a, b), m| {
        (a.min(m.log_time_ns), b.max(m.log_time_ns))
    });
    let (first, last) = (first.min(last) as f64 * 1e-9, last as f64 * 1e-9);
    let t = at_s.unwrap_or(last);
    if !(t.is_finite() && t >= 0.0) {
        return Err(CliError::Input(format!(
            "--at {t}: a simulated time >= 0 s"
        )));
    }
    if t < first {
        return Err(CliError::Input(format!(
            "--at {t}: the recording starts at {first} s"
        )));
    }
    let s = scene_at(&rec, brash_recording::sim_time_ns(t))?;
    // The window: the hull and what is around it, the same scale on both axes.
    let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
    for q in s.hull.iter().flatten() {
        for k in 0..3 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    let length = hi[0] - lo[0];
    let pad = 0.3 * length;
    let x = [lo[0] - 0.1 * length, hi[0] + pad];
    let y = [lo[1] - 0.4 * length, hi[1] + 0.4 * length];
    let z = [lo[2] - 0.15 * length, hi[2] + 0.15 * length];
    let e = |e: &dyn std::fmt::Display| CliError::Failed(format!("{}: {e}", out.display()));
    let (w, h_plan, h_profile) = (1000u32, 560u32, 340u32);
    let root = SVGBackend::new(out, (w, h_plan + h_profile)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let (plan, profile) = root.split_vertically(h_plan);
    let title = format!(
        "{} at t = {t:.3} s: hull, ice, bow panel loads (arrows), hot spots (blue −235 … red +235 MPa)",
        rec.metadata()
            .get(brash_recording::RUN_METADATA)
            .and_then(|m| m.get("scene"))
            .cloned()
            .unwrap_or_default()
    );
    draw_projection(&plan, &s, (0, 1), &format!("Plan — {title}"), (x, y)).map_err(|x| e(&x))?;
    draw_projection(&profile, &s, (0, 2), "Profile", (x, z)).map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    eprintln!(
        "brash: {} at {t:.3} s: {} ice pieces, {} load arrows, {} hot spots drawn into {}",
        recording.display(),
        s.ice.len(),
        s.arrows.len(),
        s.hot_spots.len(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}
