//! The state layout: each sub-system instance owns a named, fixed slice of the one state
//! vector, assigned at assembly. Names follow the tree: `gear.main.axle.z`,
//! `gear.main.wheel[1].omega`.

/// One named slice.
#[derive(Debug, Clone, PartialEq)]
pub struct Slice {
    pub name: String,
    pub offset: usize,
    pub len: usize,
    /// Name and unit of each state in the slice, as its sub-system declares them.
    pub states: Vec<(&'static str, &'static str)>,
}

/// All slices, in state-vector order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StateLayout {
    pub slices: Vec<Slice>,
    len: usize,
}

impl StateLayout {
    /// Reserves a slice and returns its offset.
    pub fn push(&mut self, name: &str, states: &[(&'static str, &'static str)]) -> usize {
        self.push_owned(name, states.to_vec())
    }

    /// Reserves a slice for a sub-system's declared states and returns its offset.
    pub fn push_decls(&mut self, name: &str, states: &[crate::model::StateDecl]) -> usize {
        self.push_owned(name, states.iter().map(|d| (d.name, d.unit)).collect())
    }

    fn push_owned(&mut self, name: &str, states: Vec<(&'static str, &'static str)>) -> usize {
        let offset = self.len;
        self.len += states.len();
        self.slices.push(Slice { name: name.to_string(), offset, len: states.len(), states });
        offset
    }

    pub fn len(&self) -> usize {
        self.len
    }
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Full name and unit of state i.
    pub fn state_name(&self, i: usize) -> (String, &'static str) {
        for s in &self.slices {
            if i >= s.offset && i < s.offset + s.len {
                let (n, u) = &s.states[i - s.offset];
                return (format!("{}.{}", s.name, n), u);
            }
        }
        (format!("state[{i}]"), "")
    }

    /// Index of a state by its full name.
    pub fn find(&self, name: &str) -> Option<usize> {
        (0..self.len).find(|&i| self.state_name(i).0 == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slices_are_contiguous_and_named() {
        let mut l = StateLayout::default();
        assert_eq!(l.push("aircraft", &[("x", "m"), ("z", "m")]), 0);
        assert_eq!(l.push("gear.main.wheel[0]", &[("omega", "rad/s")]), 2);
        assert_eq!(l.len(), 3);
        assert_eq!(l.state_name(2), ("gear.main.wheel[0].omega".to_string(), "rad/s"));
        assert_eq!(l.find("aircraft.z"), Some(1));
    }
}
