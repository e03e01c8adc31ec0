//! A small 2-D plot builder that writes SVG by hand.
//!
//! A [`Plot`] is one panel in data coordinates: polylines, point markers,
//! labels, vertical guide lines, axes with ticks, a title and a legend. A
//! [`Figure`] stacks panels vertically into one SVG document. Nothing here
//! knows about curves, so surfaces and meshes can reuse it.
//!
//! Text may use `_{…}` and `^{…}` for sub- and superscripts
//! (`"N_{i,2}(u)"`), rendered with `<tspan>` offsets that every SVG viewer
//! supports.
//!
//! ```text
//! let mut p = Plot::new("A line").equal_aspect(true);
//! p.polyline(&[[0.0, 0.0], [1.0, 1.0]], Stroke::solid(INK, 2.0));
//! p.legend("y = x", LegendKey::Line(Stroke::solid(INK, 2.0)));
//! let mut f = Figure::new(640.0);
//! f.panel(p, 400.0);
//! let svg = f.to_svg();
//! ```

use std::fmt::Write as _;

/// Near-black for curves, axes and text.
pub const INK: &str = "#202124";
/// Mid grey for secondary lines (control polygons, guides).
pub const GREY: &str = "#8a8f98";
/// Light grey for grid lines and frames.
pub const LIGHT: &str = "#e3e5e8";
/// A ten-colour qualitative palette (Tableau 10), for indexed things such as
/// control points and their basis functions.
pub const PALETTE: [&str; 10] = [
    "#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#ff9da7",
    "#9c755f", "#bab0ac",
];
/// Colours for a few curves compared in one plot (distinct from [`INK`]).
pub const SERIES: [&str; 4] = ["#d1495b", "#2e86ab", "#3b9c4a", "#edae49"];

const FONT: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";

/// The colour of item `i` of an indexed set.
#[must_use]
pub fn palette(i: usize) -> &'static str {
    PALETTE[i % PALETTE.len()]
}

/// How a line is drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Stroke {
    /// CSS colour.
    pub color: String,
    /// Width in pixels.
    pub width: f64,
    /// SVG `stroke-dasharray`, e.g. `"6 4"`; `None` for solid.
    pub dash: Option<String>,
    /// Opacity in `[0, 1]`.
    pub opacity: f64,
}

impl Stroke {
    /// A solid line.
    #[must_use]
    pub fn solid(color: &str, width: f64) -> Self {
        Self { color: color.to_owned(), width, dash: None, opacity: 1.0 }
    }

    /// A dashed line with the SVG dash pattern `dash`.
    #[must_use]
    pub fn dashed(color: &str, width: f64, dash: &str) -> Self {
        Self { color: color.to_owned(), width, dash: Some(dash.to_owned()), opacity: 1.0 }
    }

    /// The same stroke with another opacity.
    #[must_use]
    pub fn with_opacity(mut self, opacity: f64) -> Self {
        self.opacity = opacity;
        self
    }

    fn attrs(&self) -> String {
        let mut s = format!(
            r#"stroke="{}" stroke-width="{}" fill="none" stroke-linejoin="round" stroke-linecap="round""#,
            self.color,
            num(self.width)
        );
        if let Some(d) = &self.dash {
            let _ = write!(s, r#" stroke-dasharray="{d}""#);
        }
        if self.opacity < 1.0 {
            let _ = write!(s, r#" stroke-opacity="{}""#, num(self.opacity));
        }
        s
    }
}

/// The shape of a point marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A disc.
    Circle,
    /// An axis-aligned square.
    Square,
    /// A square turned by 45°.
    Diamond,
}

/// How a point is drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Shape.
    pub shape: Shape,
    /// Radius (half the width) in pixels.
    pub size: f64,
    /// Fill colour.
    pub fill: String,
    /// Outline colour.
    pub stroke: String,
    /// Outline width in pixels.
    pub stroke_width: f64,
}

