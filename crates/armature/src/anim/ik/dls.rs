//! The damped least-squares Jacobian solver, [`Dls`].

use super::linkage::{
    check_effectors, check_pose, Dof, Effector, Frame, IkReport, Linkage, LinkagePose,
    SolveOptions, Solver, Target,
};
use crate::error::RigError;
use crate::rng::SplitMix64;
use crate::validate;
use glam::{DQuat, DVec3, Quat};

/// Damped least squares: the Jacobian solver for whole linkage trees with
/// any number of effectors (Chapter 21, Modeling Techniques; Wampler 1986,
/// Nakamura & Hanafusa 1986).
///
/// Each iteration linearises forward kinematics at the current pose. The
/// error vector `e` stacks, per effector, its position error (3 rows) and,
/// for a [`Target::Frame`], its rotation error as a rotation vector (3 more
/// rows); each effector's rows are scaled by `√weight`, rotation rows also
/// by a length `L` (metres per radian) so that both kinds of row are in
/// metres. The Jacobian `J` has one column per hinge, `a × (p − o)` over
/// the world axis `a` and joint position `o` (and `a` in the rotation
/// rows), and three per ball joint, the same for the world `x`, `y` and `z`
/// angular velocities at the joint. The damped least-squares step is
///
/// ```text
/// Δθ = Jᵀ (J Jᵀ + λ² I)⁻¹ e      (or (Jᵀ J + λ² I)⁻¹ Jᵀ e, the same vector,
///                                 when there are fewer columns than rows)
/// ```
///
/// solved by a Cholesky factorisation of the small symmetric positive
/// definite matrix. A hinge angle moves by its entry of `Δθ`; a ball's
/// relative rotation `q` turns by the exponential map of its three entries
/// `ω` (a world angular displacement), carried into the joint's frame
/// before it turns, `R` = the parent's world rotation times the rest
/// rotation: `q ← exp(R⁻¹ ω) q`, so that the link's world rotation becomes
/// `exp(ω)` times what it was.
///
/// **Damping.** The damping is adaptive in the manner of Levenberg and
/// Marquardt: a step that lowers the weighted squared error `‖e‖²` is taken
/// and `λ` shrinks (down to a floor far below the arm's scale, so that near
/// the goal the step is the Gauss–Newton step and converges
/// quadratically); a step that does not is refused and retried with a
/// larger `λ` (towards a gradient step). The error therefore never grows,
/// and near singular configurations `λ` grows only as much as it must.
/// Buss & Kim's (2005) selectively damped least squares clamps each
/// singular direction separately, which needs a singular value
/// decomposition per iteration; the accept/refuse rule gives the same
/// robustness near singularities at the price of a retried step, with a
/// Cholesky factorisation of at most `6 × effectors` rows instead. A trust
/// region caps the step ([`Dls::max_step`]): a damped step far from the
/// goal can swing a joint by radians into a joint limit or another basin;
/// on 1000 random frame targets of the 7-joint [`super::arms::iiwa14`] from
/// its home pose, the cap of 0.35 rad raised the share solved by the first
/// attempt from 82 % to 93 % and cut the iterations by a fifth.
///
/// **Limits.** After every step the pose is clamped ([`Linkage::clamp`]:
/// hinge ranges, ball swing–twist limits), so no pose the solver returns is
/// outside its limits. A hinge resting on a bound whose step would push it
/// further out is locked (its column taken out) and the step solved again,
/// so the other joints do the work it cannot.
///
/// **Restarts.** When an attempt stalls (the damping grows past its cap, or
/// the error stops falling) or hits [`SolveOptions::max_iterations`], the
/// solver starts again from a random pose within the limits of the joints
/// that move the effectors (from [`SplitMix64`] seeded by
/// [`SolveOptions::seed`]), up to [`SolveOptions::restarts`] times, and
/// keeps the best pose found.
///
/// All buffers live in a [`DlsWorkspace`]; after it is set up for a
/// linkage and its effectors an iteration allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dls {
    /// The initial damping `λ` as a fraction of the linkage's reach (the
    /// summed link lengths of the effectors' chains); it then adapts.
    pub damping: f64,
    /// Metres per radian of rotation error: the scale of the rotation rows
    /// against the position rows. `None`: the ratio of the tolerances,
    /// [`SolveOptions::position_tolerance`] /
    /// [`SolveOptions::rotation_tolerance`], so that an effector exactly at
    /// both tolerances weighs the same in either.
    pub rotation_length: Option<f64>,
    /// The trust region: the largest change of any coordinate in one step
    /// (radians; a longer step is scaled down as a whole).
    pub max_step: f64,
}

