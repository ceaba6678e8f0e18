//! Colours: the categorical palette, the continuous codes of the scatter figures, and the ramp
//! of the value map and of Fig. 5's success cells. Plain data, no drawing: the page colours its
//! own Fig. 5, Fig. 6 and value overlay with the same rules as the CLI's files.

use serde::{Deserialize, Serialize};

use crate::error::{ReportError, check_finite};

/// An 8-bit sRGB colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// The colour as CSS writes it: `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// The categorical palette (matplotlib's "tab10"): series and categories take its colours in
/// order, cycling after ten.
pub const PALETTE: [Rgb; 10] = [
    Rgb(31, 119, 180),
    Rgb(255, 127, 14),
    Rgb(44, 160, 44),
    Rgb(214, 39, 40),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(127, 127, 127),
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
];

/// The `i`-th palette colour (cycling).
pub fn palette(i: usize) -> Rgb {
    PALETTE[i % PALETTE.len()]
}

/// A continuous two-parameter colour code, HSV → RGB with full saturation:
/// hue = 360° · `theta_unit` (taken modulo 1, so 0 and 1 are the same red — suits an angle
/// divided by 2π), value (brightness) = 0.25 + 0.75 · `d_unit` (clamped to [0, 1]; the floor
/// keeps the hue visible at `d_unit = 0`). Errors on a non-finite argument.
pub fn hue_brightness(theta_unit: f64, d_unit: f64) -> Result<Rgb, ReportError> {
    check_finite(
        || "hue_brightness arguments (theta_unit, d_unit)".into(),
        [theta_unit, d_unit],
    )?;
    let h = theta_unit.rem_euclid(1.0) * 6.0;
    let v = 0.25 + 0.75 * d_unit.clamp(0.0, 1.0);
    let sector = (h.floor() as i64).rem_euclid(6);
    let f = h - h.floor();
    let (p, q, t) = (0.0, v * (1.0 - f), v * f);
    let (r, g, b) = match sector {
        0 => (v, t, p),
        1 => (q, v, p),
        2 => (p, v, t),
        3 => (p, q, v),
        4 => (t, p, v),
        _ => (v, p, q),
    };
    let byte = |c: f64| (c * 255.0).round().clamp(0.0, 255.0) as u8;
    Ok(Rgb(byte(r), byte(g), byte(b)))
}

/// The part of the hue circle [`hue_ramp`] spans: red at 0, violet at 1.
pub const RAMP_HUE_SPAN: f64 = 0.75;

/// A continuous two-parameter code for a quantity that is not an angle: [`hue_brightness`]
/// with the hue running from red (`position` 0) to violet (`position` 1, three quarters of
/// the circle), so the two ends of a range never share a colour; brightness as there.
pub fn hue_ramp(position: f64, brightness: f64) -> Result<Rgb, ReportError> {
    check_finite(
        || "hue_ramp arguments (position, brightness)".into(),
        [position, brightness],
    )?;
    hue_brightness(position.clamp(0.0, 1.0) * RAMP_HUE_SPAN, brightness)
}

/// Viridis at nine evenly spaced points (matplotlib's sequential map: dark violet to yellow,
/// brightness rising steadily, readable in grey and by most colour-blind readers).
const VIRIDIS: [Rgb; 9] = [
    Rgb(68, 1, 84),
    Rgb(71, 45, 123),
    Rgb(59, 82, 139),
    Rgb(44, 114, 142),
    Rgb(33, 145, 140),
    Rgb(40, 174, 128),
    Rgb(94, 201, 98),
    Rgb(173, 220, 48),
    Rgb(253, 231, 37),
];

/// The value map's colour of `position` in `[0, 1]` (clamped; the lowest value of a map at 0,
/// its highest at 1): viridis, linearly between its nine points. Errors on a non-finite
/// argument.
pub fn value_ramp(position: f64) -> Result<Rgb, ReportError> {
    check_finite(|| "value_ramp position".into(), [position])?;
    let x = position.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (p as f64 + (q as f64 - p as f64) * f).round() as u8;
    Ok(Rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2)))
}

/// The value map's colour of `value` in a map whose values run from `lowest` to `highest`
/// ([`value_ramp`] of its position between them; the top colour when all are equal). The one
/// rule the figure and the page colour their cells by.
pub fn value_colour(value: f64, lowest: f64, highest: f64) -> Result<Rgb, ReportError> {
    let position = if highest > lowest {
        (value - lowest) / (highest - lowest)
    } else {
        1.0
    };
    value_ramp(position)
}