impl Marker {
    /// A marker filled with `fill` and outlined in white.
    #[must_use]
    pub fn new(shape: Shape, size: f64, fill: &str) -> Self {
        Self { shape, size, fill: fill.to_owned(), stroke: "#ffffff".to_owned(), stroke_width: 1.2 }
    }

    /// An unfilled marker outlined in `color` (what lies below shows through).
    #[must_use]
    pub fn hollow(shape: Shape, size: f64, color: &str) -> Self {
        Self { shape, size, fill: "none".to_owned(), stroke: color.to_owned(), stroke_width: 1.5 }
    }

    fn svg(&self, x: f64, y: f64) -> String {
        let style = format!(
            r#"fill="{}" stroke="{}" stroke-width="{}""#,
            self.fill,
            self.stroke,
            num(self.stroke_width)
        );
        let r = self.size;
        match self.shape {
            Shape::Circle => {
                format!(r#"<circle cx="{}" cy="{}" r="{}" {style}/>"#, num(x), num(y), num(r))
            }
            Shape::Square => format!(
                r#"<rect x="{}" y="{}" width="{}" height="{}" {style}/>"#,
                num(x - r),
                num(y - r),
                num(2.0 * r),
                num(2.0 * r)
            ),
            Shape::Diamond => {
                let r = r * 1.3;
                format!(
                    r#"<path d="M{} {}L{} {}L{} {}L{} {}Z" {style}/>"#,
                    num(x),
                    num(y - r),
                    num(x + r),
                    num(y),
                    num(x),
                    num(y + r),
                    num(x - r),
                    num(y)
                )
            }
        }
    }
}

/// Where a label sits relative to its anchor point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// Text starts at the point.
    Start,
    /// Text is centred on the point.
    Middle,
    /// Text ends at the point.
    End,
}

impl Anchor {
    fn svg(self) -> &'static str {
        match self {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        }
    }
}

/// How a label is drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct TextStyle {
    /// Colour.
    pub color: String,
    /// Font size in pixels.
    pub size: f64,
    /// Horizontal alignment.
    pub anchor: Anchor,
    /// Offset from the anchor point in pixels (`+y` is down).
    pub offset: [f64; 2],
    /// Whether a white halo is drawn behind the text for legibility.
    pub halo: bool,
}

impl TextStyle {
    /// A label of the given colour and size, starting at its point.
    #[must_use]
    pub fn new(color: &str, size: f64) -> Self {
        Self {
            color: color.to_owned(),
            size,
            anchor: Anchor::Start,
            offset: [0.0, 0.0],
            halo: true,
        }
    }

    /// The same style with another anchor.
    #[must_use]
    pub fn anchor(mut self, anchor: Anchor) -> Self {
        self.anchor = anchor;
        self
    }

    /// The same style moved by `dx`, `dy` pixels.
    #[must_use]
    pub fn offset(mut self, dx: f64, dy: f64) -> Self {
        self.offset = [dx, dy];
        self
    }
}

/// What a legend entry shows next to its text.
#[derive(Debug, Clone, PartialEq)]
pub enum LegendKey {
    /// A line sample.
    Line(Stroke),
    /// A marker sample.
    Marker(Marker),
    /// A line with a marker on it.
    LineMarker(Stroke, Marker),
    /// No sample: a line of explanation.
    Text,
}

#[derive(Debug, Clone)]
enum Item {
    Polyline { points: Vec<[f64; 2]>, stroke: Stroke },
    Points { points: Vec<[f64; 2]>, marker: Marker },
    Label { at: [f64; 2], text: String, style: TextStyle },
    VLine { x: f64, stroke: Stroke },
}

/// Pixel rectangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left edge.
    pub x: f64,
    /// Top edge.
    pub y: f64,
    /// Width.
    pub w: f64,
    /// Height.
    pub h: f64,
}