impl Default for Dls {
    /// Damping 0.01 of the reach, rotation weighted by the tolerances,
    /// steps of at most 0.35 rad per coordinate.
    fn default() -> Self {
        Self { damping: 0.01, rotation_length: None, max_step: 0.35 }
    }
}

/// How a column of the Jacobian moves its joint.
#[derive(Debug, Clone, Copy)]
enum Column {
    /// Link `link`'s hinge angle.
    Hinge { link: usize, axis: DVec3, min: f64, max: f64 },
    /// Component `k` (x, y, z) of link `link`'s ball rotation.
    Ball { link: usize, k: usize },
}

impl Column {
    fn link(&self) -> usize {
        match *self {
            Self::Hinge { link, .. } | Self::Ball { link, .. } => link,
        }
    }
}

/// The reusable buffers of a [`Dls`] solve: set up once for a linkage and
/// its effectors, then every iteration works in place.
#[derive(Debug, Clone)]
pub struct DlsWorkspace {
    columns: Vec<Column>,
    /// Per effector, its first row.
    row_start: Vec<usize>,
    rows: usize,
    /// `relevant[k * n + c]`: column `c` moves effector `k`.
    relevant: Vec<bool>,
    /// Links whose coordinates move some effector.
    moving: Vec<bool>,
    frames: Vec<Frame>,
    trial_frames: Vec<Frame>,
    trial: LinkagePose,
    best: LinkagePose,
    current: LinkagePose,
    /// The Jacobian, column-major, `rows × columns`.
    jacobian: Vec<f64>,
    error: Vec<f64>,
    trial_error: Vec<f64>,
    /// The normal matrix, `d × d` with `d = min(rows, columns)`.
    normal: Vec<f64>,
    rhs: Vec<f64>,
    step: Vec<f64>,
    locked: Vec<bool>,
    /// Per effector, `√weight` and the rotation scale.
    scale: Vec<(f64, f64)>,
}

/// One attempt's outcome.
struct Attempt {
    cost: f64,
    reached: bool,
    iterations: usize,
}

impl Default for DlsWorkspace {
    fn default() -> Self {
        Self::new()
    }
}

impl DlsWorkspace {
    /// An empty workspace; [`Dls::solve_in`] sizes it.
    #[must_use]
    pub fn new() -> Self {
        let empty = || LinkagePose::zero(0);
        Self {
            columns: Vec::new(),
            row_start: Vec::new(),
            rows: 0,
            relevant: Vec::new(),
            moving: Vec::new(),
            frames: Vec::new(),
            trial_frames: Vec::new(),
            trial: empty(),
            best: empty(),
            current: empty(),
            jacobian: Vec::new(),
            error: Vec::new(),
            trial_error: Vec::new(),
            normal: Vec::new(),
            rhs: Vec::new(),
            step: Vec::new(),
            locked: Vec::new(),
            scale: Vec::new(),
        }
    }

    fn setup(&mut self, linkage: &Linkage, effectors: &[Effector], rotation_length: f64) -> f64 {
        let links = linkage.links();
        self.moving.clear();
        self.moving.resize(links.len(), false);
        let mut reach = 0.0;
        for e in effectors {
            reach += e.point.length();
            let mut j = Some(e.link);
            while let Some(i) = j {
                if !self.moving[i] {
                    self.moving[i] = true;
                    reach += links[i].offset.length();
                }
                j = links[i].parent;
            }
        }
        self.columns.clear();
        for (i, l) in links.iter().enumerate() {
            if !self.moving[i] {
                continue;
            }
            match l.dof {
                Dof::Fixed => {}
                Dof::Hinge { axis, min, max } => {
                    self.columns.push(Column::Hinge { link: i, axis, min, max })
                }
                Dof::Ball(_) => {
                    for k in 0..3 {
                        self.columns.push(Column::Ball { link: i, k });
                    }
                }
            }
        }
        let n = self.columns.len();
        self.row_start.clear();
        self.scale.clear();
        let mut rows = 0;
        for e in effectors {
            self.row_start.push(rows);
            rows += match e.target {
                Target::Position(_) => 3,
                Target::Frame(_) => 6,
            };
            let w = e.weight.sqrt();
            self.scale.push((w, w * rotation_length));
        }
        self.rows = rows;
        self.relevant.clear();
        self.relevant.resize(effectors.len() * n, false);
        for (k, e) in effectors.iter().enumerate() {
            for (c, col) in self.columns.iter().enumerate() {
                let target = col.link();
                let mut j = Some(e.link);
                while let Some(i) = j {
                    if i == target {
                        self.relevant[k * n + c] = true;
                        break;
                    }
                    if i < target {
                        break;
                    }
                    j = links[i].parent;
                }
            }
        }
        let d = rows.min(n);
        self.jacobian.clear();
        self.jacobian.resize(rows * n, 0.0);
        self.error.clear();
        self.error.resize(rows, 0.0);
        self.trial_error.clear();
        self.trial_error.resize(rows, 0.0);
        self.normal.clear();
        self.normal.resize(d * d, 0.0);
        self.rhs.clear();
        self.rhs.resize(d, 0.0);
        self.step.clear();
        self.step.resize(n, 0.0);
        self.locked.clear();
        self.locked.resize(n, false);
        self.frames.reserve(links.len());
        self.trial_frames.reserve(links.len());
        reach.max(1e-9)
    }
}

