//! Muscle paths as OpenSim 4.6's `GeometryPath` computes them: active path points
//! (conditional points by their coordinate range), then the wrap objects applied by
//! `applyWrapObjects` (each wrap tried on every segment of its range, a crossing
//! segment wraps at once, otherwise the wrap with the least length increase; up to
//! eight passes when a path has several wraps, until the length changes by less
//! than 0.5 mm), then the length
//!
//! L = sum of straight segments + sum of surface lengths between tangent points.
//!
//! The moment arm about the elbow is computed as OpenSim's `MomentArmSolver` does: a
//! unit tension along the path applied as point forces (each segment joining two
//! different bodies pulls both ends toward each other), mapped to the elbow's
//! generalized force:
//!
//! r = s sum_{i on forearm} f_i . (a_G x (p_i - O)),  f_i = sum of unit vectors from p_i
//! to its neighbours on other bodies,
//!
//! which equals -dL/dtheta for straight paths and where OpenSim refines the tangent
//! points (paths with several wraps); over a single wrap OpenSim keeps approximate
//! tangent points and the two differ by up to 1e-4 m (reproduced). The lengthening speed
//! is L' = -r theta' (OpenSim sums the relative point speeds along each segment; the
//! wrap points are fixed on the humerus).
//!
//! Everything is computed into fixed-size buffers: no allocation per evaluation.

use crate::body::{Forearm, Kinematics};
use crate::error::Error;
use crate::geom::{Transform, Vec3};
use crate::osim::{MuscleData, WrapMethod};
use crate::wrap::{PlacedWrap, WrapAction, WrapResult};

/// Most entries (path points + 2 per wrap) a path may hold.
pub const MAX_PATH: usize = 32;
/// Most wraps per path.
pub const MAX_WRAPS: usize = 4;
/// Most path points (before wrapping) per path.
pub const MAX_POINTS: usize = 16;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Entry {
    /// Path point by index into the muscle's points.
    Point(u8),
    /// Tangent point 1 or 2 of the path's wrap k.
    Wrap(u8, u8),
}

#[derive(Debug, Clone)]
enum Activity {
    Always,
    /// Active iff theta (the elbow) is in [lo, hi].
    Elbow(f64, f64),
    /// Inactive for good (conditional on a held coordinate outside its range).
    Never,
}

#[derive(Debug, Clone)]
struct PointDef {
    /// Location in ground for fixed bodies, in the forearm frame for moving ones.
    loc: Vec3,
    moving: bool,
    activity: Activity,
}

#[derive(Debug, Clone)]
struct WrapDef {
    /// Index into the model's placed wrap objects.
    object: usize,
    method: WrapMethod,
    range: [i32; 2],
}

/// Geometry of one muscle path.
#[derive(Debug, Clone)]
pub struct MusclePath {
    /// Muscle name.
    pub name: String,
    points: Vec<PointDef>,
    wraps: Vec<WrapDef>,
    /// Memo of wraps of segments joining two fixed path points, which do not depend
    /// on theta: index [wrap][i][j] for points i, j.
    fixed_memo: Vec<Option<(WrapAction, Option<WrapResult>)>>,
    /// Distances between fixed path points i, j (index i * np + j).
    fixed_len: Vec<f64>,
    /// Set when every point is always active and there is at most one wrap: the path is
    /// then evaluated by [`MusclePath::eval_simple`], see there.
    simple: Option<Simple>,
}

/// What [`MusclePath::eval_simple`] needs beyond the path's data.
#[derive(Debug, Clone, Copy)]
struct Simple {
    /// The wrap's segments are (j, j + 1) for j in `first..last` (point indices; `first`
    /// is where the search starts, before [`Simple::next`]).
    last: usize,
    /// Index of the first point on the forearm (the number of points if none): points
    /// before it are fixed, so is everything computed from them alone.
    m0: usize,
    /// prefix_len[j]: the path length from point 0 to point j for j < m0, summed as the
    /// evaluation sums it (same terms, same order).
    prefix_len: [f64; MAX_POINTS],
    /// The wrap search's state after the fixed segments before `next` (see
    /// [`consider_wrap`]): chosen wrap, least length increase, search over.
    wrap: Option<(usize, WrapResult)>,
    min_change: f64,
    done: bool,
    /// First segment the evaluation still has to try (`first` before the precomputed
    /// fixed segments).
    next: usize,
}

