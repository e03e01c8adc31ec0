//! The registry of benchmark areas. Each area is a module with a
//! `cases(&Config) -> Result<Vec<Case>, BenchError>` function that builds
//! its inputs, checks that ours and the peer agree on them, and returns the
//! timed cases; list new areas in [`AREAS`].

use crate::harness::{BenchError, Case, Config};

pub mod anim;
pub mod collide;
pub mod curve;
pub mod ik;
pub mod ik_analytic;
pub mod ik_chains;
pub mod ragdoll;
pub mod sim;
pub mod surface;
pub mod tess;
pub mod water_grid;
pub mod water_ocean;
pub mod water_shallow;
pub mod water_waves;

/// One area of the library with its cases.
#[derive(Debug)]
pub struct Area {
    /// Short name, the prefix of its case names.
    pub name: &'static str,
    /// Builds (and checks) the area's cases for a run.
    pub build: fn(&Config) -> Result<Vec<Case>, BenchError>,
}

/// Every area, in report order.
pub const AREAS: &[Area] = &[
    Area { name: "curve", build: curve::cases },
    Area { name: "surface", build: surface::cases },
    Area { name: "collide", build: collide::cases },
    Area { name: "tess", build: tess::cases },
    Area { name: "sim", build: sim::cases },
    Area { name: "anim", build: anim::cases },
    Area { name: "ik", build: ik::cases },
    Area { name: "ik-analytic", build: ik_analytic::cases },
    Area { name: "ik-chains", build: ik_chains::cases },
    Area { name: "water-waves", build: water_waves::cases },
    Area { name: "water-grid", build: water_grid::cases },
    Area { name: "water-ocean", build: water_ocean::cases },
    Area { name: "water-shallow", build: water_shallow::cases },
    Area { name: "ragdoll", build: ragdoll::cases },
];

/// Build the cases of every area whose cases match `cfg.filter`.
///
/// # Errors
/// The first area's [`BenchError`] (a disagreement or setup failure).
pub fn build_all(cfg: &Config) -> Result<Vec<Case>, BenchError> {
    let mut all = Vec::new();
    for area in AREAS {
        let cases = (area.build)(cfg)?;
        all.extend(cases.into_iter().filter(|c| match &cfg.filter {
            Some(f) => c.name.contains(f.as_str()),
            None => true,
        }));
    }
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every case builds, its agreement check passes and each batch runs,
    /// at quick sizes; nothing is timed.
    #[test]
    fn every_case_builds_agrees_and_runs() {
        let cases = build_all(&Config::quick()).unwrap();
        assert!(cases.len() >= 2);
        let mut names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), cases.len(), "case names are unique");
        for mut c in cases {
            assert!(
                AREAS.iter().any(|a| c.name.starts_with(&format!("{}/", a.name))),
                "{}",
                c.name
            );
            assert!(c.evals > 0);
            (c.ours)();
            if let Some(p) = c.peer.as_mut() {
                (p.batch)();
            }
        }
    }
}
