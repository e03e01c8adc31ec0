//! Character descriptions: a skinned character and the clips it plays, as
//! plain data (JSON or TOML) that builds a [`Rig`] — the built-in
//! humanoid's skeleton, its body of lathes bound to the skeleton, and
//! procedural or blended clips.
//!
//! ```
//! use armature::desc::CharacterDescription;
//! let json = r#"{
//!     "segments": 12,
//!     "clips": [
//!         {"kind": "walk", "speed": 1.2},
//!         {"kind": "run"},
//!         {"kind": "blend", "name": "jog", "of": ["walk", "run"], "weights": [1, 1]},
//!         {"kind": "jump", "height": 0.5}
//!     ],
//!     "in_place": true
//! }"#;
//! let desc: CharacterDescription = serde_json::from_str(json)?;
//! let rig = desc.build()?;
//! assert_eq!(rig.clips.iter().map(|c| c.name.as_str()).collect::<Vec<_>>(), ["walk", "run", "jog", "jump"]);
//! assert_eq!(rig.weights.len(), rig.mesh.positions.len());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The format
//!
//! Every object refuses unknown fields.
//!
//! | field | meaning | default |
//! |---|---|---|
//! | `segments` | the lathes' resolution around each limb, 6 to 256 | 16 |
//! | `clips` | a list of clips, each `{"kind": …}` (below), names unique | walk, run, jump, fall_over and a jog blended from walk and run |
//! | `in_place` | take the root's horizontal travel out of the cyclic clips (root motion) | false |
//!
//! Clip kinds (every kind takes an optional `name`, default the kind):
//!
//! | kind | fields | default |
//! |---|---|---|
//! | `walk`, `run` | `speed` m/s, `period` s (one cycle, two steps), `keys` per cycle ([`Gait`]) | walk 1.4 m/s, 1.05 s; run 3.6 m/s, 0.72 s; 24 keys |
//! | `jump` | `height` (the hips' rise, m), `distance` (forward, m), `rate` keys/s ([`JumpParams`]) | 0.4, 0, 60 |
//! | `fall_over` | `lean_degrees` (initial lean), `rate` keys/s ([`FallParams`]) | 3, 60 |
//! | `blend` | `of`: names of earlier cyclic clips, `weights` (one each, ≥ 0), `keys` ([`blend_cycles`]) | — , equal weights, 24 |
//!
//! [`Gait`]: crate::anim::humanoid::Gait
//! [`JumpParams`]: crate::anim::humanoid::JumpParams
//! [`FallParams`]: crate::anim::humanoid::FallParams
//! [`blend_cycles`]: crate::anim::blend_cycles

use super::{DescError, DescErrorReason};
use crate::anim::{blend_cycles, humanoid, Clip, JointLimit, RootMotion, Skeleton, SkinWeights};
use crate::error::RigError;
use crate::mesh::Mesh;
use serde::{Deserialize, Serialize};

/// A character: the built-in humanoid with a body of lathes, and its clips.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CharacterDescription {
    /// The lathes' resolution around each limb.
    #[serde(default = "default_segments")]
    pub segments: usize,
    /// The clips, in order.
    #[serde(default = "default_clips")]
    pub clips: Vec<ClipDescription>,
    /// Take the root's horizontal travel out of cyclic clips.
    #[serde(default)]
    pub in_place: bool,
}

impl Default for CharacterDescription {
    fn default() -> Self {
        Self { segments: default_segments(), clips: default_clips(), in_place: false }
    }
}

fn default_segments() -> usize {
    16
}

fn default_clips() -> Vec<ClipDescription> {
    vec![
        ClipDescription::Walk(GaitDescription::default()),
        ClipDescription::Run(GaitDescription::default()),
        ClipDescription::Jump { name: None, height: None, distance: None, rate: None },
        ClipDescription::FallOver { name: None, lean_degrees: None, rate: None },
        ClipDescription::Blend {
            name: "jog".into(),
            of: vec!["walk".into(), "run".into()],
            weights: None,
            keys: None,
        },
    ]
}