/// One step of `applyWrapObjects`' search over a wrap's segments: the segment a1-a2
/// ending at point (entry) `pt2` gave `action`, `res`; a crossing segment wraps at once
/// (returns true: the search is over), otherwise the wrap with the least length increase
/// is kept.
fn consider_wrap(
    action: WrapAction,
    res: Option<WrapResult>,
    a1: &Vec3,
    a2: &Vec3,
    pt2: usize,
    wrap: &mut Option<(usize, WrapResult)>,
    min_change: &mut f64,
) -> bool {
    match (action, res) {
        (WrapAction::Mandatory, Some(r)) => {
            *wrap = Some((pt2, r));
            true
        }
        (WrapAction::Wrapped, Some(r)) => {
            let change = (a1 - r.r1).norm() + r.wrap_length + (a2 - r.r2).norm() - (a1 - a2).norm();
            if change < *min_change {
                *wrap = Some((pt2, r));
                *min_change = change;
            }
            false
        }
        _ => false,
    }
}

/// Length and moment arm of one path at one angle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathState {
    /// Musculotendon length L (m).
    pub length: f64,
    /// Moment arm r about the elbow (m), OpenSim's sign: positive flexes.
    pub moment_arm: f64,
}

/// Wrap results shared between the paths of one evaluation: muscles with the same
/// end points on the same wrap object (TRIlat and TRImed over TRI) compute it once.
#[derive(Debug, Clone, Copy)]
pub struct WrapCache {
    n: usize,
    e: [(usize, bool, Vec3, Vec3, WrapAction, Option<WrapResult>); 8],
}

impl Default for WrapCache {
    fn default() -> Self {
        WrapCache {
            n: 0,
            e: [(
                usize::MAX,
                false,
                Vec3::zeros(),
                Vec3::zeros(),
                WrapAction::NoWrap,
                None,
            ); 8],
        }
    }
}

impl WrapCache {
    fn get(
        &mut self,
        object: usize,
        single: bool,
        a1: &Vec3,
        a2: &Vec3,
        f: impl FnOnce() -> (WrapAction, Option<WrapResult>),
    ) -> (WrapAction, Option<WrapResult>) {
        let n = self.n.min(self.e.len());
        if let Some(x) = self.e[..n]
            .iter()
            .find(|x| x.0 == object && x.1 == single && x.2 == *a1 && x.3 == *a2)
        {
            return (x.4, x.5);
        }
        let r = f();
        self.e[self.n % 8] = (object, single, *a1, *a2, r.0, r.1);
        self.n += 1;
        r
    }
}

struct Buf {
    n: usize,
    e: [Entry; MAX_PATH],
}

impl Buf {
    fn remove(&mut self, i: usize) {
        for k in i..self.n - 1 {
            self.e[k] = self.e[k + 1];
        }
        self.n -= 1;
    }
    fn insert(&mut self, i: usize, x: Entry) {
        for k in (i..self.n).rev() {
            self.e[k + 1] = self.e[k];
        }
        self.e[i] = x;
        self.n += 1;
    }
    fn remove_wrap(&mut self, k: u8) {
        if let Some(j) = (0..self.n).find(|&j| self.e[j] == Entry::Wrap(k, 1)) {
            self.remove(j);
            self.remove(j);
        }
    }
}