/// One plot panel in data coordinates.
#[derive(Debug, Clone)]
pub struct Plot {
    title: String,
    x_label: String,
    y_label: String,
    equal_aspect: bool,
    x_range: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
    x_ticks: Option<Vec<(f64, String)>>,
    axes: bool,
    items: Vec<Item>,
    legend: Vec<(String, LegendKey)>,
}

/// Margins around a panel's plotting area, in pixels.
const MARGIN_LEFT: f64 = 58.0;
const MARGIN_RIGHT: f64 = 18.0;
const MARGIN_TOP: f64 = 34.0;
const MARGIN_BOTTOM: f64 = 44.0;
const LEGEND_WIDTH: f64 = 168.0;
const LEGEND_ROW: f64 = 19.0;

impl Plot {
    /// An empty panel with a title; ranges follow the data unless set.
    #[must_use]
    pub fn new(title: &str) -> Self {
        Self {
            title: title.to_owned(),
            x_label: String::new(),
            y_label: String::new(),
            equal_aspect: false,
            x_range: None,
            y_range: None,
            x_ticks: None,
            axes: true,
            items: Vec::new(),
            legend: Vec::new(),
        }
    }

    /// Label of the horizontal axis.
    #[must_use]
    pub fn x_label(mut self, label: &str) -> Self {
        self.x_label = label.to_owned();
        self
    }

    /// Label of the vertical axis.
    #[must_use]
    pub fn y_label(mut self, label: &str) -> Self {
        self.y_label = label.to_owned();
        self
    }

    /// One data unit is as long on both axes (the range grows to fill the panel).
    #[must_use]
    pub fn equal_aspect(mut self, on: bool) -> Self {
        self.equal_aspect = on;
        self
    }

    /// A fixed horizontal range instead of the data's.
    #[must_use]
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// A fixed vertical range instead of the data's.
    #[must_use]
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Horizontal ticks at these values with these labels instead of evenly spaced ones.
    #[must_use]
    pub fn x_ticks(mut self, ticks: Vec<(f64, String)>) -> Self {
        self.x_ticks = Some(ticks);
        self
    }

    /// Whether to draw the grid, ticks and numbers (off for projections of 3-D data).
    #[must_use]
    pub fn axes(mut self, on: bool) -> Self {
        self.axes = on;
        self
    }

    /// A connected line through `points`.
    pub fn polyline(&mut self, points: &[[f64; 2]], stroke: Stroke) -> &mut Self {
        self.items.push(Item::Polyline { points: points.to_vec(), stroke });
        self
    }

    /// A marker at each of `points`.
    pub fn points(&mut self, points: &[[f64; 2]], marker: Marker) -> &mut Self {
        self.items.push(Item::Points { points: points.to_vec(), marker });
        self
    }

    /// A text label at `at` (data coordinates).
    pub fn label(&mut self, at: [f64; 2], text: &str, style: TextStyle) -> &mut Self {
        self.items.push(Item::Label { at, text: text.to_owned(), style });
        self
    }

    /// A vertical line across the whole panel at `x`.
    pub fn vline(&mut self, x: f64, stroke: Stroke) -> &mut Self {
        self.items.push(Item::VLine { x, stroke });
        self
    }

    /// A legend entry (shown in a column right of the plot).
    pub fn legend(&mut self, text: &str, key: LegendKey) -> &mut Self {
        self.legend.push((text.to_owned(), key));
        self
    }