/// One clip of a [`CharacterDescription`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ClipDescription {
    /// A walk cycle ([`humanoid::walk`]).
    Walk(GaitDescription),
    /// A run cycle ([`humanoid::run`]).
    Run(GaitDescription),
    /// A standing jump ([`humanoid::jump`]).
    Jump {
        /// The clip's name (default `"jump"`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The hips' rise, m.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        height: Option<f32>,
        /// Forward travel, m.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        distance: Option<f32>,
        /// Keys per second.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rate: Option<f32>,
    },
    /// Falling over forwards ([`humanoid::fall_over`]).
    FallOver {
        /// The clip's name (default `"fall_over"`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Initial lean, degrees.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        lean_degrees: Option<f32>,
        /// Keys per second.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rate: Option<f32>,
    },
    /// A phase-aligned blend of earlier cyclic clips ([`blend_cycles`]).
    Blend {
        /// The clip's name.
        name: String,
        /// The names of the clips blended (listed before this one).
        of: Vec<String>,
        /// One weight per clip (default: equal).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        weights: Option<Vec<f32>>,
        /// Keys of the blended cycle.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        keys: Option<usize>,
    },
}

/// The fields of a `walk` or `run` clip; each absent field takes the
/// kind's default ([`humanoid::Gait`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitDescription {
    /// The clip's name (default: the kind).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Forward speed, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f32>,
    /// One cycle, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period: Option<f32>,
    /// Keys per cycle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub keys: Option<usize>,
}

/// A built character: skeleton, joint limits, skinned body and clips.
#[derive(Debug, Clone)]
pub struct Rig {
    /// The skeleton.
    pub skeleton: Skeleton,
    /// One limit per joint.
    pub limits: Vec<JointLimit>,
    /// The body in the rest pose.
    pub mesh: Mesh,
    /// Its skin weights.
    pub weights: SkinWeights,
    /// The clips, in the description's order.
    pub clips: Vec<Clip>,
    /// The root motion taken out of each clip (`None` when the clip kept
    /// it, or is not cyclic).
    pub root_motion: Vec<Option<RootMotion>>,
}

fn rig(field: String) -> impl FnOnce(RigError) -> DescError {
    move |e| DescError::new(field, DescErrorReason::Rig(e))
}

impl CharacterDescription {
    /// Build the character.
    ///
    /// # Errors
    /// A [`DescError`] naming the field (`segments`, `clips[2].height`,
    /// `clips[4].of[1]`) with the builder's [`RigError`], or a duplicate
    /// or unknown clip name.
    pub fn build(&self) -> Result<Rig, DescError> {
        let skeleton = humanoid::skeleton();
        let (mesh, weights) =
            humanoid::body(&skeleton, self.segments).map_err(rig("segments".into()))?;
        let mut clips: Vec<Clip> = Vec::with_capacity(self.clips.len());
        let mut cyclic: Vec<bool> = Vec::with_capacity(self.clips.len());
        let mut root_motion = Vec::with_capacity(self.clips.len());
        for (k, c) in self.clips.iter().enumerate() {
            let at = |f: &str| format!("clips[{k}]{f}");
            // The clip, whether it is cyclic, and the name the description gives it.
            let (mut clip, is_cyclic, rename) = match c {
                ClipDescription::Walk(g) | ClipDescription::Run(g) => {
                    let run = matches!(c, ClipDescription::Run(_));
                    let base = if run { humanoid::Gait::run() } else { humanoid::Gait::default() };
                    let gait = humanoid::Gait {
                        speed: g.speed.unwrap_or(base.speed),
                        period: g.period.unwrap_or(base.period),
                        keys: g.keys.unwrap_or(base.keys),
                    };
                    let clip = if run {
                        humanoid::run(&skeleton, &gait)
                    } else {
                        humanoid::walk(&skeleton, &gait)
                    }
                    .map_err(rig(at("")))?;
                    (clip, true, g.name.as_ref())
                }
                ClipDescription::Jump { name, height, distance, rate } => {
                    let d = humanoid::JumpParams::default();
                    let p = humanoid::JumpParams {
                        height: height.unwrap_or(d.height),
                        distance: distance.unwrap_or(d.distance),
                        rate: rate.unwrap_or(d.rate),
                    };
                    (humanoid::jump(&skeleton, &p).map_err(rig(at("")))?, false, name.as_ref())
                }
                ClipDescription::FallOver { name, lean_degrees, rate } => {
                    let d = humanoid::FallParams::default();
                    let p = humanoid::FallParams {
                        lean: lean_degrees.map_or(d.lean, f32::to_radians),
                        rate: rate.unwrap_or(d.rate),
                    };
                    (humanoid::fall_over(&skeleton, &p).map_err(rig(at("")))?, false, name.as_ref())
                }
                ClipDescription::Blend { name, of, weights, keys } => {
                    if let Some(w) = weights {
                        if w.len() != of.len() {
                            return Err(rig(at(".weights"))(RigError::Count {
                                field: "weights".into(),
                                expected: of.len(),
                                got: w.len(),
                            }));
                        }
                    }
                    let mut parts = Vec::with_capacity(of.len());
                    for (i, n) in of.iter().enumerate() {
                        let Some(p) = clips.iter().position(|c| &c.name == n) else {
                            return Err(DescError::new(
                                at(&format!(".of[{i}]")),
                                DescErrorReason::Value {
                                    expected: "the name of an earlier clip",
                                    value: format!("{n:?}"),
                                },
                            ));
                        };
                        if !cyclic[p] {
                            return Err(DescError::new(
                                at(&format!(".of[{i}]")),
                                DescErrorReason::Value {
                                    expected: "a cyclic clip (walk, run or a blend)",
                                    value: format!("{n:?}"),
                                },
                            ));
                        }
                        parts.push((&clips[p], weights.as_ref().map_or(1.0, |w| w[i])));
                    }
                    let clip = blend_cycles(name, &skeleton, &parts, keys.unwrap_or(24))
                        .map_err(rig(at("")))?;
                    (clip, true, None)
                }
            };
            if let Some(n) = rename {
                clip.name.clone_from(n);
            }
            if clips.iter().any(|c| c.name == clip.name) {
                return Err(DescError::new(
                    at(".name"),
                    DescErrorReason::Value {
                        expected: "a name no earlier clip has",
                        value: format!("{:?}", clip.name),
                    },
                ));
            }
            clips.push(clip);
            cyclic.push(is_cyclic);
        }
        for (clip, &is_cyclic) in clips.iter_mut().zip(&cyclic) {
            root_motion.push(if self.in_place && is_cyclic {
                Some(
                    clip.extract_root_motion(0, skeleton.len(), glam::Vec3::new(1.0, 0.0, 1.0))
                        .map_err(rig("in_place".into()))?,
                )
            } else {
                None
            });
        }
        Ok(Rig { limits: humanoid::limits(), skeleton, mesh, weights, clips, root_motion })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_character_has_five_clips() {
        let rig = CharacterDescription::default().build().unwrap();
        let names: Vec<&str> = rig.clips.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["walk", "run", "jump", "fall_over", "jog"]);
        assert!(rig.root_motion.iter().all(Option::is_none));
    }

