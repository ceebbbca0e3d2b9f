//! A small hand-written SVG chart: panels of labelled points on a linear x axis
//! and a logarithmic y axis, with each panel's Pareto front (lower is better on
//! both axes) drawn as a staircase. Zero values sit on a "0" line below the
//! lowest decade.

use std::fmt::Write;

/// A point: one variant.
pub struct Point {
    /// The variant's name.
    pub label: String,
    /// The kernel's own routine (drawn as a square).
    pub kernel: bool,
    /// ns per call.
    pub x: f64,
    /// The error (≥ 0; NaN: not drawn).
    pub y: f64,
}

/// One panel.
pub struct Panel {
    /// Title (the routine).
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The points.
    pub points: Vec<Point>,
}

const W: f64 = 430.0;
const H: f64 = 300.0;
const LEFT: f64 = 64.0;
const RIGHT: f64 = 16.0;
const TOP: f64 = 34.0;
const BOTTOM: f64 = 46.0;
const COLORS: [&str; 6] = ["#d62728", "#ff7f0e", "#9467bd", "#1f77b4", "#2ca02c", "#8c564b"];

/// The indices of the points on the Pareto front (no other point is at least as
/// good on both axes and better on one), sorted by x.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let ok = |p: &(f64, f64)| p.0.is_finite() && !p.1.is_nan();
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&i| ok(&points[i]))
        .filter(|&i| {
            let (xi, yi) = points[i];
            !points.iter().any(|p| ok(p) && p.0 <= xi && p.1 <= yi && (p.0 < xi || p.1 < yi))
        })
        .collect();
    front.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    front
}

/// A "nice" tick step (1, 2 or 5 × 10^k) for about five ticks up to `max`.
fn nice_step(max: f64) -> f64 {
    let raw = (max / 5.0).max(1e-12);
    let pow = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * pow).find(|&s| s >= raw).unwrap_or(10.0 * pow)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