    /// The data bounds of every item (`None` for an empty plot).
    fn data_bounds(&self) -> Option<([f64; 2], [f64; 2])> {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut any = false;
        let mut add = |p: [f64; 2]| {
            if p[0].is_finite() && p[1].is_finite() {
                any = true;
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        };
        for item in &self.items {
            match item {
                Item::Polyline { points, .. } | Item::Points { points, .. } => {
                    points.iter().copied().for_each(&mut add);
                }
                Item::Label { .. } | Item::VLine { .. } => {}
            }
        }
        any.then_some((lo, hi))
    }

    /// Final data ranges for a plotting area of `w × h` pixels.
    fn ranges(&self, w: f64, h: f64) -> ((f64, f64), (f64, f64)) {
        let (lo, hi) = self.data_bounds().unwrap_or(([0.0, 0.0], [1.0, 1.0]));
        let pad = |a: f64, b: f64| {
            let d = (b - a).abs().max(1e-9 * a.abs().max(b.abs())).max(1e-12);
            (a - 0.06 * d, b + 0.06 * d)
        };
        let mut xr = self.x_range.unwrap_or_else(|| pad(lo[0], hi[0]));
        let mut yr = self.y_range.unwrap_or_else(|| pad(lo[1], hi[1]));
        if self.equal_aspect {
            let sx = w / (xr.1 - xr.0);
            let sy = h / (yr.1 - yr.0);
            if sx > sy {
                let extra = (w / sy - (xr.1 - xr.0)) / 2.0;
                xr = (xr.0 - extra, xr.1 + extra);
            } else {
                let extra = (h / sx - (yr.1 - yr.0)) / 2.0;
                yr = (yr.0 - extra, yr.1 + extra);
            }
        }
        (xr, yr)
    }

    /// The panel as an SVG group filling `frame`; `id` must be unique in the document.
    #[must_use]
    pub fn render(&self, frame: Rect, id: &str) -> String {
        let legend_w = if self.legend.is_empty() { 0.0 } else { LEGEND_WIDTH };
        let area = Rect {
            x: frame.x + MARGIN_LEFT,
            y: frame.y + MARGIN_TOP,
            w: (frame.w - MARGIN_LEFT - MARGIN_RIGHT - legend_w).max(10.0),
            h: (frame.h - MARGIN_TOP - MARGIN_BOTTOM).max(10.0),
        };
        let ((x0, x1), (y0, y1)) = self.ranges(area.w, area.h);
        let tx = |x: f64| area.x + (x - x0) / (x1 - x0) * area.w;
        let ty = |y: f64| area.y + (y1 - y) / (y1 - y0) * area.h;
        let mut s = String::new();
        let _ = writeln!(s, r#"<g id="{id}">"#);
        let _ = writeln!(
            s,
            r#"<clipPath id="{id}-clip"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath>"#,
            num(area.x),
            num(area.y),
            num(area.w),
            num(area.h)
        );
        // Title.
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="14" font-weight="bold" fill="{INK}">{}</text>"#,
            num(area.x),
            num(frame.y + 21.0),
            rich(&self.title)
        );
        // Grid and ticks.
        if self.axes {
            let xt: Vec<(f64, String)> = match &self.x_ticks {
                Some(t) => t.clone(),
                None => nice_ticks(x0, x1, (area.w / 80.0).max(2.0)),
            };
            let yt = nice_ticks(y0, y1, (area.h / 50.0).max(2.0));
            let tick =
                |anchor| TextStyle { halo: false, ..TextStyle::new(GREY, 10.5).anchor(anchor) };
            // Right edge of the last x tick label drawn; labels that would overlap it are skipped.
            let mut last_right = f64::NEG_INFINITY;
            for (v, text) in &xt {
                if *v < x0 - 1e-12 * (x1 - x0) || *v > x1 + 1e-12 * (x1 - x0) {
                    continue;
                }
                let x = tx(*v);
                let _ = writeln!(
                    s,
                    r#"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="{LIGHT}" stroke-width="1"/>"#,
                    num(x),
                    num(area.y),
                    num(area.y + area.h)
                );
                let half = 0.3 * 10.5 * text.chars().count() as f64;
                if x - half > last_right + 6.0 {
                    let _ = writeln!(
                        s,
                        "{}",
                        text_svg(x, area.y + area.h + 15.0, text, &tick(Anchor::Middle))
                    );
                    last_right = x + half;
                }
            }
            for (v, text) in &yt {
                let y = ty(*v);
                let _ = writeln!(
                    s,
                    r#"<line x1="{0}" y1="{1}" x2="{2}" y2="{1}" stroke="{LIGHT}" stroke-width="1"/>"#,
                    num(area.x),
                    num(y),
                    num(area.x + area.w)
                );
                let _ =
                    writeln!(s, "{}", text_svg(area.x - 6.0, y + 3.5, text, &tick(Anchor::End)));
            }
        }
        // Frame.
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="{}" stroke-width="1"/>"#,
            num(area.x),
            num(area.y),
            num(area.w),
            num(area.h),
            if self.axes { GREY } else { LIGHT }
        );
        // Axis labels.
        if !self.x_label.is_empty() {
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" font-size="12" fill="{INK}" text-anchor="middle">{}</text>"#,
                num(area.x + area.w / 2.0),
                num(area.y + area.h + 34.0),
                rich(&self.x_label)
            );
        }
        if !self.y_label.is_empty() {
            let (lx, ly) = (frame.x + 16.0, area.y + area.h / 2.0);
            let _ = writeln!(
                s,
                r#"<text x="{0}" y="{1}" font-size="12" fill="{INK}" text-anchor="middle" transform="rotate(-90 {0} {1})">{2}</text>"#,
                num(lx),
                num(ly),
                rich(&self.y_label)
            );
        }
        // Data, clipped to the plotting area (labels are not clipped).
        let _ = writeln!(s, r#"<g clip-path="url(#{id}-clip)">"#);
        for item in &self.items {
            match item {
                Item::Polyline { points, stroke } => {
                    let _ = writeln!(s, "{}", polyline_svg(points, stroke, &tx, &ty));
                }
                Item::VLine { x, stroke } => {
                    let _ = writeln!(
                        s,
                        r#"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" {3}/>"#,
                        num(tx(*x)),
                        num(area.y),
                        num(area.y + area.h),
                        stroke.attrs()
                    );
                }
                Item::Points { .. } | Item::Label { .. } => {}
            }
        }
        let _ = writeln!(s, "</g>");
        for item in &self.items {
            match item {
                Item::Points { points, marker } => {
                    for p in points {
                        if p[0].is_finite() && p[1].is_finite() {
                            let _ = writeln!(s, "{}", marker.svg(tx(p[0]), ty(p[1])));
                        }
                    }
                }
                Item::Label { at, text, style } => {
                    let _ = writeln!(
                        s,
                        "{}",
                        text_svg(
                            tx(at[0]) + style.offset[0],
                            ty(at[1]) + style.offset[1],
                            text,
                            style
                        )
                    );
                }
                Item::Polyline { .. } | Item::VLine { .. } => {}
            }
        }
        // Legend.
        if !self.legend.is_empty() {
            let lx = area.x + area.w + 16.0;
            let mut ly = area.y + 8.0;
            for (text, key) in &self.legend {
                let _ = writeln!(s, "{}", legend_key_svg(key, lx, ly));
                let (dx, color) =
                    if matches!(key, LegendKey::Text) { (0.0, GREY) } else { (30.0, INK) };
                let style = TextStyle { halo: false, ..TextStyle::new(color, 11.5) };
                let _ = writeln!(s, "{}", text_svg(lx + dx, ly + 4.0, text, &style));
                ly += LEGEND_ROW;
            }
        }
        let _ = writeln!(s, "</g>");
        s
    }
}