    #[test]
    fn bad_descriptions_name_the_field() {
        let bad = |json: &str| -> String {
            match serde_json::from_str::<CharacterDescription>(json) {
                Err(e) => e.to_string(),
                Ok(d) => d.build().map(|_| ()).unwrap_err().to_string(),
            }
        };
        let e = bad(r#"{"clips": [{"kind": "walk", "speed": -1}]}"#);
        assert!(e.starts_with("clips[0]") && e.contains("speed"), "{e}");
        let e =
            bad(r#"{"clips": [{"kind": "jump"}, {"kind": "blend", "name": "x", "of": ["jump"]}]}"#);
        assert!(e.starts_with("clips[1].of[0]") && e.contains("cyclic"), "{e}");
        let e = bad(r#"{"clips": [{"kind": "blend", "name": "x", "of": ["ghost"]}]}"#);
        assert!(e.contains("ghost"), "{e}");
        let e = bad(r#"{"clips": [{"kind": "walk"}, {"kind": "walk"}]}"#);
        assert!(e.starts_with("clips[1].name"), "{e}");
        let e = bad(r#"{"clips": [{"kind": "walk", "sped": 1}]}"#);
        assert!(e.contains("sped"), "{e}");
        let e = bad(r#"{"segments": 3}"#);
        assert!(e.starts_with("segments"), "{e}");
        let e = bad(
            r#"{"clips": [{"kind": "walk"}, {"kind": "blend", "name": "b", "of": ["walk"], "weights": [1, 2]}]}"#,
        );
        assert!(e.starts_with("clips[1].weights"), "{e}");
    }

    #[test]
    fn in_place_takes_the_travel_out_and_reports_it() {
        let d: CharacterDescription =
            serde_json::from_str(r#"{"segments": 8, "clips": [{"kind": "walk"}, {"kind": "jump", "distance": 0.5}], "in_place": true}"#).unwrap();
        let rig = d.build().unwrap();
        let rm = rig.root_motion[0].unwrap();
        assert!((rm.displacement.z - 1.4 * 1.05).abs() < 1e-4);
        assert!(rig.root_motion[1].is_none());
        let again: CharacterDescription =
            serde_json::from_str(&serde_json::to_string(&d).unwrap()).unwrap();
        assert_eq!(again, d);
    }
}
