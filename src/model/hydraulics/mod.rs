//! The brake hydraulics between the pilot's (or the anti-skid's) pressure command and the
//! brake's pistons: a pressure-control servo valve ([`valve`]) fed from the supply and
//! venting to return, and optionally the brake pipe by the method of characteristics
//! with the gallery orifice and the brake's oil volume at its end ([`pipe`]).
//!
//! A leg names its brake line in the configuration (`brake_hydraulics = "…"`); without one
//! the brake pressure is the command itself, clipped at zero; without a pipe it is the
//! valve's outlet pressure.

pub mod pipe;
pub mod valve;

use serde::{Deserialize, Serialize};

use super::Checks;
pub use valve::{ValveModel, ValveParams};

/// Brake-line data file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydraulicsParams {
    pub valve: ValveParams,
    /// The pipe from the valve to the brake and, with it, the gallery and brake volume.
    #[serde(default)]
    pub pipe: Option<pipe::PipeParams>,
    #[serde(default)]
    pub gallery: Option<pipe::GalleryParams>,
    #[serde(default)]
    pub source: String,
}

impl HydraulicsParams {
    pub fn check(&self, c: &mut Checks) {
        self.valve.check(c);
        if let Some(p) = &self.pipe {
            p.check(c);
        }
        if let Some(g) = &self.gallery {
            g.check(c);
        }
        c.rule(
            self.pipe.is_some() == self.gallery.is_some(),
            if self.pipe.is_some() { "gallery" } else { "pipe" },
            "missing",
            "a pipe ends in the gallery orifice and brake volume: give [pipe] and [gallery] together",
        );
    }
}

impl super::NumberFields for HydraulicsParams {
    fn number_mut(&mut self, path: &str) -> Option<&mut f64> {
        let (part, field) = path.split_once('.')?;
        match part {
            "valve" => self.valve.number_mut(field),
            "pipe" => self.pipe.as_mut()?.number_mut(field),
            "gallery" => self.gallery.as_mut()?.number_mut(field),
            _ => None,
        }
    }
}