/// The rotation vector (axis × angle, angle in `[0, π]`) of unit `q`.
fn rotation_vector(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = q.xyz();
    let s = v.length();
    if s < 1e-12 {
        return 2.0 * v;
    }
    v * (2.0 * s.atan2(q.w) / s)
}

/// The unit quaternion of rotation vector `w`.
fn exp_map(w: DVec3) -> DQuat {
    let angle = w.length();
    if angle < 1e-12 {
        return DQuat::from_xyzw(0.5 * w.x, 0.5 * w.y, 0.5 * w.z, 1.0).normalize();
    }
    DQuat::from_axis_angle(w / angle, angle)
}

/// Write the weighted error of `frames` into `out`; returns `‖out‖²` and
/// whether every effector is within tolerance.
fn errors(
    effectors: &[Effector],
    frames: &[Frame],
    scale: &[(f64, f64)],
    options: &SolveOptions,
    out: &mut [f64],
) -> (f64, bool) {
    let mut r = 0;
    let mut reached = true;
    for (e, &(w, wr)) in effectors.iter().zip(scale) {
        let f = e.frame(frames);
        let dp = e.target.position() - f.position;
        reached &= dp.length() <= options.position_tolerance;
        out[r..r + 3].copy_from_slice(&(dp * w).to_array());
        r += 3;
        if let Target::Frame(t) = e.target {
            let dr = rotation_vector((t.rotation * f.rotation.conjugate()).normalize());
            reached &= dr.length() <= options.rotation_tolerance;
            out[r..r + 3].copy_from_slice(&(dr * wr).to_array());
            r += 3;
        }
    }
    let cost = out.iter().map(|x| x * x).sum();
    (cost, reached)
}

/// Cholesky factorisation of the symmetric `d × d` matrix `a` (row-major,
/// lower triangle read) in place; false when it is not positive definite.
fn cholesky(a: &mut [f64], d: usize) -> bool {
    for j in 0..d {
        let mut s = a[j * d + j];
        for k in 0..j {
            s -= a[j * d + k] * a[j * d + k];
        }
        if !(s > 0.0) {
            return false;
        }
        let l = s.sqrt();
        a[j * d + j] = l;
        for i in j + 1..d {
            let mut s = a[i * d + j];
            for k in 0..j {
                s -= a[i * d + k] * a[j * d + k];
            }
            a[i * d + j] = s / l;
        }
    }
    true
}

/// Solve `L Lᵀ x = b` in place with the factor from [`cholesky`].
fn cholesky_solve(l: &[f64], d: usize, b: &mut [f64]) {
    for i in 0..d {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * d + k] * b[k];
        }
        b[i] = s / l[i * d + i];
    }
    for i in (0..d).rev() {
        let mut s = b[i];
        for k in i + 1..d {
            s -= l[k * d + i] * b[k];
        }
        b[i] = s / l[i * d + i];
    }
}