fn legend_key_svg(key: &LegendKey, x: f64, y: f64) -> String {
    let line = |st: &Stroke| {
        format!(
            r#"<line x1="{0}" y1="{2}" x2="{1}" y2="{2}" {3}/>"#,
            num(x),
            num(x + 22.0),
            num(y),
            st.attrs()
        )
    };
    match key {
        LegendKey::Line(st) => line(st),
        LegendKey::Marker(m) => m.svg(x + 11.0, y),
        LegendKey::LineMarker(st, m) => format!("{}{}", line(st), m.svg(x + 11.0, y)),
        LegendKey::Text => String::new(),
    }
}

fn polyline_svg(
    points: &[[f64; 2]],
    stroke: &Stroke,
    tx: &dyn Fn(f64) -> f64,
    ty: &dyn Fn(f64) -> f64,
) -> String {
    let mut d = String::new();
    let mut pen_down = false;
    for p in points {
        if !(p[0].is_finite() && p[1].is_finite()) {
            pen_down = false;
            continue;
        }
        let _ =
            write!(d, "{}{} {}", if pen_down { "L" } else { "M" }, num(tx(p[0])), num(ty(p[1])));
        pen_down = true;
    }
    format!(r#"<path d="{d}" {}/>"#, stroke.attrs())
}

fn text_svg(x: f64, y: f64, text: &str, style: &TextStyle) -> String {
    let halo = if style.halo {
        r##" stroke="#ffffff" stroke-width="3" stroke-opacity="0.85" paint-order="stroke""##
    } else {
        ""
    };
    format!(
        r#"<text x="{}" y="{}" font-size="{}" fill="{}" text-anchor="{}"{halo}>{}</text>"#,
        num(x),
        num(y),
        num(style.size),
        style.color,
        style.anchor.svg(),
        rich(text)
    )
}

/// Evenly spaced ticks at 1-2-2.5-5 steps, about `target` of them over `[lo, hi]`.
#[must_use]
pub fn nice_ticks(lo: f64, hi: f64, target: f64) -> Vec<(f64, String)> {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Vec::new();
    }
    let raw = (hi - lo) / target.max(1.0);
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let decimals = (-(step.log10().floor())
        + if (step / mag - 2.5).abs() < 1e-9 { 1.0 } else { 0.0 })
    .max(0.0) as usize;
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            let v = if v.abs() < step * 1e-9 { 0.0 } else { v };
            (v, format!("{v:.decimals$}").replace('-', "−"))
        })
        .collect()
}

