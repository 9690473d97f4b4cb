//! The channel catalogue: every output channel of an assembled model, named after the
//! tree (`gear.main.oleo.stroke`, `gear.main.wheel[1].tyre.drag`), with its unit and where
//! its value comes from. Channels are read only at output instants, from the scratch
//! record of the evaluation there; a sub-system's channels are its own declarations
//! ([`crate::model::ChannelDecl`]) bound to its place in the scratch record.

use std::sync::Arc;

use super::Scratch;
use crate::model::Subsystem;

/// Reads one channel's value from the scratch record.
pub type Probe = Arc<dyn Fn(&Scratch) -> f64 + Send + Sync>;

/// Where a channel's value comes from.
#[derive(Clone)]
pub enum Source {
    Time,
    /// A state, by index.
    State(usize),
    /// A named input, by index.
    Input(usize),
    /// A quantity of a sub-system's last evaluation.
    Probe(Probe),
}

impl std::fmt::Debug for Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Source::Time => write!(f, "Time"),
            Source::State(i) => write!(f, "State({i})"),
            Source::Input(i) => write!(f, "Input({i})"),
            Source::Probe(_) => write!(f, "Probe"),
        }
    }
}

/// A named output channel with its unit.
#[derive(Debug, Clone)]
pub struct Channel {
    pub name: String,
    pub unit: &'static str,
    pub source: Source,
}

/// Binds a closure to a lifetime-generic signature (closures returning borrows need it).
pub(crate) fn at<E, F: Fn(&Scratch) -> &E>(f: F) -> F {
    f
}

/// Adds the declared channels of sub-system `S` under `prefix` (`gear.main.`), reading its
/// evaluation record where `locate` finds it in the scratch record.
pub(crate) fn declare<S, F>(out: &mut Vec<Channel>, prefix: &str, locate: F)
where
    S: Subsystem,
    F: Fn(&Scratch) -> &S::Eval + Clone + Send + Sync + 'static,
{
    for d in S::CHANNELS {
        let get = d.get;
        let loc = locate.clone();
        out.push(Channel {
            name: format!("{prefix}{}", d.name),
            unit: d.unit,
            source: Source::Probe(Arc::new(move |s: &Scratch| get(loc(s)))),
        });
    }
}