impl MusclePath {
    /// Builds the path of `muscle`; `wraps` are the model's placed wrap objects.
    pub fn new(
        muscle: &MuscleData,
        kin: &Kinematics,
        wraps: &[PlacedWrap],
        wrap_bodies: &[String],
        held: &dyn Fn(&str) -> Option<f64>,
    ) -> Result<Self, Error> {
        let fore = &kin.forearm;
        if muscle.points.len() > MAX_POINTS
            || muscle.points.len() + 2 * muscle.wraps.len() > MAX_PATH
            || muscle.wraps.len() > MAX_WRAPS
        {
            return Err(Error::Unsupported(format!(
                "muscle `{}`: more than {MAX_POINTS} points, {MAX_PATH} path entries or {MAX_WRAPS} wraps",
                muscle.name
            )));
        }
        let mut points = Vec::new();
        for p in &muscle.points {
            let (loc, moving) = if p.body == fore.body {
                (p.location, true)
            } else {
                let x = kin.fixed_transform(&p.body).ok_or_else(|| {
                    Error::Model(format!(
                        "muscle `{}` point `{}`: unknown body `{}`",
                        muscle.name, p.name, p.body
                    ))
                })?;
                (x.apply(&p.location), false)
            };
            let activity = match &p.condition {
                None => Activity::Always,
                Some((c, [lo, hi])) if *c == fore.coordinate => Activity::Elbow(*lo, *hi),
                Some((c, [lo, hi])) => {
                    let v = held(c).ok_or_else(|| {
                        Error::Model(format!(
                            "muscle `{}` point `{}`: unknown coordinate `{c}`",
                            muscle.name, p.name
                        ))
                    })?;
                    if v >= *lo && v <= *hi {
                        Activity::Always
                    } else {
                        Activity::Never
                    }
                }
            };
            points.push(PointDef {
                loc,
                moving,
                activity,
            });
        }
        let mut wdefs = Vec::new();
        for w in &muscle.wraps {
            let object = wraps
                .iter()
                .position(|o| o.name == w.wrap_object)
                .ok_or_else(|| {
                    Error::Model(format!(
                        "muscle `{}`: unknown wrap object `{}`",
                        muscle.name, w.wrap_object
                    ))
                })?;
            if wrap_bodies[object] == fore.body {
                return Err(Error::Unsupported(format!(
                    "wrap object `{}` on the moving body",
                    w.wrap_object
                )));
            }
            wdefs.push(WrapDef {
                object,
                method: w.method,
                range: w.range,
            });
        }
        let np = points.len();
        let single = wdefs.len() == 1;
        let mut fixed_memo = vec![None; wdefs.len() * np * np];
        for (k, w) in wdefs.iter().enumerate() {
            for i in 0..np {
                for j in 0..np {
                    if i != j && !points[i].moving && !points[j].moving {
                        fixed_memo[(k * np + i) * np + j] = Some(wraps[w.object].wrap_segment(
                            &points[i].loc,
                            &points[j].loc,
                            w.method,
                            single,
                        ));
                    }
                }
            }
        }
        let mut fixed_len = vec![f64::NAN; np * np];
        for i in 0..np {
            for j in 0..np {
                if !points[i].moving && !points[j].moving {
                    fixed_len[i * np + j] = (points[i].loc - points[j].loc).norm();
                }
            }
        }
        let all_active = points
            .iter()
            .all(|p| matches!(p.activity, Activity::Always));
        let simple = (all_active && wdefs.len() <= 1 && np > 0).then(|| {
            let (first, last) = match wdefs.first() {
                None => (0, 0),
                Some(wd) => {
                    let ws = if wd.range[0] < 1 {
                        0
                    } else {
                        (wd.range[0] - 1) as usize
                    };
                    let we = if wd.range[1] < 1 {
                        np - 1
                    } else {
                        (wd.range[1] - 1) as usize
                    };
                    (ws, we.min(np - 1).max(ws))
                }
            };
            let m0 = points.iter().position(|p| p.moving).unwrap_or(np);
            let mut prefix_len = [0.0; MAX_POINTS];
            let mut l = 0.0;
            for j in 1..m0 {
                l += fixed_len[(j - 1) * np + j];
                prefix_len[j] = l;
            }
            let mut plan = Simple {
                last,
                m0,
                prefix_len,
                wrap: None,
                min_change: f64::INFINITY,
                done: false,
                next: first,
            };
            // The segments joining fixed points that come first give the same answers
            // at every angle: run the search over them once.
            while plan.next < last && plan.next + 1 < m0 {
                let pt1 = plan.next;
                let (action, res) = fixed_memo[pt1 * np + pt1 + 1].expect("fixed segment");
                plan.next += 1;
                let (a1, a2) = (points[pt1].loc, points[pt1 + 1].loc);
                if consider_wrap(
                    action,
                    res,
                    &a1,
                    &a2,
                    pt1 + 1,
                    &mut plan.wrap,
                    &mut plan.min_change,
                ) {
                    plan.done = true;
                    break;
                }
            }
            plan
        });
        Ok(MusclePath {
            name: muscle.name.clone(),
            fixed_len,
            points,
            wraps: wdefs,
            fixed_memo,
            simple,
        })
    }