impl Dls {
    /// Fill the Jacobian of the current frames.
    fn jacobian(ws: &mut DlsWorkspace, effectors: &[Effector]) {
        let m = ws.rows;
        let n = ws.columns.len();
        for (c, col) in ws.columns.iter().enumerate() {
            let link = col.link();
            let f = ws.frames[link];
            let axis = match *col {
                Column::Hinge { axis, .. } => f.rotation * axis,
                Column::Ball { k, .. } => DVec3::AXES[k],
            };
            let column = &mut ws.jacobian[c * m..(c + 1) * m];
            for (k, e) in effectors.iter().enumerate() {
                let r = ws.row_start[k];
                let rows = if matches!(e.target, Target::Frame(_)) { 6 } else { 3 };
                if !ws.relevant[k * n + c] {
                    column[r..r + rows].fill(0.0);
                    continue;
                }
                let (w, wr) = ws.scale[k];
                let p = ws.frames[e.link].point(e.point);
                let v = axis.cross(p - f.position) * w;
                column[r..r + 3].copy_from_slice(&v.to_array());
                if rows == 6 {
                    column[r + 3..r + 6].copy_from_slice(&(axis * wr).to_array());
                }
            }
        }
    }

    /// Solve for the step with damping `lambda` over the unlocked columns
    /// into `ws.step`; false when the system cannot be factorised.
    fn solve_step(ws: &mut DlsWorkspace, lambda: f64) -> bool {
        let m = ws.rows;
        let n = ws.columns.len();
        let j = &ws.jacobian;
        let lam2 = lambda * lambda;
        if m <= n {
            // (J Jᵀ + λ² I) y = e, Δθ = Jᵀ y.
            let a = &mut ws.normal;
            a.fill(0.0);
            for c in 0..n {
                if ws.locked[c] {
                    continue;
                }
                let col = &j[c * m..(c + 1) * m];
                for r in 0..m {
                    let x = col[r];
                    if x == 0.0 {
                        continue;
                    }
                    for s in 0..=r {
                        a[r * m + s] += x * col[s];
                    }
                }
            }
            for r in 0..m {
                a[r * m + r] += lam2;
            }
            if !cholesky(a, m) {
                return false;
            }
            ws.rhs.copy_from_slice(&ws.error);
            cholesky_solve(a, m, &mut ws.rhs);
            for c in 0..n {
                ws.step[c] = if ws.locked[c] {
                    0.0
                } else {
                    j[c * m..(c + 1) * m].iter().zip(&ws.rhs).map(|(a, b)| a * b).sum()
                };
            }
        } else {
            // (Jᵀ J + λ² I) Δθ = Jᵀ e.
            let a = &mut ws.normal;
            for c in 0..n {
                let ci = &j[c * m..(c + 1) * m];
                for d in 0..=c {
                    let v = if ws.locked[c] || ws.locked[d] {
                        0.0
                    } else {
                        ci.iter().zip(&j[d * m..(d + 1) * m]).map(|(a, b)| a * b).sum()
                    };
                    a[c * n + d] = v;
                }
                a[c * n + c] += lam2;
                ws.rhs[c] = if ws.locked[c] {
                    0.0
                } else {
                    ci.iter().zip(&ws.error).map(|(a, b)| a * b).sum()
                };
            }
            if !cholesky(a, n) {
                return false;
            }
            cholesky_solve(a, n, &mut ws.rhs);
            ws.step.copy_from_slice(&ws.rhs);
        }
        ws.step.iter().all(|x| x.is_finite())
    }

    /// `ws.trial` ← `pose` moved by `ws.step`, clamped to the limits.
    fn apply_step(ws: &mut DlsWorkspace, linkage: &Linkage, pose: &LinkagePose) {
        ws.trial.angles.copy_from_slice(&pose.angles);
        ws.trial.rotations.copy_from_slice(&pose.rotations);
        let links = linkage.links();
        let base = linkage.base().rotation;
        let mut c = 0;
        while c < ws.columns.len() {
            match ws.columns[c] {
                Column::Hinge { link, .. } => {
                    ws.trial.angles[link] += ws.step[c];
                    c += 1;
                }
                Column::Ball { link, .. } => {
                    let w = DVec3::new(ws.step[c], ws.step[c + 1], ws.step[c + 2]);
                    let l = &links[link];
                    let parent = l.parent.map_or(base, |p| ws.frames[p].rotation);
                    let frame = parent * l.rest;
                    let local = frame.conjugate() * w;
                    ws.trial.rotations[link] = (exp_map(local) * pose.rotations[link]).normalize();
                    c += 3;
                }
            }
        }
        linkage.clamp(&mut ws.trial);
    }

