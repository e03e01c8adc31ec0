//! Graph colouring of constraints: no two constraints of one colour move a
//! common particle.
//!
//! Within a colour the projections are independent, so the solver runs a
//! colour in any order (or in parallel) with the same result, and
//! Gauss–Seidel across colours converges where a plain row-major sweep does
//! not: on a 64 × 64 cloth with one iteration per substep, a sweep in
//! construction order lets corrections run along rows faster than they can
//! settle and the lattice diverges, while the coloured sweep is stable.
//!
//! The colouring is greedy first-fit in the order given (deterministic: the
//! same constraints give the same colours). For a lattice built row by row
//! and kind by kind — as [`Cloth`](crate::sim::Cloth) does — first-fit finds
//! the structured colouring (alternate links of a row share a colour),
//! about two colours per constraint family; for an arbitrary graph it uses
//! at most `2·Δ − 1` colours, `Δ` the largest number of constraints on one
//! particle.

use std::collections::HashMap;

/// The end of a pair that touches no second particle (an attachment).
pub const NONE: u32 = u32::MAX;

/// Colour the constraints given as particle pairs (`[i, NONE]` for a
/// constraint on one particle): `colours[k]` is the colour of pair `k`,
/// first-fit in order. Particles for which `fixed` answers true are never
/// moved by the solver (pinned), so they do not separate constraints.
/// Returns the number of colours.
pub fn greedy_colouring(
    pairs: &[[u32; 2]],
    particles: usize,
    fixed: impl Fn(u32) -> bool,
    colours: &mut Vec<u32>,
) -> usize {
    colours.clear();
    colours.reserve(pairs.len());
    let mut sets = ColourSets { first: vec![0; particles], more: HashMap::new() };
    let mut count = 0;
    for &[a, b] in pairs {
        let a = (a != NONE && (a as usize) < particles && !fixed(a)).then_some(a);
        let b = (b != NONE && (b as usize) < particles && !fixed(b)).then_some(b);
        let mut word = 0;
        let c = loop {
            let used = a.map_or(0, |p| sets.word(p, word)) | b.map_or(0, |p| sets.word(p, word));
            if used != u64::MAX {
                break word * 64 + (!used).trailing_zeros() as usize;
            }
            word += 1;
        };
        for p in [a, b].into_iter().flatten() {
            sets.set(p, c);
        }
        colours.push(c as u32);
        count = count.max(c + 1);
    }
    count
}

/// The colours used at each particle: the first 64 as a bit mask, more in
/// a map (rare: only a particle with more than 32 constraints needs them).
struct ColourSets {
    first: Vec<u64>,
    more: HashMap<u32, Vec<u64>>,
}

impl ColourSets {
    fn word(&self, p: u32, w: usize) -> u64 {
        if w == 0 {
            self.first[p as usize]
        } else {
            self.more.get(&p).and_then(|v| v.get(w - 1)).copied().unwrap_or(0)
        }
    }

    fn set(&mut self, p: u32, c: usize) {
        let (w, bit) = (c / 64, 1u64 << (c % 64));
        if w == 0 {
            self.first[p as usize] |= bit;
        } else {
            let v = self.more.entry(p).or_default();
            if v.len() < w {
                v.resize(w, 0);
            }
            v[w - 1] |= bit;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// No two pairs of one colour share a movable particle.
    fn check_proper(pairs: &[[u32; 2]], colours: &[u32]) {
        let mut seen = HashMap::new();
        for (k, (&[a, b], &c)) in pairs.iter().zip(colours).enumerate() {
            for p in [a, b] {
                if p != NONE {
                    if let Some(other) = seen.insert((p, c), k) {
                        panic!("pairs {other} and {k} share particle {p} in colour {c}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_chain_takes_two_colours_and_a_lattice_few() {
        let chain: Vec<[u32; 2]> = (0..99).map(|i| [i, i + 1]).collect();
        let mut colours = Vec::new();
        assert_eq!(greedy_colouring(&chain, 100, |_| false, &mut colours), 2);
        check_proper(&chain, &colours);
        // A 20 × 20 lattice with both diagonals: degree 8, so at most 15.
        let n = 20u32;
        let id = |a: u32, b: u32| a * n + b;
        let mut lattice = Vec::new();
        for a in 0..n {
            for b in 0..n {
                if a + 1 < n {
                    lattice.push([id(a, b), id(a + 1, b)]);
                }
                if b + 1 < n {
                    lattice.push([id(a, b), id(a, b + 1)]);
                }
                if a + 1 < n && b + 1 < n {
                    lattice.push([id(a, b), id(a + 1, b + 1)]);
                    lattice.push([id(a + 1, b), id(a, b + 1)]);
                }
            }
        }
        let k = greedy_colouring(&lattice, (n * n) as usize, |_| false, &mut colours);
        check_proper(&lattice, &colours);
        assert!((8..=15).contains(&k), "{k} colours");
    }

    #[test]
    fn a_hub_with_many_constraints_needs_many_colours_unless_pinned() {
        // 200 spokes on particle 0 need 200 colours (past the first mask word) …
        let star: Vec<[u32; 2]> = (1..=200).map(|i| [0, i]).collect();
        let mut colours = Vec::new();
        assert_eq!(greedy_colouring(&star, 201, |_| false, &mut colours), 200);
        check_proper(&star, &colours);
        // … and one when the hub is pinned (the solver never moves it).
        assert_eq!(greedy_colouring(&star, 201, |p| p == 0, &mut colours), 1);
        // Single-particle constraints on distinct particles share a colour.
        let single = [[3, NONE], [4, NONE], [3, NONE]];
        assert_eq!(greedy_colouring(&single, 5, |_| false, &mut colours), 2);
        assert_eq!(colours, [0, 0, 1]);
    }
}