    /// Length and moment arm at elbow angle `theta`, given X_GB(theta) of the forearm;
    /// `shared` carries single-wrap results between the muscles of one evaluation.
    pub fn eval(
        &self,
        theta: f64,
        x_gb: &Transform,
        fore: &Forearm,
        objects: &[PlacedWrap],
        shared: &mut WrapCache,
    ) -> PathState {
        match &self.simple {
            Some(plan) => self.eval_simple(plan, x_gb, fore, objects, shared),
            None => self.eval_general::<true>(theta, x_gb, fore, objects, shared),
        }
    }

    /// [`MusclePath::eval_general`] for a path whose points are all always active and
    /// which has at most one wrap (five of arm26's six muscles): its single pass of
    /// `applyWrapObjects`, tried on the segments in order (the first crossing one wraps,
    /// otherwise the wrap with the least length increase), then the same length and
    /// moment-arm sums over the path's entries, term by term in the same order, without
    /// the general machinery (entry insertion and removal, passes, per-pass memos). The
    /// numbers are the same to the bit (tested against `eval_general`).
    #[inline(never)] // kept apart so that profiles tell the two algorithms apart
    fn eval_simple(
        &self,
        plan: &Simple,
        x_gb: &Transform,
        fore: &Forearm,
        objects: &[PlacedWrap],
        shared: &mut WrapCache,
    ) -> PathState {
        let np = self.points.len();
        let m0 = plan.m0;
        // Locations of the points from m0 on (those before are fixed: their `loc`).
        let mut loc = [Vec3::zeros(); MAX_POINTS];
        for (l, p) in loc.iter_mut().zip(&self.points).skip(m0) {
            *l = if p.moving { x_gb.apply(&p.loc) } else { p.loc };
        }
        let at = |j: usize| if j < m0 { self.points[j].loc } else { loc[j] };
        // The wrap, if any: inserted between points w - 1 and w. The search resumes
        // where the precomputed fixed segments left it.
        let mut wrap: Option<(usize, WrapResult)> = None;
        if let Some(wd) = self.wraps.first() {
            let obj = &objects[wd.object];
            if obj.active {
                wrap = plan.wrap;
                let mut min_change = plan.min_change;
                if !plan.done {
                    for pt1 in plan.next..plan.last {
                        let pt2 = pt1 + 1;
                        let (a1, a2) = (at(pt1), at(pt2));
                        let (action, res) = if !self.points[pt1].moving && !self.points[pt2].moving
                        {
                            self.fixed_memo[pt1 * np + pt2].unwrap()
                        } else {
                            shared.get(wd.object, true, &a1, &a2, || {
                                obj.wrap_segment(&a1, &a2, wd.method, true)
                            })
                        };
                        if consider_wrap(action, res, &a1, &a2, pt2, &mut wrap, &mut min_change) {
                            break;
                        }
                    }
                }
            }
        }
        // The path's entries from point s on (before it: fixed points, whose length is
        // precomputed): position, on the forearm, and (points) the point index.
        let mut s = m0.saturating_sub(1);
        if let Some((w, _)) = wrap {
            s = s.min(w - 1);
        }
        let mut pos = [Vec3::zeros(); MAX_POINTS + 2];
        let mut moving = [false; MAX_POINTS + 2];
        let mut point = [usize::MAX; MAX_POINTS + 2];
        let mut n = 0;
        for j in s..np {
            if let Some((w, r)) = wrap {
                if w == j {
                    pos[n] = r.r1;
                    pos[n + 1] = r.r2;
                    n += 2;
                }
            }
            pos[n] = at(j);
            moving[n] = self.points[j].moving;
            point[n] = j;
            n += 1;
        }
        let mut length = plan.prefix_len[s];
        for i in 1..n {
            match (point[i - 1], point[i]) {
                (usize::MAX, usize::MAX) => length += wrap.map_or(0.0, |(_, r)| r.wrap_length),
                (x, y) if x != usize::MAX && y != usize::MAX => {
                    let d = self.fixed_len[x * np + y];
                    length += if d.is_nan() {
                        (pos[i - 1] - pos[i]).norm()
                    } else {
                        d
                    };
                }
                _ => length += (pos[i - 1] - pos[i]).norm(),
            }
        }
        let o = fore.axis_point();
        let mut r = 0.0;
        for i in 0..n {
            if !moving[i] {
                continue;
            }
            let p = pos[i];
            let mut f = Vec3::zeros();
            if i > 0 && !moving[i - 1] {
                f += (pos[i - 1] - p).normalize();
            }
            if i + 1 < n && !moving[i + 1] {
                f += (pos[i + 1] - p).normalize();
            }
            r += f.dot(&fore.axis_g.cross(&(p - o)));
        }
        PathState {
            length,
            moment_arm: fore.slope * r,
        }
    }