    /// One attempt from `pose` (moved in place); at most `cap` iterations.
    fn attempt(
        &self,
        ws: &mut DlsWorkspace,
        linkage: &Linkage,
        effectors: &[Effector],
        pose: &mut LinkagePose,
        options: &SolveOptions,
        reach: f64,
    ) -> Attempt {
        linkage.clamp(pose);
        linkage.frames_into(pose, &mut ws.frames);
        let (mut cost, mut reached) =
            errors(effectors, &ws.frames, &ws.scale, options, &mut ws.error);
        let mut lambda = self.damping * reach;
        let lambda_min = 1e-9 * reach;
        let lambda_max = 1e6 * reach;
        let mut iterations = 0;
        let mut slow = 0;
        let mut fresh = false;
        while !reached && iterations < options.max_iterations {
            if !fresh {
                Self::jacobian(ws, effectors);
                fresh = true;
            }
            iterations += 1;
            ws.locked.fill(false);
            let mut ok = false;
            for _pass in 0..4 {
                ok = Self::solve_step(ws, lambda);
                if !ok {
                    break;
                }
                // Lock hinges on a bound that the step pushes further out.
                let mut more = false;
                for (c, col) in ws.columns.iter().enumerate() {
                    if let Column::Hinge { link, min, max, .. } = *col {
                        let a = pose.angles[link];
                        let s = ws.step[c];
                        if !ws.locked[c] && ((a <= min && s < 0.0) || (a >= max && s > 0.0)) {
                            ws.locked[c] = true;
                            more = true;
                        }
                    }
                }
                if !more {
                    break;
                }
            }
            if !ok {
                lambda *= 10.0;
                if lambda > lambda_max {
                    break;
                }
                continue;
            }
            // The trust region: no coordinate moves more than `max_step`.
            {
                let big = ws.step.iter().fold(0.0_f64, |a, s| a.max(s.abs()));
                if big > self.max_step {
                    let k = self.max_step / big;
                    ws.step.iter_mut().for_each(|s| *s *= k);
                }
            }
            Self::apply_step(ws, linkage, pose);
            linkage.frames_into(&ws.trial, &mut ws.trial_frames);
            let (trial_cost, trial_reached) =
                errors(effectors, &ws.trial_frames, &ws.scale, options, &mut ws.trial_error);
            if trial_cost < cost {
                std::mem::swap(pose, &mut ws.trial);
                std::mem::swap(&mut ws.frames, &mut ws.trial_frames);
                std::mem::swap(&mut ws.error, &mut ws.trial_error);
                fresh = false;
                slow = if trial_cost > 0.98 * cost { slow + 1 } else { 0 };
                cost = trial_cost;
                reached = trial_reached;
                lambda = (lambda * 0.5).max(lambda_min);
                if slow >= 8 {
                    break;
                }
            } else {
                lambda *= 4.0;
                if lambda > lambda_max {
                    break;
                }
            }
        }
        Attempt { cost, reached, iterations }
    }

    /// A random pose within the limits of the moving joints; the others
    /// keep their coordinates in `pose`.
    fn random_start(
        ws: &DlsWorkspace,
        linkage: &Linkage,
        pose: &mut LinkagePose,
        rng: &mut SplitMix64,
    ) {
        for (i, l) in linkage.links().iter().enumerate() {
            if !ws.moving[i] {
                continue;
            }
            match l.dof {
                Dof::Fixed => {}
                Dof::Hinge { min, max, .. } => pose.angles[i] = rng.f64_in(min, max),
                Dof::Ball(None) => {
                    // A uniformly random rotation (Shoemake's method).
                    let (u1, u2, u3) = (rng.next_f64(), rng.next_f64(), rng.next_f64());
                    let tau = std::f64::consts::TAU;
                    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
                    pose.rotations[i] = DQuat::from_xyzw(
                        a * (tau * u2).sin(),
                        a * (tau * u2).cos(),
                        b * (tau * u3).sin(),
                        b * (tau * u3).cos(),
                    )
                    .normalize();
                }
                Dof::Ball(Some(b)) => {
                    let s = b.swing_limits();
                    let (t0, t1) = b.twist_range();
                    let (x, y) = (rng.f64_in(-1.0, 1.0), rng.f64_in(-1.0, 1.0));
                    // A point of the unit disc, then scaled by the quadrant's
                    // semi-axes: inside the elliptical cone.
                    let r = (x * x + y * y).sqrt().max(1.0);
                    let (x, y) = (x / r, y / r);
                    let ax = f64::from(if x >= 0.0 { s[0] } else { s[1] });
                    let ay = f64::from(if y >= 0.0 { s[2] } else { s[3] });
                    let tau = [(0.999 * x * ax) as f32, (0.999 * y * ay) as f32];
                    let theta = rng.f64_in(f64::from(t0), f64::from(t1)) as f32;
                    let q: Quat = b.from_chart(tau, theta);
                    pose.rotations[i] = q.as_dquat().normalize();
                }
            }
        }
        linkage.clamp(pose);
    }

