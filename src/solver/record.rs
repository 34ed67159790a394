//! What a run records of the whole deck: the largest displacement of every deck node, and the
//! acceleration history of every node (the EN 1990 A2 deck acceleration is the largest
//! filtered value along the deck, A2.4.4.2.1, and the filter needs the history).
//!
//! Cost: one multiply–add per free deck node and step for the acceleration, one comparison for
//! the extremes; memory 8 bytes per node and step (a 31.9 m span at 0.5 m elements and a
//! 2 m/s crossing of 166 s: 64 nodes × 166,000 steps ≈ 85 MB for that one run).

/// The deck over a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DeckRecord {
    /// Position of every deck node with a vertical DOF (the bearings have none), m from the
    /// entry bearing.
    pub x_m: Vec<f64>,
    /// Per node: the largest downward displacement over the run, m (≥ 0 unless the node only
    /// rises).
    pub max_displacement_m: Vec<f64>,
    /// Per node: the smallest (most upward) displacement over the run, m.
    pub min_displacement_m: Vec<f64>,
    /// Per node: the acceleration at every step, m/s², positive downward.
    pub acceleration_m_per_s2: Vec<Vec<f64>>,
}

impl DeckRecord {
    /// The largest downward displacement over the deck and where, (m, x m).
    #[must_use]
    pub fn max_displacement(&self) -> Option<(f64, f64)> {
        self.max_displacement_m
            .iter()
            .zip(&self.x_m)
            .map(|(&d, &x)| (d, x))
            .reduce(|a, b| if b.0 > a.0 { b } else { a })
    }
}

/// Records a [`DeckRecord`] step by step.
#[derive(Debug)]
pub(crate) struct DeckRecorder {
    /// The vertical DOF of each recorded node.
    dofs: Vec<usize>,
    record: DeckRecord,
}

impl DeckRecorder {
    /// A recorder for the deck of `deck` for `capacity` samples.
    pub(crate) fn new(deck: &crate::fe::BeamMesh, capacity: usize) -> Self {
        let mut dofs = Vec::new();
        let mut x_m = Vec::new();
        for (x, d) in deck.x_m.iter().zip(&deck.dofs) {
            if let Some(w) = d[0] {
                dofs.push(w);
                x_m.push(*x);
            }
        }
        let n = dofs.len();
        DeckRecorder {
            dofs,
            record: DeckRecord {
                x_m,
                max_displacement_m: vec![f64::NEG_INFINITY; n],
                min_displacement_m: vec![f64::INFINITY; n],
                acceleration_m_per_s2: (0..n).map(|_| Vec::with_capacity(capacity)).collect(),
            },
        }
    }

    /// Records one step: the displacements `u` and the acceleration of DOF `i` as `acc(i)`.
    #[inline(always)]
    pub(crate) fn push(&mut self, u: &[f64], acc: impl Fn(usize) -> f64) {
        let r = &mut self.record;
        for (k, &i) in self.dofs.iter().enumerate() {
            let d = u[i];
            r.max_displacement_m[k] = r.max_displacement_m[k].max(d);
            r.min_displacement_m[k] = r.min_displacement_m[k].min(d);
            r.acceleration_m_per_s2[k].push(acc(i));
        }
    }

    /// The record.
    pub(crate) fn finish(self) -> DeckRecord {
        self.record
    }
}

/// How far beyond each bearing a wheel still counts as "on the bridge" for the wheel-unloading
/// check, m: the transition between the bridge and the plain track, where the deck end's
/// rotation and the change of support stiffness act on the rail (about 1/β ≈ 1 m of the seed
/// tracks' rail on its foundation, and the 5–20 m of a transition slab or zone behind an
/// abutment; 10 m, the length of the model's own track transition, `fe::TRANSITION_LENGTH_M`).
pub const BRIDGE_TRANSITION_M: f64 = 10.0;
