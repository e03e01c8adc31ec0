//! Skin weights: which joints move each vertex of a mesh, and how much.

use crate::error::RigError;
use crate::limits::Limits;

/// One joint's share of a vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Influence {
    /// The joint's index in the skeleton.
    pub joint: u32,
    /// The weight (after [`SkinWeights::new`], the weights of a vertex
    /// are positive and sum to 1).
    pub weight: f32,
}

/// Skin weights of a mesh: any number of influences per vertex, stored
/// compressed (one offset per vertex into one array of influences),
/// normalised so each vertex's weights sum to 1, each vertex's influences
/// sorted by decreasing weight.
#[derive(Debug, Clone, PartialEq)]
pub struct SkinWeights {
    offsets: Vec<u32>,
    influences: Vec<Influence>,
}

impl SkinWeights {
    /// Weights from one list of `(joint, weight)` per vertex, for a skeleton
    /// of `joints` joints. Zero weights are dropped, the rest normalised;
    /// a joint listed twice for a vertex has its weights summed.
    ///
    /// # Errors
    /// [`RigError::JointIndex`] naming the vertex for a joint past `joints`;
    /// [`RigError::Weights`] for a negative or non-finite weight, or a
    /// vertex whose weights sum to 0; [`RigError::Limit`] for more than
    /// [`Limits::max_vertices`] vertices.
    pub fn new(per_vertex: &[Vec<(u32, f32)>], joints: usize) -> Result<Self, RigError> {
        Limits::current().check_vertices("skinned vertices", per_vertex.len() as u64)?;
        let mut offsets = Vec::with_capacity(per_vertex.len() + 1);
        let mut influences = Vec::new();
        offsets.push(0u32);
        let mut merged: Vec<Influence> = Vec::new();
        for (vertex, list) in per_vertex.iter().enumerate() {
            merged.clear();
            let bad =
                || RigError::Weights { vertex, weights: list.iter().map(|&(_, w)| w).collect() };
            for &(joint, weight) in list {
                if joint as usize >= joints {
                    return Err(RigError::JointIndex {
                        field: format!("vertex {vertex} influence"),
                        index: joint as usize,
                        count: joints,
                    });
                }
                if !weight.is_finite() || weight < 0.0 {
                    return Err(bad());
                }
                if weight == 0.0 {
                    continue;
                }
                match merged.iter_mut().find(|i| i.joint == joint) {
                    Some(i) => i.weight += weight,
                    None => merged.push(Influence { joint, weight }),
                }
            }
            let sum: f32 = merged.iter().map(|i| i.weight).sum();
            if !(sum > 0.0 && sum.is_finite()) {
                return Err(bad());
            }
            merged.sort_by(|a, b| b.weight.total_cmp(&a.weight).then(a.joint.cmp(&b.joint)));
            influences.extend(
                merged.iter().map(|i| Influence { joint: i.joint, weight: i.weight / sum }),
            );
            let end = u32::try_from(influences.len()).map_err(|_| crate::limits::LimitError {
                limit: "max_vertices",
                what: "skin influences",
                value: influences.len() as u64,
                max: u64::from(u32::MAX),
            })?;
            offsets.push(end);
        }
        Ok(Self { offsets, influences })
    }

    /// Every vertex bound rigidly to one joint.
    ///
    /// # Errors
    /// As [`SkinWeights::new`].
    pub fn rigid(joint_of_vertex: &[u32], joints: usize) -> Result<Self, RigError> {
        let lists: Vec<Vec<(u32, f32)>> = joint_of_vertex.iter().map(|&j| vec![(j, 1.0)]).collect();
        Self::new(&lists, joints)
    }

    /// How many vertices.
    #[must_use]
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// True when there are no vertices.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Vertex `v`'s influences, by decreasing weight, summing to 1.
    ///
    /// # Panics
    /// If `v` is out of range.
    #[must_use]
    pub fn influences(&self, v: usize) -> &[Influence] {
        &self.influences[self.offsets[v] as usize..self.offsets[v + 1] as usize]
    }

    /// The most influences any vertex has.
    #[must_use]
    pub fn max_influences(&self) -> usize {
        self.offsets.windows(2).map(|w| (w[1] - w[0]) as usize).max().unwrap_or(0)
    }

    /// Vertex `v`'s four largest influences renormalised to sum to 1, as
    /// glTF's `JOINTS_0` / `WEIGHTS_0` hold them (unused slots joint 0,
    /// weight 0).
    ///
    /// # Panics
    /// If `v` is out of range.
    #[must_use]
    pub fn top4(&self, v: usize) -> ([u32; 4], [f32; 4]) {
        let inf = self.influences(v);
        let mut joints = [0u32; 4];
        let mut weights = [0f32; 4];
        let n = inf.len().min(4);
        let sum: f32 = inf[..n].iter().map(|i| i.weight).sum();
        for k in 0..n {
            joints[k] = inf[k].joint;
            weights[k] = inf[k].weight / sum;
        }
        (joints, weights)
    }
}