fn panel_svg(out: &mut String, p: &Panel, ox: f64, oy: f64) {
    let (pw, ph) = (W - LEFT - RIGHT, H - TOP - BOTTOM);
    let (x0, y0) = (ox + LEFT, oy + TOP);
    let drawn: Vec<&Point> = p.points.iter().filter(|q| q.x.is_finite() && !q.y.is_nan()).collect();
    let x_max = drawn.iter().map(|q| q.x).fold(0.0, f64::max).max(1e-9) * 1.15;
    let step = nice_step(x_max);
    let positive: Vec<f64> = drawn.iter().map(|q| q.y).filter(|&y| y > 0.0 && y.is_finite()).collect();
    let has_zero = drawn.iter().any(|q| q.y == 0.0);
    let lo = positive.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = positive.iter().cloned().fold(0.0, f64::max);
    let (mut d_lo, mut d_hi) =
        if positive.is_empty() { (-1, 1) } else { (lo.log10().floor() as i32, hi.log10().ceil() as i32) };
    if d_hi <= d_lo {
        d_hi = d_lo + 1;
    }
    // One more decade below for the zero line.
    if has_zero {
        d_lo -= 1;
    }
    let span = (d_hi - d_lo) as f64;
    let px = |x: f64| x0 + pw * x / x_max;
    let py = |y: f64| {
        let l = if y > 0.0 { y.log10().max(d_lo as f64 + if has_zero { 1.0 } else { 0.0 }) } else { d_lo as f64 };
        y0 + ph * (1.0 - (l - d_lo as f64) / span)
    };
    let _ = writeln!(out, r##"<rect x="{x0}" y="{y0}" width="{pw}" height="{ph}" fill="none" stroke="#999"/>"##);
    let _ = writeln!(
        out,
        r#"<text x="{}" y="{}" font-size="14" font-weight="bold" text-anchor="middle">{}</text>"#,
        x0 + pw / 2.0,
        oy + 20.0,
        escape(&p.title)
    );
    // y ticks: decades.
    for d in d_lo..=d_hi {
        let y = y0 + ph * (1.0 - (d - d_lo) as f64 / span);
        let label = if has_zero && d == d_lo { "0".to_string() } else { format!("1e{d}") };
        let _ = writeln!(out, r##"<line x1="{x0}" y1="{y}" x2="{}" y2="{y}" stroke="#eee"/>"##, x0 + pw);
        let _ =
            writeln!(out, r#"<text x="{}" y="{}" font-size="10" text-anchor="end">{label}</text>"#, x0 - 4.0, y + 3.0);
    }
    // x ticks.
    let mut x = 0.0;
    while x <= x_max + 1e-9 {
        let xp = px(x);
        let _ = writeln!(out, r##"<line x1="{xp}" y1="{y0}" x2="{xp}" y2="{}" stroke="#eee"/>"##, y0 + ph);
        let _ = writeln!(
            out,
            r#"<text x="{xp}" y="{}" font-size="10" text-anchor="middle">{}</text>"#,
            y0 + ph + 13.0,
            super::report::num(x)
        );
        x += step;
    }
    let _ = writeln!(
        out,
        r#"<text x="{}" y="{}" font-size="11" text-anchor="middle">{}</text>"#,
        x0 + pw / 2.0,
        y0 + ph + 30.0,
        escape(&p.x_label)
    );
    let _ = writeln!(
        out,
        r#"<text x="{}" y="{}" font-size="11" text-anchor="middle" transform="rotate(-90 {} {})">{}</text>"#,
        ox + 14.0,
        y0 + ph / 2.0,
        ox + 14.0,
        y0 + ph / 2.0,
        escape(&p.y_label)
    );
    // Pareto front as a staircase (the region it dominates is below-right).
    let coords: Vec<(f64, f64)> = p.points.iter().map(|q| (q.x, q.y)).collect();
    let front = pareto_front(&coords);
    if !front.is_empty() {
        let mut pts = String::new();
        for (k, &i) in front.iter().enumerate() {
            let (x, y) = (px(p.points[i].x), py(p.points[i].y));
            if k > 0 {
                let prev_y = py(p.points[front[k - 1]].y);
                let _ = write!(pts, "{x:.1},{prev_y:.1} ");
            }
            let _ = write!(pts, "{x:.1},{y:.1} ");
        }
        let last = &p.points[*front.last().unwrap()];
        let _ = write!(pts, "{:.1},{:.1}", x0 + pw, py(last.y));
        let _ = writeln!(
            out,
            r##"<polyline class="pareto" points="{pts}" fill="none" stroke="#555" stroke-dasharray="4 3"/>"##
        );
    }
    // Labels: to the upper right of each point, moved down a line while they
    // would overlap one already placed.
    let mut placed: Vec<(f64, f64, f64)> = Vec::new(); // x, y, width
    for (i, q) in p.points.iter().enumerate() {
        if !q.x.is_finite() || q.y.is_nan() {
            continue;
        }
        let (x, y) = (px(q.x), py(q.y));
        let width = 6.0 * (q.label.chars().count() + 2) as f64;
        let mut ly = y - 6.0;
        for _ in 0..6 {
            let clash = placed
                .iter()
                .any(|&(px_, py_, w)| (ly - py_).abs() < 11.0 && x + 7.0 < px_ + w && px_ < x + 7.0 + width);
            if !clash {
                break;
            }
            ly += 12.0;
        }
        placed.push((x + 7.0, ly, width));
        let color = COLORS[i % COLORS.len()];
        if q.kernel {
            let _ = writeln!(
                out,
                r#"<rect class="variant" x="{:.1}" y="{:.1}" width="9" height="9" fill="{color}"/>"#,
                x - 4.5,
                y - 4.5
            );
        } else {
            let _ = writeln!(out, r#"<circle class="variant" cx="{x:.1}" cy="{y:.1}" r="4.5" fill="{color}"/>"#);
        }
        let on_front = if front.contains(&i) { " ★" } else { "" };
        let _ = writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" font-size="10" fill="{color}">{}{on_front}</text>"#,
            x + 7.0,
            ly,
            escape(&q.label)
        );
    }
}

/// The whole chart: `panels` in rows of `cols`, under `title`.
pub fn chart(title: &str, panels: &[Panel], cols: usize) -> String {
    let rows = panels.len().div_ceil(cols);
    let (width, height) = (W * cols as f64, H * rows as f64 + 60.0);
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif">"#
    );
    let _ = writeln!(out, r#"<rect width="{width}" height="{height}" fill="white"/>"#);
    let _ = writeln!(out, r#"<text x="12" y="22" font-size="13" font-weight="bold">{}</text>"#, escape(title));
    let _ = writeln!(
        out,
        r#"<text x="12" y="40" font-size="11">Each point a variant (■ the kernel's). Dashed: the Pareto front (★: on it) — nothing is both faster and more accurate.</text>"#
    );
    for (k, p) in panels.iter().enumerate() {
        panel_svg(&mut out, p, W * (k % cols) as f64, 50.0 + H * (k / cols) as f64);
    }
    out += "</svg>\n";
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_front_keeps_the_undominated() {
        // (1, 10) fast and wrong, (3, 1) slow and right, (2, 20) dominated by (1, 10),
        // (3, 5) dominated by (3, 1), NaN ignored.
        let pts = [(1.0, 10.0), (3.0, 1.0), (2.0, 20.0), (3.0, 5.0), (0.5, f64::NAN)];
        assert_eq!(pareto_front(&pts), vec![0, 1]);
        assert_eq!(pareto_front(&[(1.0, 0.0), (2.0, 0.0)]), vec![0]);
    }

    #[test]
    fn chart_has_one_marker_per_drawn_point_and_a_front() {
        let p = Panel {
            title: "sphere".into(),
            x_label: "ns".into(),
            y_label: "err".into(),
            points: vec![
                Point { label: "a<b".into(), kernel: false, x: 3.0, y: 100.0 },
                Point { label: "k".into(), kernel: true, x: 4.0, y: 0.0 },
                Point { label: "none".into(), kernel: false, x: 4.0, y: f64::NAN },
            ],
        };
        let s = chart("t", &[p], 1);
        assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
        assert_eq!(s.matches(r#"class="variant""#).count(), 2);
        assert_eq!(s.matches(r#"class="pareto""#).count(), 1);
        assert!(s.contains("a&lt;b") && s.contains(">0<"));
    }
}
