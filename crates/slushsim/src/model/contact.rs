//! Contact mode and the passage window of rolling contact (docs/model.md §17).
//!
//! In `continuous` mode (the paper) the sub-block stays on the same slush for
//! the whole run. In `rolling` mode the run is a sequence of passages through
//! the contact patch, one per wheel revolution; during a passage the model is
//! the one of section 6, with two changes to its *inputs* (never to its
//! equations), carried by a [`PassageWindow`] set on the model:
//!
//! - the load follows the pressure distribution along the patch,
//!   `F_n(τ) = F̄_n(t)·w(τ)` with `w = 1.5·(1 − ξ²)`, `ξ = 2τ/t_c − 1`
//!   (`parabolic`, mean 1 over the patch) or `w = 1` (`uniform`), `τ = t − t_k`;
//! - the slush column is the one of the height profile at the passage start
//!   `t_k`, frozen for the passage (`ḣ = ρ̇ = ṁ = 0`: a fresh column of slush
//!   that the drum carries in, not one being squeezed out over the run).
//!
//! Drum and tire speed, the mean load `F̄_n` and the radius follow the drive
//! signals at the true time `t`, so a measured drive is followed inside a
//! passage too.

use serde::{Deserialize, Serialize};

use super::column::ColumnState;
use super::error::ParamError;

/// How the sub-block meets the slush.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "snake_case")
)]
pub enum ContactMode {
    /// The same slush for the whole run (the paper).
    #[default]
    Continuous,
    /// One passage through the contact patch per wheel revolution.
    Rolling,
}

/// Load distribution along the contact patch.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum PressureDistribution {
    /// `w(ξ) = 1.5·(1 − ξ²)`, zero at entry and exit, peak 1.5 at the centre.
    #[default]
    Parabolic,
    /// `w = 1`.
    Uniform,
}

/// Print-area to contact-length ratio of the default contact length: the
/// print's width, `L_c = A_print / 0.16 m` \[m\] (docs/model.md §17).
pub(crate) const PRINT_WIDTH: f64 = 0.16;

/// `[contact]`: the contact mode and the rolling-contact options.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ContactParams {
    /// `continuous` (default, the paper) or `rolling`.
    pub mode: ContactMode,
    /// Contact length L_c \[m\] (default: `sub_block.print_area / 0.16 m`,
    /// 0.119 m for the reference print).
    pub length: Option<f64>,
    /// Load distribution along the patch (default: `parabolic`).
    pub pressure_distribution: PressureDistribution,
    /// Simulate only every k-th passage [-] (default: 1, every passage); the
    /// passages keep their revolution index.
    pub every: usize,
    /// Samples of a recorded passage's time series, ends included [-] (default: 201).
    pub passage_samples: usize,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            mode: ContactMode::Continuous,
            length: None,
            pressure_distribution: PressureDistribution::Parabolic,
            every: 1,
            passage_samples: 201,
        }
    }
}

impl ContactParams {
    /// Contact length L_c \[m\] for a print of `print_area` \[m²\].
    pub fn contact_length(&self, print_area: f64) -> f64 {
        self.length.unwrap_or(print_area / PRINT_WIDTH)
    }

    /// Range checks, naming the scenario key.
    pub fn validate(&self) -> Result<(), ParamError> {
        if let Some(l) = self.length
            && !(l.is_finite() && l > 0.0)
        {
            return Err(ParamError::new(
                "contact.length",
                l,
                "must be a finite number > 0 (m)",
            ));
        }
        if self.every == 0 {
            return Err(ParamError::new(
                "contact.every",
                0,
                "must be a whole number >= 1",
            ));
        }
        if !(2..=1_000_000).contains(&self.passage_samples) {
            return Err(ParamError::new(
                "contact.passage_samples",
                self.passage_samples,
                "must be a whole number from 2 to 1000000",
            ));
        }
        Ok(())
    }
}

/// One passage through the contact patch, as the model's inputs see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassageWindow {
    /// Passage start t_k \[s\].
    pub start: f64,
    /// Contact time t_c \[s\].
    pub duration: f64,
    /// Load distribution.
    pub distribution: PressureDistribution,
    /// The column of the height profile at `start`, with zero rates.
    pub column: ColumnState,
}

impl PassageWindow {
    /// Load factor `w(τ)` [-] at time `t` \[s\], zero outside the window.
    #[inline]
    pub fn load_factor(&self, t: f64) -> f64 {
        match self.distribution {
            PressureDistribution::Uniform => 1.0,
            PressureDistribution::Parabolic => {
                let xi = 2.0 * (t - self.start) / self.duration - 1.0;
                (1.5 * (1.0 - xi * xi)).max(0.0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_contact_length_must_be_positive() {
        let c = |l: f64| ContactParams {
            length: Some(l),
            ..ContactParams::default()
        };
        assert!(c(0.1).validate().is_ok());
        assert!(c(1e-9).validate().is_ok());
        for l in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            let e = c(l).validate().unwrap_err().to_string();
            assert!(
                e.contains("contact.length") && e.contains("> 0"),
                "{l}: {e}"
            );
        }
    }

    #[test]
    fn parabolic_factor_has_mean_one_and_vanishes_at_the_ends() {
        let w = PassageWindow {
            start: 2.0,
            duration: 0.009,
            distribution: PressureDistribution::Parabolic,
            column: ColumnState::default(),
        };
        assert_eq!(w.load_factor(2.0), 0.0);
        assert!(w.load_factor(2.009).abs() < 1e-9);
        assert!((w.load_factor(2.0045) - 1.5).abs() < 1e-12);
        // Simpson is exact for the quadratic
        let mean = (w.load_factor(2.0) + 4.0 * w.load_factor(2.0045) + w.load_factor(2.009)) / 6.0;
        assert!((mean - 1.0).abs() < 1e-9);
    }

    #[test]
    fn default_length_is_the_print_area_over_its_width() {
        let c = ContactParams::default();
        assert!((c.contact_length(0.0191) - 0.119_375).abs() < 1e-12);
        assert_eq!(
            ContactParams {
                every: 0,
                ..c.clone()
            }
            .validate()
            .unwrap_err()
            .key,
            "contact.every"
        );
        assert_eq!(
            ContactParams {
                length: Some(-1.0),
                ..c
            }
            .validate()
            .unwrap_err()
            .key,
            "contact.length"
        );
    }
}