    /// OpenSim's `applyWrapObjects` in full (any conditional points, any number of
    /// wraps, several passes), then the length and moment arm; see the module docs.
    ///
    /// With `SKIP`, a second pass that would repeat the first exactly is not run: when
    /// at most the first wrap in order was applied in the first pass (and the order was
    /// not swapped), each wrap sees in the second pass the same path (itself removed) as
    /// in the first, so it finds the same result, the length does not change and
    /// OpenSim stops there. (Tested against `SKIP = false` to the bit.)
    #[inline(never)]
    fn eval_general<const SKIP: bool>(
        &self,
        theta: f64,
        x_gb: &Transform,
        fore: &Forearm,
        objects: &[PlacedWrap],
        shared: &mut WrapCache,
    ) -> PathState {
        let np = self.points.len();
        let nw = self.wraps.len();
        let mut loc = [Vec3::zeros(); MAX_POINTS];
        let mut active = [false; MAX_POINTS];
        for (i, p) in self.points.iter().enumerate() {
            loc[i] = if p.moving { x_gb.apply(&p.loc) } else { p.loc };
            active[i] = match p.activity {
                Activity::Always => true,
                Activity::Elbow(lo, hi) => theta >= lo && theta <= hi,
                Activity::Never => false,
            };
        }
        let mut buf = Buf {
            n: 0,
            e: [Entry::Point(0); MAX_PATH],
        };
        for (i, a) in active.iter().enumerate().take(np) {
            if *a {
                buf.e[buf.n] = Entry::Point(i as u8);
                buf.n += 1;
            }
        }
        let mut wstate = [WrapResult {
            r1: Vec3::zeros(),
            r2: Vec3::zeros(),
            wrap_length: 0.0,
        }; MAX_WRAPS];
        let pos = |e: Entry, ws: &[WrapResult; MAX_WRAPS]| -> Vec3 {
            match e {
                Entry::Point(i) => loc[i as usize],
                Entry::Wrap(k, 1) => ws[k as usize].r1,
                Entry::Wrap(k, _) => ws[k as usize].r2,
            }
        };
        let object_of = |e: Entry| -> Option<usize> {
            match e {
                Entry::Point(_) => None,
                Entry::Wrap(k, _) => Some(self.wraps[k as usize].object),
            }
        };
        let length_of = |buf: &Buf, ws: &[WrapResult; MAX_WRAPS]| -> f64 {
            let mut l = 0.0;
            for i in 1..buf.n {
                let (a, b) = (buf.e[i - 1], buf.e[i]);
                match (object_of(a), object_of(b), b) {
                    (Some(oa), Some(ob), Entry::Wrap(k, w)) if oa == ob => {
                        if w == 2 {
                            l += ws[k as usize].wrap_length;
                        }
                    }
                    (None, None, _) => {
                        let (Entry::Point(x), Entry::Point(y)) = (a, b) else {
                            unreachable!()
                        };
                        let d = self.fixed_len[x as usize * np + y as usize];
                        l += if d.is_nan() {
                            (pos(a, ws) - pos(b, ws)).norm()
                        } else {
                            d
                        };
                    }
                    _ => l += (pos(a, ws) - pos(b, ws)).norm(),
                }
            }
            l
        };

        // Passes after the first recompute identical segments (the other wraps did not
        // move the points): remember each wrap's results for this evaluation.
        const MEMO: usize = 6;
        type Memo = (Vec3, Vec3, WrapAction, Option<WrapResult>);
        // Initialized only for paths with several wraps (a single wrap makes one pass).
        let mut memo_store: [[Option<Memo>; MEMO]; MAX_WRAPS];
        let mut memo = if nw > 1 {
            memo_store = [[None; MEMO]; MAX_WRAPS];
            Some(&mut memo_store)
        } else {
            None
        };
        let mut memo_n = [0usize; MAX_WRAPS];
        let mut known_length: Option<f64> = None;
        if nw > 0 {
            let mut order = [0usize; MAX_WRAPS];
            for (i, o) in order.iter_mut().enumerate() {
                *o = i;
            }
            let mut result = [WrapAction::NoWrap; MAX_WRAPS];
            let max_iter = if nw < 2 { 1 } else { 8 };
            let mut last_length = f64::INFINITY;
            'passes: for kk in 0..max_iter {
                let mut applied = [false; MAX_WRAPS];
                for i in 0..nw {
                    result[i] = WrapAction::NoWrap;
                    known_length = None;
                    let k = order[i];
                    let wd = &self.wraps[k];
                    buf.remove_wrap(k as u8);
                    let obj = &objects[wd.object];
                    if !obj.active {
                        continue;
                    }
                    let ws = if wd.range[0] < 1 {
                        0
                    } else {
                        (wd.range[0] - 1) as usize
                    };
                    let we = if wd.range[1] < 1 {
                        np - 1
                    } else {
                        (wd.range[1] - 1) as usize
                    };
                    let Some(jf) = (ws..=we.min(np - 1)).find(|&j| active[j]) else {
                        break 'passes;
                    };
                    let Some(jr) = (ws..=we.min(np - 1)).rev().find(|&j| active[j]) else {
                        break 'passes;
                    };
                    let find = |j: usize| (0..buf.n).find(|&x| buf.e[x] == Entry::Point(j as u8));
                    let (Some(start), Some(end)) = (find(jf), find(jr)) else {
                        break 'passes;
                    };
                    let mut best: Option<(usize, WrapResult)> = None;
                    let mut min_change = f64::INFINITY;
                    for pt1 in start..end {
                        let pt2 = pt1 + 1;
                        let (e1, e2) = (buf.e[pt1], buf.e[pt2]);
                        if let (Some(o1), Some(o2)) = (object_of(e1), object_of(e2)) {
                            if o1 == o2 {
                                continue;
                            }
                        }
                        let (a1, a2) = (pos(e1, &wstate), pos(e2, &wstate));
                        let (action, res) = match (e1, e2) {
                            (Entry::Point(x), Entry::Point(y))
                                if !self.points[x as usize].moving
                                    && !self.points[y as usize].moving =>
                            {
                                self.fixed_memo[(k * np + x as usize) * np + y as usize].unwrap()
                            }
                            _ => match memo.as_deref_mut() {
                                None => shared.get(wd.object, true, &a1, &a2, || {
                                    obj.wrap_segment(&a1, &a2, wd.method, true)
                                }),
                                Some(memo) => {
                                    let hit = memo[k][..memo_n[k].min(MEMO)]
                                        .iter()
                                        .flatten()
                                        .find(|m| m.0 == a1 && m.1 == a2)
                                        .map(|m| (m.2, m.3));
                                    match hit {
                                        Some(h) => h,
                                        None => {
                                            let r = obj.wrap_segment(&a1, &a2, wd.method, nw == 1);
                                            memo[k][memo_n[k] % MEMO] = Some((a1, a2, r.0, r.1));
                                            memo_n[k] += 1;
                                            r
                                        }
                                    }
                                }
                            },
                        };
                        result[i] = action;
                        match (action, res) {
                            (WrapAction::Mandatory, Some(r)) => {
                                best = Some((pt2, r));
                                break;
                            }
                            (WrapAction::Wrapped, Some(r)) => {
                                let change =
                                    (a1 - r.r1).norm() + r.wrap_length + (a2 - r.r2).norm()
                                        - (a1 - a2).norm();
                                if change < min_change {
                                    best = Some((pt2, r));
                                    min_change = change;
                                }
                            }
                            _ => {}
                        }
                    }
                    if let Some((at, r)) = best {
                        wstate[k] = r;
                        buf.insert(at, Entry::Wrap(k as u8, 1));
                        buf.insert(at + 1, Entry::Wrap(k as u8, 2));
                        applied[k] = true;
                    }
                }
                let length = length_of(&buf, &wstate);
                known_length = Some(length);
                if (length - last_length).abs() < 0.0005 {
                    break;
                }
                last_length = length;
                if kk == 0
                    && nw > 1
                    && result[0] == WrapAction::NoWrap
                    && result[1] == WrapAction::InsideRadius
                {
                    order[0] = 1;
                    order[1] = 0;
                    buf.remove_wrap(0);
                    known_length = None;
                } else if SKIP && kk == 0 && order[1..nw].iter().all(|&k| !applied[k]) {
                    break;
                }
            }
        }