/// The colour of a heatmap cell whose task was not tested (Fig. 5's, in the CLI's figure and
/// the page's panel).
pub const UNTESTED: Rgb = Rgb(217, 217, 217);

/// Fig. 5's colour of a cell: its success rate on [`value_ramp`] (dark at 0, bright at 1), or
/// [`UNTESTED`] for `None`. Errors on a non-finite rate.
pub fn success_colour(success: Option<f64>) -> Result<Rgb, ReportError> {
    success.map_or(Ok(UNTESTED), value_ramp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn success_is_coloured_on_the_value_ramp_and_untested_cells_grey() {
        assert_eq!(success_colour(Some(1.0)).unwrap(), Rgb(253, 231, 37));
        assert_eq!(success_colour(Some(0.5)).unwrap(), value_ramp(0.5).unwrap());
        assert_eq!(success_colour(None).unwrap(), UNTESTED);
        assert!(success_colour(Some(f64::NAN)).is_err());
    }

    #[test]
    fn the_value_ramp_is_viridis_from_dark_to_bright() {
        assert_eq!(value_ramp(0.0).unwrap(), Rgb(68, 1, 84));
        assert_eq!(value_ramp(1.0).unwrap(), Rgb(253, 231, 37));
        assert_eq!(value_ramp(0.5).unwrap(), Rgb(33, 145, 140));
        assert_eq!(value_ramp(-1.0).unwrap(), value_ramp(0.0).unwrap());
        assert_eq!(value_ramp(0.0625).unwrap(), Rgb(70, 23, 104));
        let brightness = |c: Rgb| 299 * c.0 as u32 + 587 * c.1 as u32 + 114 * c.2 as u32;
        let steps: Vec<u32> = (0..=20)
            .map(|i| brightness(value_ramp(i as f64 / 20.0).unwrap()))
            .collect();
        assert!(
            steps.windows(2).all(|w| w[0] < w[1]),
            "brighter all the way: {steps:?}"
        );
        assert!(value_ramp(f64::NAN).is_err());
        assert_eq!(
            value_colour(2.0, 2.0, 4.0).unwrap(),
            value_ramp(0.0).unwrap()
        );
        assert_eq!(
            value_colour(3.0, 2.0, 4.0).unwrap(),
            value_ramp(0.5).unwrap()
        );
        assert_eq!(
            value_colour(5.0, 5.0, 5.0).unwrap(),
            value_ramp(1.0).unwrap()
        );
    }

    #[test]
    fn hue_brightness_is_hsv_with_a_brightness_floor() {
        assert_eq!(hue_brightness(0.0, 1.0).unwrap(), Rgb(255, 0, 0));
        assert_eq!(hue_brightness(1.0, 1.0).unwrap(), Rgb(255, 0, 0));
        assert_eq!(hue_brightness(1.0 / 3.0, 1.0).unwrap(), Rgb(0, 255, 0));
        assert_eq!(hue_brightness(2.0 / 3.0, 1.0).unwrap(), Rgb(0, 0, 255));
        assert_eq!(hue_brightness(0.5, 0.0).unwrap(), Rgb(0, 64, 64));
        assert_eq!(hue_brightness(-0.5, 2.0).unwrap(), Rgb(0, 255, 255));
        assert!(hue_brightness(f64::NAN, 0.5).is_err());
        assert!(hue_brightness(0.5, f64::INFINITY).is_err());
    }

    #[test]
    fn the_ramp_runs_from_red_to_violet_without_wrapping() {
        assert_eq!(hue_ramp(0.0, 1.0).unwrap(), Rgb(255, 0, 0));
        assert_eq!(
            hue_ramp(1.0, 1.0).unwrap(),
            hue_brightness(0.75, 1.0).unwrap()
        );
        assert_ne!(hue_ramp(0.0, 1.0).unwrap(), hue_ramp(1.0, 1.0).unwrap());
        assert_eq!(hue_ramp(-3.0, 1.0).unwrap(), hue_ramp(0.0, 1.0).unwrap());
        assert!(hue_ramp(f64::NAN, 1.0).is_err());
    }

    #[test]
    fn hex_is_css() {
        assert_eq!(Rgb(255, 0, 16).hex(), "#ff0010");
        assert_eq!(palette(10), palette(0));
    }
}