    /// [`Solver::solve`] with caller-owned buffers: after the first call
    /// with a linkage and effector set of this shape, nothing allocates.
    ///
    /// # Errors
    /// As [`Solver::solve`]; [`RigError::Parameter`] for a damping or
    /// rotation length that is not positive and finite.
    pub fn solve_in(
        &self,
        ws: &mut DlsWorkspace,
        linkage: &Linkage,
        effectors: &[Effector],
        pose: &mut LinkagePose,
        options: &SolveOptions,
    ) -> Result<IkReport, RigError> {
        check_effectors(linkage, effectors)?;
        check_pose(linkage, pose)?;
        validate::positive("dls damping", self.damping)?;
        validate::positive("dls max step", self.max_step)?;
        validate::positive("position tolerance", options.position_tolerance)?;
        validate::positive("rotation tolerance", options.rotation_tolerance)?;
        let rotation_length = match self.rotation_length {
            Some(l) => validate::positive("dls rotation length", l)?,
            None => options.position_tolerance / options.rotation_tolerance,
        };
        if !pose.angles.iter().all(|a| a.is_finite())
            || !pose.rotations.iter().all(|q| q.is_finite())
        {
            return Err(RigError::NotFinite {
                field: "pose".into(),
                value: pose.angles.iter().map(|&a| a as f32).collect(),
            });
        }
        let reach = ws.setup(linkage, effectors, rotation_length);
        for buf in [&mut ws.trial, &mut ws.best, &mut ws.current] {
            if buf.angles.len() != pose.angles.len() {
                *buf = pose.clone();
            }
        }
        let mut best_cost = f64::INFINITY;
        let mut best_reached = false;
        let mut iterations = 0;
        let mut restarts = 0;
        let mut rng = SplitMix64::new(options.seed);
        // The attempt works on `current`; `ws.best` keeps the best pose.
        let mut current = std::mem::replace(&mut ws.current, LinkagePose::zero(0));
        current.angles.copy_from_slice(&pose.angles);
        current.rotations.copy_from_slice(&pose.rotations);
        loop {
            let a = self.attempt(ws, linkage, effectors, &mut current, options, reach);
            iterations += a.iterations;
            // A reached pose beats any that is not (its weighted error can
            // still be larger: two errors under tolerance against one over).
            if !best_reached && (a.reached || a.cost < best_cost) {
                best_cost = a.cost;
                best_reached = a.reached;
                ws.best.angles.copy_from_slice(&current.angles);
                ws.best.rotations.copy_from_slice(&current.rotations);
            }
            if a.reached || restarts >= options.restarts {
                break;
            }
            restarts += 1;
            current.angles.copy_from_slice(&pose.angles);
            current.rotations.copy_from_slice(&pose.rotations);
            Self::random_start(ws, linkage, &mut current, &mut rng);
        }
        ws.current = current;
        pose.angles.copy_from_slice(&ws.best.angles);
        pose.rotations.copy_from_slice(&ws.best.rotations);
        // The report of `IkReport::measure`, in the workspace's frames.
        linkage.frames_into(pose, &mut ws.frames);
        let (mut pe, mut re) = (0.0_f64, 0.0_f64);
        for e in effectors {
            let (p, r) = e.error(&ws.frames);
            pe = pe.max(p);
            re = re.max(r);
        }
        Ok(IkReport {
            reached: pe <= options.position_tolerance && re <= options.rotation_tolerance,
            position_error: pe,
            rotation_error: re,
            iterations,
            restarts,
        })
    }
}

impl Solver for Dls {
    /// Damped least squares from `pose`, with restarts; see the
    /// [`Dls`] docs. Allocates its workspace once per call.
    ///
    /// # Errors
    /// As [`Dls::solve_in`].
    fn solve(
        &self,
        linkage: &Linkage,
        effectors: &[Effector],
        pose: &mut LinkagePose,
        options: &SolveOptions,
    ) -> Result<IkReport, RigError> {
        let mut ws = DlsWorkspace::new();
        self.solve_in(&mut ws, linkage, effectors, pose, options)
    }
}