        // The last pass's length stands unless the path changed after it.
        let length = known_length.unwrap_or_else(|| length_of(&buf, &wstate));
        // Moment arm from a unit tension: forces on forearm entries.
        let body_moving = |e: Entry| -> bool {
            match e {
                Entry::Point(i) => self.points[i as usize].moving,
                Entry::Wrap(..) => false,
            }
        };
        let o = fore.axis_point();
        let mut r = 0.0;
        for i in 0..buf.n {
            let e = buf.e[i];
            if !body_moving(e) {
                continue;
            }
            let p = pos(e, &wstate);
            let mut f = Vec3::zeros();
            if i > 0 && !body_moving(buf.e[i - 1]) {
                f += (pos(buf.e[i - 1], &wstate) - p).normalize();
            }
            if i + 1 < buf.n && !body_moving(buf.e[i + 1]) {
                f += (pos(buf.e[i + 1], &wstate) - p).normalize();
            }
            r += f.dot(&fore.axis_g.cross(&(p - o)));
        }
        PathState {
            length,
            moment_arm: fore.slope * r,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::osim::{OsimModel, ARM26_OSIM};

    /// The simple evaluation gives the same bits as the general one, for every muscle it
    /// applies to (all of arm26's but TRIlong), over angles beyond both ends of the
    /// range and across the path jumps, with the wrap cache shared between muscles as
    /// in the model.
    #[test]
    fn simple_paths_match_the_general_algorithm_to_the_bit() {
        let model = OsimModel::parse(ARM26_OSIM).unwrap();
        let kin = Kinematics::new(&model, "r_elbow_flex").unwrap();
        let mut wraps = Vec::new();
        let mut bodies = Vec::new();
        for w in &model.wrap_objects {
            wraps.push(PlacedWrap::new(w, kin.fixed_transform(&w.body).unwrap()));
            bodies.push(w.body.clone());
        }
        let held = |_: &str| Some(0.0);
        let paths: Vec<MusclePath> = model
            .muscles
            .iter()
            .map(|m| MusclePath::new(m, &kin, &wraps, &bodies, &held).unwrap())
            .collect();
        let simple: Vec<&str> = paths
            .iter()
            .filter(|p| p.simple.is_some())
            .map(|p| p.name.as_str())
            .collect();
        assert_eq!(simple, ["TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]);
        let mut wrapped = [0usize; 6];
        for k in 0..=37_000 {
            let theta = -0.5 + 1e-4 * k as f64;
            let x = kin.forearm.transform(theta);
            let (mut c1, mut c2) = (WrapCache::default(), WrapCache::default());
            for (i, p) in paths.iter().enumerate() {
                let Some(plan) = &p.simple else { continue };
                let a = p.eval_simple(plan, &x, &kin.forearm, &wraps, &mut c1);
                let b = p.eval_general::<false>(theta, &x, &kin.forearm, &wraps, &mut c2);
                assert_eq!(
                    (a.length.to_bits(), a.moment_arm.to_bits()),
                    (b.length.to_bits(), b.moment_arm.to_bits()),
                    "{} at {theta}: {a:?} vs {b:?}",
                    p.name
                );
                let straight = (1..p.points.len())
                    .map(|j| {
                        let at = |q: &PointDef| if q.moving { x.apply(&q.loc) } else { q.loc };
                        (at(&p.points[j]) - at(&p.points[j - 1])).norm()
                    })
                    .sum::<f64>();
                wrapped[i] += (a.length > straight + 1e-12) as usize;
            }
        }
        // The single wraps were exercised: TRIlat, TRImed and BRA wrap TRI over part of
        // the range, BIClong its fixed humeral head (always), BICshort has none.
        assert!(
            wrapped[1] > 1000 && wrapped[2] > 1000 && wrapped[5] > 1000,
            "{wrapped:?}"
        );
        assert_eq!(wrapped[4], 0);
    }

    /// Skipping a second pass that repeats the first changes no bit of TRIlong's
    /// length and moment arm (three wraps), over the whole range and beyond.
    #[test]
    fn skipped_second_pass_changes_nothing() {
        let model = OsimModel::parse(ARM26_OSIM).unwrap();
        let kin = Kinematics::new(&model, "r_elbow_flex").unwrap();
        let mut wraps = Vec::new();
        let mut bodies = Vec::new();
        for w in &model.wrap_objects {
            wraps.push(PlacedWrap::new(w, kin.fixed_transform(&w.body).unwrap()));
            bodies.push(w.body.clone());
        }
        let held = |_: &str| Some(0.0);
        let p = MusclePath::new(&model.muscles[0], &kin, &wraps, &bodies, &held).unwrap();
        assert_eq!((p.name.as_str(), p.wraps.len()), ("TRIlong", 3));
        for k in 0..=37_000 {
            let theta = -0.5 + 1e-4 * k as f64;
            let x = kin.forearm.transform(theta);
            let (mut c1, mut c2) = (WrapCache::default(), WrapCache::default());
            let a = p.eval_general::<true>(theta, &x, &kin.forearm, &wraps, &mut c1);
            let b = p.eval_general::<false>(theta, &x, &kin.forearm, &wraps, &mut c2);
            assert_eq!(
                (a.length.to_bits(), a.moment_arm.to_bits()),
                (b.length.to_bits(), b.moment_arm.to_bits()),
                "at {theta}: {a:?} vs {b:?}"
            );
        }
    }
}