/// A number for SVG attributes: two decimals, no trailing zeros.
#[must_use]
pub fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

/// Escape text for XML.
#[must_use]
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Escape text and turn `_{…}` / `^{…}` into sub- and superscript `<tspan>`s.
#[must_use]
pub fn rich(s: &str) -> String {
    let mut out = String::new();
    // Baseline shift (in the parent's em) still to undo before the next plain text.
    let mut pending = 0.0;
    let plain = |out: &mut String, text: &str, pending: &mut f64| {
        if text.is_empty() {
            return;
        }
        if *pending == 0.0 {
            out.push_str(&escape(text));
        } else {
            // Leading spaces go before the <tspan>: some renderers drop them inside it.
            let body = text.trim_start_matches(' ');
            out.push_str(&" ".repeat(text.len() - body.len()));
            let _ = write!(out, r#"<tspan dy="{}em">{}</tspan>"#, num(-*pending), escape(body));
            *pending = 0.0;
        }
    };
    let mut rest = s;
    while let Some(pos) = rest.find(['_', '^']) {
        let inner = rest[pos + 1..].strip_prefix('{');
        let Some((inner, close)) = inner.and_then(|i| i.find('}').map(|c| (i, c))) else {
            plain(&mut out, &rest[..pos + 1], &mut pending);
            rest = &rest[pos + 1..];
            continue;
        };
        plain(&mut out, &rest[..pos], &mut pending);
        // Shift in the parent's em; the tspan's own em is 75% of it.
        let shift = if rest[pos..].starts_with('_') { 0.25 } else { -0.4 };
        let _ = write!(
            out,
            r#"<tspan dy="{}em" font-size="75%">{}</tspan>"#,
            num((shift - pending) / 0.75),
            escape(&inner[..close])
        );
        pending = shift;
        rest = &inner[close + 1..];
    }
    plain(&mut out, rest, &mut pending);
    out
}

/// Several panels stacked vertically in one SVG document.
#[derive(Debug, Clone)]
pub struct Figure {
    width: f64,
    title: String,
    panels: Vec<(Plot, f64)>,
}

impl Figure {
    /// An empty figure `width` pixels wide.
    #[must_use]
    pub fn new(width: f64) -> Self {
        Self { width, title: String::new(), panels: Vec::new() }
    }

    /// The document title (SVG `<title>`, shown by viewers as a tooltip).
    #[must_use]
    pub fn title(mut self, title: &str) -> Self {
        self.title = title.to_owned();
        self
    }

    /// Append a panel `height` pixels tall.
    pub fn panel(&mut self, plot: Plot, height: f64) -> &mut Self {
        self.panels.push((plot, height));
        self
    }

    /// The SVG document.
    #[must_use]
    pub fn to_svg(&self) -> String {
        let height: f64 = self.panels.iter().map(|(_, h)| h).sum::<f64>() + 8.0;
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{FONT}">"#,
            w = num(self.width),
            h = num(height)
        );
        if !self.title.is_empty() {
            let _ = writeln!(s, "<title>{}</title>", escape(&self.title));
        }
        let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
        let mut y = 4.0;
        for (i, (plot, h)) in self.panels.iter().enumerate() {
            let frame = Rect { x: 0.0, y, w: self.width, h: *h };
            s.push_str(&plot.render(frame, &format!("panel{i}")));
            y += h;
        }
        s.push_str("</svg>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        let t = nice_ticks(0.0, 5.0, 5.0);
        let v: Vec<f64> = t.iter().map(|x| x.0).collect();
        assert_eq!(v, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        let t = nice_ticks(-0.13, 0.87, 4.0);
        assert_eq!(t.first().map(|x| x.1.as_str()), Some("0.00"));
        assert!(t.iter().all(|(v, _)| *v >= -0.13 && *v <= 0.87), "{t:?}");
        assert!(nice_ticks(1.0, 1.0, 5.0).is_empty());
        assert!(nice_ticks(f64::NAN, 1.0, 5.0).is_empty());
    }

    #[test]
    fn numbers_are_short() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(1.256), "1.26");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(10.5), "10.5");
    }

    #[test]
    fn rich_text_escapes_and_subscripts() {
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
        let r = rich("N_{i,2}(u) <");
        assert!(r.starts_with("N<tspan"), "{r}");
        assert!(r.contains(">i,2</tspan>"), "{r}");
        assert!(r.ends_with(r#"<tspan dy="-0.25em">(u) &lt;</tspan>"#), "{r}");
        // A space after a subscript stays outside the tspan (renderers drop it inside).
        assert!(rich("w_{3} of").ends_with(r#"</tspan> <tspan dy="-0.25em">of</tspan>"#));
        assert_eq!(rich("a_b"), "a_b");
        assert_eq!(rich("x_{open"), "x_{open");
    }

    #[test]
    fn figure_is_one_svg_document() {
        let mut p = Plot::new("t").equal_aspect(true);
        p.polyline(&[[0.0, 0.0], [1.0, 2.0], [f64::NAN, 0.0], [3.0, 1.0]], Stroke::solid(INK, 2.0));
        p.points(&[[0.0, 0.0]], Marker::new(Shape::Circle, 4.0, palette(0)));
        p.legend("line", LegendKey::Line(Stroke::solid(INK, 2.0)));
        let mut f = Figure::new(600.0).title("demo");
        f.panel(p, 300.0).panel(Plot::new("empty"), 200.0);
        let svg = f.to_svg();
        assert!(svg.starts_with("<svg"));
        assert!(svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<g id=\"panel").count(), 2);
        // The NaN breaks the line into two pieces instead of reaching the SVG.
        assert!(!svg.contains("NaN"));
        assert_eq!(svg.matches("<path d=\"M").count(), 1);
        assert!(svg.contains("M") && svg.matches('M').count() >= 2);
    }
}
