//! Distance constraints and their kinds.

use crate::error::SimError;
use crate::limits::Limits;
use glam::Vec3;

/// What a distance constraint stands for. The kind sets how the solver
/// treats it (equality, the tether's inequality, an attachment to a target
/// point) and lets a caller measure one family ([`Solver::max_stretch`]).
///
/// [`Solver::max_stretch`]: crate::sim::Solver::max_stretch
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ConstraintKind {
    /// Along the cloth's u direction (the lengthwise threads).
    Warp,
    /// Along the cloth's v direction (the crosswise threads).
    Weft,
    /// A diagonal cross-brace of a cloth cell (shear).
    Bias,
    /// A skip-one flexion brace (bending of cloth, rope and hair).
    Bend,
    /// A link of a rope or hair strand.
    Stretch,
    /// A long-range attachment to a pin: acts only when the particles are
    /// farther apart than `rest` (an inequality; the "long range
    /// attachment" of Kim, Chentanez and Müller-Fischer 2012, NvCloth's
    /// tethers), so that stretch cannot accumulate along a chain of links.
    Tether,
    /// A spring from particle `i` to the moving target point `j` of
    /// [`Constraints::targets`], usually of zero rest length: the
    /// zero-length springs to an underlying surface that make skin
    /// (Chapter 21, "Modeling Techniques").
    Attach,
}

impl ConstraintKind {
    /// Every kind, in declaration order.
    pub const ALL: [ConstraintKind; 7] =
        [Self::Warp, Self::Weft, Self::Bias, Self::Bend, Self::Stretch, Self::Tether, Self::Attach];

    /// Index into [`ConstraintKind::ALL`].
    #[must_use]
    pub const fn index(self) -> usize {
        self as usize
    }
}

/// One distance constraint `C = |x_i − x_j| − rest` (for [`ConstraintKind::Attach`],
/// `x_j` is the target point `j`) with compliance `α` (m/N, the inverse
/// stiffness; 0 is rigid). Its elastic energy is `C² / (2α)`, which the
/// solver reports from the force the constraint applied, `½ α |f|²`
/// ([`Energy::elastic`](crate::sim::Energy::elastic)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    /// What it stands for.
    pub kind: ConstraintKind,
    /// First particle.
    pub i: u32,
    /// Second particle, or the target index for [`ConstraintKind::Attach`].
    pub j: u32,
    /// Rest length (m): positive and finite, or non-negative for an attachment.
    pub rest: f32,
    /// Compliance α (m/N), non-negative and finite.
    pub compliance: f32,
}

impl Constraint {
    /// A constraint between particles `i` and `j`.
    #[must_use]
    pub const fn distance(
        kind: ConstraintKind,
        i: u32,
        j: u32,
        rest: f32,
        compliance: f32,
    ) -> Self {
        Self { kind, i, j, rest, compliance }
    }
}

/// A list of constraints and the target points of its attachments, to hand
/// to [`Solver::new`](crate::sim::Solver::new), which validates it against
/// the particles ([`Constraints::validate`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Constraints {
    pub(crate) list: Vec<Constraint>,
    pub(crate) targets: Vec<Vec3>,
}

impl Constraints {
    /// No constraints.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Add a constraint between two particles (any kind but
    /// [`ConstraintKind::Attach`]; see [`Constraints::attach`]).
    pub fn push(&mut self, c: Constraint) {
        self.list.push(c);
    }

    /// Add a spring of rest length `rest` (usually 0) and compliance
    /// `compliance` from particle `i` to a new target point `target`;
    /// returns the target's index.
    pub fn attach(&mut self, i: u32, target: Vec3, rest: f32, compliance: f32) -> u32 {
        let j = self.targets.len() as u32;
        self.targets.push(target);
        self.list.push(Constraint { kind: ConstraintKind::Attach, i, j, rest, compliance });
        j
    }

    /// The constraints, in the order they were added.
    #[must_use]
    pub fn list(&self) -> &[Constraint] {
        &self.list
    }

    /// The target points of the attachments.
    #[must_use]
    pub fn targets(&self) -> &[Vec3] {
        &self.targets
    }

    /// Number of constraints.
    #[must_use]
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// Whether there are none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Check every constraint against `particles` particles: indices in
    /// range and distinct, rest lengths positive and finite (non-negative
    /// for attachments), compliances non-negative and finite, targets
    /// finite, and the count within [`Limits::max_constraints`].
    ///
    /// # Errors
    /// [`SimError::IndexOutOfRange`] (naming `constraints[k].i` or `.j`),
    /// [`SimError::SameParticle`], [`SimError::RestLength`],
    /// [`SimError::Compliance`], [`SimError::NotFinite`] (a target),
    /// [`SimError::Limit`].
    pub fn validate(&self, particles: usize) -> Result<(), SimError> {
        let max = Limits::current().max_constraints;
        Limits::check("max_constraints", "constraints", self.list.len() as u64, max as u64)?;
        super::particles::check_positions("targets", &self.targets)?;
        for (k, c) in self.list.iter().enumerate() {
            let out = |field: &str, index: u32, count: usize, what: &'static str| {
                SimError::IndexOutOfRange {
                    field: format!("constraints[{k}].{field}"),
                    index: index as usize,
                    count,
                    what,
                }
            };
            if c.i as usize >= particles {
                return Err(out("i", c.i, particles, "particles"));
            }
            let attach = c.kind == ConstraintKind::Attach;
            if attach {
                if c.j as usize >= self.targets.len() {
                    return Err(out("j", c.j, self.targets.len(), "targets"));
                }
            } else if c.j as usize >= particles {
                return Err(out("j", c.j, particles, "particles"));
            } else if c.i == c.j {
                return Err(SimError::SameParticle { constraint: k, particle: c.i as usize });
            }
            let rest_ok = c.rest.is_finite() && (c.rest > 0.0 || (attach && c.rest == 0.0));
            if !rest_ok {
                let expected =
                    if attach { "non-negative and finite" } else { "positive and finite" };
                return Err(SimError::RestLength { constraint: k, expected, value: c.rest });
            }
            if !(c.compliance.is_finite() && c.compliance >= 0.0) {
                return Err(SimError::Compliance { constraint: k, value: c.compliance });
            }
        }
        Ok(())
    }
}
