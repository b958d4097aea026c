//! The strip packing search: jagua-rs detects the collisions, the search on top is ours.
//!
//! A placement of one item is found by sampling: positions of its allowed orientations in the
//! strip (a third uniform, the rest against the strip's edges and the placed parts' boxes,
//! where a part fits a gap exactly), kept when jagua-rs finds them collision free (its
//! fail-fast poles first, then the exact polygon test), the one whose right edge lies furthest
//! left taken, then slid left and down in halving steps while it stays free (a bottom-left
//! descent). The items are first placed largest first in a strip long enough for all.
//!
//! Then, in the spirit of sparrow (J. Gardeyn, T. Wauters, "An open-source heuristic to
//! reboot 2D nesting research", arXiv 2509.13329), compression and exploration alternate:
//!
//! - **compression** sets a shorter length. Either the parts are moved until none overlaps
//!   (each overlapping part to where it overlaps least: sampled places and a descent on an
//!   overlap measure from the parts' inscribed circles, sparrow's proxy without its adaptive
//!   weights), or the parts past the new end and a few at random are taken out and put back
//!   into the holes. Success keeps the shorter layout and tries a bolder step; failure a
//!   smaller one;
//! - **exploration** takes a few parts out at random and puts each back where the search
//!   finds room left of its old place, or at its old place; the result is kept when the
//!   parts' area-weighted mass lies no further right, which opens room at the strip's end.
//!
//! The search's cost is a budget of collision evaluations fixed before it starts (it also
//! stops at the length no layout can beat: the parts' area over the width, or the longest
//! part), and its random choices come from a seeded generator: the same instance, budget and
//! seed give the same layout on any machine, under any load.

use std::sync::Arc;

use jagua_rs::collision_detection::CDEConfig;
use jagua_rs::collision_detection::hazards::collector::BasicHazardCollector;
use jagua_rs::collision_detection::hazards::filter::NoFilter;
use jagua_rs::collision_detection::hazards::{BasicHazardEntity, PItemKey};
use jagua_rs::entities::Item as JaguaItem;
use jagua_rs::geometry::DTransformation;
use jagua_rs::geometry::fail_fast::SPSurrogateConfig;
use jagua_rs::geometry::geo_enums::RotationRange;
use jagua_rs::geometry::geo_traits::TransformableFrom;
use jagua_rs::geometry::primitives::SPolygon;
use jagua_rs::io::ext_repr::{ExtItem, ExtOrientation, ExtRotation, ExtSPolygon, ExtShape};
use jagua_rs::io::import::Importer;
use jagua_rs::probs::spp::entities::{SPInstance, SPPlacement, SPProblem};
use jagua_rs::probs::spp::io::ext_repr::{ExtItem as ExtDemand, ExtSPInstance};

use super::instance::{Instance, Rotations};
use crate::geom::{Point2, SplitMix64};

/// What the search may spend and where its random choices start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NestOptions {
    /// Collision evaluations (one candidate position of one item tested) for the whole search.
    pub budget: u64,
    /// Seed of the search's random choices.
    pub seed: u64,
}

impl NestOptions {
    /// The default budget: a few seconds per standard instance on one core.
    pub const DEFAULT: NestOptions = NestOptions {
        budget: 2_000_000,
        seed: 1,
    };
}

impl Default for NestOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// One copy of an item placed on the strip: its polygon as given, mirrored first (across its
/// local y axis) when `mirrored`, then turned by `rotation_deg` about its local origin, then
/// moved by (`x`, `y`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Placement {
    /// The instance's item id.
    pub item: u64,
    /// Which copy of the item (0, 1, …, in the order of their positions along the strip).
    pub copy: usize,
    /// Translation along the strip.
    pub x: f64,
    /// Translation across the strip.
    pub y: f64,
    /// Turn, degrees counter-clockwise.
    pub rotation_deg: f64,
    /// Mirrored before the turn.
    pub mirrored: bool,
}

impl Placement {
    /// Where the placement takes point `p` of the item's polygon.
    pub fn map(&self, p: Point2) -> Point2 {
        let q = if self.mirrored { Point2::new(-p.x(), p.y()) } else { p };
        let (s, c) = self.rotation_deg.to_radians().sin_cos();
        Point2::new(c * q.x() - s * q.y() + self.x, s * q.x() + c * q.y() + self.y)
    }
}

/// A nested strip.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Nesting {
    /// The strip's fixed width (y from 0 to it).
    pub strip_width: f64,
    /// The length it uses (x from 0 to it).
    pub length: f64,
    /// Σ item area / (width × length).
    pub density: f64,
    /// Every copy of every item.
    pub placements: Vec<Placement>,
}

/// Why an instance cannot be nested.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NestError {
    /// jagua-rs refused the instance's geometry.
    #[error("the collision engine refuses the instance: {0}")]
    Engine(String),
    /// An item wider than the strip however it is turned.
    #[error(
        "item {id} is {narrowest:.3} wide at its narrowest allowed orientation, wider than the strip has room for ({width}: its width less the spacing at both edges)"
    )]
    TooWide {
        /// The item.
        id: u64,
        /// Its smallest extent across the strip.
        narrowest: f64,
        /// The strip's width.
        width: f64,
    },
    /// The search ran out of budget before every item was placed.
    #[error(
        "{left} item(s) found no free place within the budget of {budget} evaluations; raise the budget (`--budget`, or a profile's `nest.budget`)"
    )]
    Budget {
        /// The budget.
        budget: u64,
        /// Copies not placed.
        left: usize,
    },
}

/// One allowed orientation of an item: reflected or not, the turn (radians) and the bounding
/// box of the item's shape so turned, about its reference point.
#[derive(Clone, Copy, Debug)]
struct Pose {
    reflected: bool,
    rotation: f32,
    lo: (f32, f32),
    hi: (f32, f32),
}

/// Samples of one placement while the layout is built.
const BUILD_SAMPLES: usize = 200;
/// Samples of one placement when an item goes back into a layout's holes.
const REPAIR_SAMPLES: usize = 600;
/// Rounds of moving the overlapping parts before a compression is given up.
const SEPARATE_ROUNDS: usize = 15;
/// Samples of one overlapping part's move (as many again near where it is).
const SEPARATE_SAMPLES: usize = 30;
/// Samples of a continuously turned item's orientations.
const CONTINUOUS_POSES: usize = 16;

/// The search's state: the problem and its item data.
struct Search {
    problem: SPProblem,
    items: Vec<Arc<JaguaItem>>,
    poses: Vec<Vec<Pose>>,
    continuous: Vec<bool>,
    /// Of a continuously turned item's poses, how many at the end (and as many again before
    /// them when it may be mirrored) are its caliper poses.
    favoured: Vec<usize>,
    buffers: Vec<SPolygon>,
    rng: SplitMix64,
    evaluations: u64,
    budget: u64,
}

impl Search {
    /// Whether item `i` is collision free at `dt`.
    fn free(&mut self, i: usize, dt: &DTransformation) -> bool {
        self.evaluations += 1;
        let item = &self.items[i];
        let t = dt.compose();
        let cde = self.problem.layout().cde();
        if cde.detect_surrogate_collision(item.shape_cd().surrogate(), &t, &NoFilter) {
            return false;
        }
        let buf = &mut self.buffers[i];
        buf.transform_from(item.shape_cd(), &t);
        !cde.detect_poly_collision(buf, &NoFilter)
    }

    /// A pose of item `i`: one of its discrete ones, or a random turn.
    fn pose(&mut self, i: usize) -> Pose {
        if self.continuous[i] {
            // a third each: a random turn, a sampled pose, a caliper pose
            let poses = &self.poses[i];
            let mirrored = poses.iter().any(|p| p.reflected);
            let favoured = self.favoured[i] * if mirrored { 2 } else { 1 };
            match self.rng.below(3) {
                0 => {
                    let rotation = self.rng.unit_f32() * std::f32::consts::TAU;
                    let reflected = mirrored && self.rng.below(2) == 1;
                    pose_of(&self.items[i], &mut self.buffers[i], reflected, rotation)
                }
                k if k == 2 && favoured > 0 => poses[poses.len() - favoured + self.rng.below(favoured)],
                _ => poses[self.rng.below(poses.len())],
            }
        } else {
            let k = self.rng.below(self.poses[i].len());
            self.poses[i][k]
        }
    }

    /// The best free placement of item `i` found with `samples` samples and a bottom-left
    /// descent, or `None`.
    fn find(&mut self, i: usize, samples: usize) -> Option<DTransformation> {
        let (length, width) = (self.problem.strip_width(), self.problem.strip().fixed_height);
        let mut best: Option<(f32, f32, DTransformation, Pose)> = None;
        for _ in 0..samples {
            if self.evaluations >= self.budget {
                break;
            }
            let p = self.pose(i);
            let (x0, x1) = (-p.lo.0, length - p.hi.0);
            let (y0, y1) = (-p.lo.1, width - p.hi.1);
            if x1 < x0 || y1 < y0 {
                continue;
            }
            // a third of the samples uniform, the others against the edges of the strip and of
            // the placed items' boxes (where a part fits exactly: a gap as wide as it)
            let (tx, ty) = match self.rng.below(3) {
                0 => (
                    x0 + self.rng.unit_f32() * (x1 - x0),
                    y0 + self.rng.unit_f32() * (y1 - y0),
                ),
                k => {
                    let (ex, ey) = self.contact(&p);
                    let tx = if k == 1 {
                        x0 + self.rng.unit_f32() * (x1 - x0)
                    } else {
                        ex
                    };
                    (tx.clamp(x0, x1), ey.clamp(y0, y1))
                }
            };
            let right = tx + p.hi.0;
            if best.is_some_and(|b| right >= b.0) {
                continue;
            }
            let dt = DTransformation::new(p.rotation, (tx, ty)).with_reflection(p.reflected);
            if self.free(i, &dt) {
                best = Some((right, ty, dt, p));
            }
        }
        let (_, _, dt, p) = best?;
        Some(self.descend(i, dt, p))
    }

    /// A position of pose `p` against a random edge: its left side on the strip's start or on
    /// the right of a placed box, its bottom on the strip's edge or on top of a placed box, or
    /// its top under one or under the strip's other edge.
    fn contact(&mut self, p: &Pose) -> (f32, f32) {
        let width = self.problem.strip().fixed_height;
        let boxes = self.problem.layout().placed_items();
        let n = boxes.len();
        let pick = |k: usize| boxes.values().nth(k).map(|pi| pi.shape().bbox());
        let x = match self.rng.below(n + 1) {
            0 => -p.lo.0,
            k => pick(k - 1).map_or(-p.lo.0, |b| b.x_max - p.lo.0),
        };
        let y = match self.rng.below(2 * n + 2) {
            0 => -p.lo.1,
            1 => width - p.hi.1,
            k if k % 2 == 0 => pick(k / 2 - 1).map_or(-p.lo.1, |b| b.y_max - p.lo.1),
            k => pick(k / 2 - 1).map_or(-p.lo.1, |b| b.y_min - p.hi.1),
        };
        (x, y)
    }

    /// Slide item `i` from `dt` left, then down, in halving steps, while it stays free.
    fn descend(&mut self, i: usize, dt: DTransformation, p: Pose) -> DTransformation {
        let (mut tx, mut ty) = dt.translation();
        let size = (p.hi.0 - p.lo.0).max(p.hi.1 - p.lo.1);
        let mut step = 0.25 * size;
        while step > 1e-4 * size && self.evaluations < self.budget {
            let mut moved = false;
            for (dx, dy) in [(-step, 0.0), (0.0, -step), (-step, -step), (-step, step)] {
                let (nx, ny) = (tx + dx, ty + dy);
                let t = DTransformation::new(p.rotation, (nx, ny)).with_reflection(p.reflected);
                if self.free(i, &t) {
                    (tx, ty, moved) = (nx, ny, true);
                    break;
                }
            }
            if !moved {
                step *= 0.5;
            }
        }
        DTransformation::new(p.rotation, (tx, ty)).with_reflection(p.reflected)
    }

    /// Place every copy of `todo` (item indices), largest first; false when one finds no room.
    fn place_all(&mut self, mut todo: Vec<usize>, samples: usize) -> bool {
        todo.sort_by(|&a, &b| self.items[b].area().total_cmp(&self.items[a].area()).then(a.cmp(&b)));
        for i in todo {
            match self.find(i, samples) {
                Some(d_transf) => {
                    self.problem.place_item(SPPlacement { item_idx: i, d_transf });
                }
                None => return false,
            }
        }
        true
    }

    /// The right end of the layout's items.
    fn used(&self) -> f32 {
        self.problem
            .layout()
            .placed_items()
            .values()
            .map(|pi| pi.shape().bbox().x_max)
            .fold(0.0, f32::max)
    }

    /// Σ area × centre x of the placed parts' boxes: how far right the layout's mass lies.
    fn mass(&self) -> f32 {
        self.problem
            .layout()
            .placed_items()
            .values()
            .map(|pi| {
                let b = pi.shape().bbox();
                pi.item().area() * 0.5 * (b.x_min + b.x_max)
            })
            .sum()
    }

    /// `extra` parts taken out at random, with where each was.
    fn ruin_keeping(&mut self, extra: usize) -> Vec<SPPlacement> {
        let keys: Vec<PItemKey> = {
            let placed = self.problem.layout().placed_items();
            let mut k: Vec<(PItemKey, f32)> = placed.iter().map(|(k, pi)| (k, pi.shape().bbox().x_max)).collect();
            k.sort_by(|a, b| a.1.total_cmp(&b.1));
            k.into_iter().map(|(k, _)| k).collect()
        };
        let mut chosen = Vec::new();
        for _ in 0..extra.min(keys.len()) {
            let k = keys[self.rng.below(keys.len())];
            if !chosen.contains(&k) {
                chosen.push(k);
            }
        }
        chosen.into_iter().map(|k| self.problem.remove_item(k)).collect()
    }

    /// Put the parts `out` back, largest first, each where the search finds room left of
    /// where it was, or where it was; false when a part finds neither (a larger one took its
    /// place and no room is left).
    fn recreate(&mut self, mut out: Vec<SPPlacement>, samples: usize) -> bool {
        out.sort_by(|a, b| {
            self.items[b.item_idx]
                .area()
                .total_cmp(&self.items[a.item_idx].area())
                .then(a.item_idx.cmp(&b.item_idx))
        });
        for old in out {
            let i = old.item_idx;
            let d_transf = match self.find(i, samples) {
                Some(dt) if dt.translation().0 <= old.d_transf.translation().0 || !self.free(i, &old.d_transf) => dt,
                _ if self.free(i, &old.d_transf) => old.d_transf,
                _ => return false,
            };
            self.problem.place_item(SPPlacement { item_idx: i, d_transf });
        }
        true
    }

    /// Take out the items that reach past `x` and `extra` more at random; their indices.
    fn ruin(&mut self, x: f32, extra: usize) -> Vec<usize> {
        let mut keys: Vec<_> = self
            .problem
            .layout()
            .placed_items()
            .iter()
            .map(|(k, pi)| (k, pi.shape().bbox().x_max))
            .collect();
        keys.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut out = Vec::new();
        let mut chosen: Vec<_> = keys.iter().filter(|(_, r)| *r > x).map(|(k, _)| *k).collect();
        let rest: Vec<_> = keys.iter().filter(|(_, r)| *r <= x).map(|(k, _)| *k).collect();
        for _ in 0..extra.min(rest.len()) {
            let k = rest[self.rng.below(rest.len())];
            if !chosen.contains(&k) {
                chosen.push(k);
            }
        }
        for k in chosen {
            out.push(self.problem.remove_item(k).item_idx);
        }
        out
    }
}

impl Search {
    /// How much item `i` at `dt` overlaps the layout (0 when it is free): for every hazard
    /// jagua-rs finds it colliding with, the area its box shares with that placed part's box,
    /// or the area of its box outside the strip, each plus a hair (a collision costs
    /// something however shallow).
    fn overlap(&mut self, i: usize, dt: &DTransformation) -> f32 {
        self.evaluations += 1;
        let t = dt.compose();
        let buf = &mut self.buffers[i];
        buf.transform_from(self.items[i].shape_cd(), &t);
        let b = buf.bbox();
        let layout = self.problem.layout();
        let mut hits = BasicHazardCollector::new();
        layout.cde().collect_poly_collisions(buf, &NoFilter, &mut hits);
        let (length, width) = (self.problem.strip_width(), self.problem.strip().fixed_height);
        let own = (b.x_max - b.x_min) * (b.y_max - b.y_min);
        let hair = 1e-3 * own;
        let mut cost = 0.0;
        for (_, e) in hits.iter() {
            cost += hair
                + match e {
                    BasicHazardEntity::PlacedItem { pk, .. } => pole_overlap(buf, layout.placed_items()[*pk].shape()),
                    _ => {
                        let inside_w = (b.x_max.min(length) - b.x_min.max(0.0)).max(0.0);
                        let inside_h = (b.y_max.min(width) - b.y_min.max(0.0)).max(0.0);
                        own - inside_w * inside_h
                    }
                };
        }
        cost
    }

    /// Move item `i` (placed at `pk`) to where it overlaps least: `samples` random places and
    /// as many near its own, then a descent on the overlap; its new key.
    fn relocate(&mut self, pk: PItemKey, samples: usize) -> PItemKey {
        let placement = self.problem.remove_item(pk);
        let i = placement.item_idx;
        let mut best = placement.d_transf;
        let mut cost = self.overlap(i, &best);
        let (length, width) = (self.problem.strip_width(), self.problem.strip().fixed_height);
        let (cx, cy) = best.translation();
        for k in 0..2 * samples {
            if cost <= 0.0 || self.evaluations >= self.budget {
                break;
            }
            let p = self.pose(i);
            let (x0, x1) = (-p.lo.0, (length - p.hi.0).max(-p.lo.0));
            let (y0, y1) = (-p.lo.1, (width - p.hi.1).max(-p.lo.1));
            let (tx, ty) = if k % 2 == 0 {
                (
                    x0 + self.rng.unit_f32() * (x1 - x0),
                    y0 + self.rng.unit_f32() * (y1 - y0),
                )
            } else {
                let r = 0.5 * (p.hi.0 - p.lo.0).max(p.hi.1 - p.lo.1);
                (
                    (cx + r * (2.0 * self.rng.unit_f32() - 1.0)).clamp(x0, x1),
                    (cy + r * (2.0 * self.rng.unit_f32() - 1.0)).clamp(y0, y1),
                )
            };
            let dt = DTransformation::new(p.rotation, (tx, ty)).with_reflection(p.reflected);
            let c = self.overlap(i, &dt);
            if c < cost {
                (best, cost) = (dt, c);
            }
        }
        // descend on the overlap from the best found
        let (mut tx, mut ty) = best.translation();
        let (rot, refl) = (best.rotation(), best.reflected);
        let size = self.items[i].shape_cd().diameter();
        let mut step = 0.1 * size;
        while cost > 0.0 && step > 1e-3 * size && self.evaluations < self.budget {
            let mut moved = false;
            for (dx, dy) in [(-step, 0.0), (step, 0.0), (0.0, -step), (0.0, step)] {
                let dt = DTransformation::new(rot, (tx + dx, ty + dy)).with_reflection(refl);
                let c = self.overlap(i, &dt);
                if c < cost {
                    (tx, ty, cost, moved) = (tx + dx, ty + dy, c, true);
                    break;
                }
            }
            if !moved {
                step *= 0.5;
            }
        }
        let d_transf = DTransformation::new(rot, (tx, ty)).with_reflection(refl);
        self.problem.place_item(SPPlacement { item_idx: i, d_transf })
    }

    /// Move overlapping parts until none overlaps, for at most `rounds` rounds; whether the
    /// layout is free.
    fn separate(&mut self, rounds: usize, samples: usize) -> bool {
        for _ in 0..rounds {
            let mut colliding: Vec<(PItemKey, f32)> = Vec::new();
            let keys: Vec<PItemKey> = self.problem.layout().placed_items().keys().collect();
            for pk in keys {
                let pi = &self.problem.layout().placed_items()[pk];
                let mut hits = BasicHazardCollector::new();
                let filter = self.problem.layout().cde().haz_key(&BasicHazardEntity::PlacedItem {
                    id: pi.item().idx(),
                    dt: pi.d_transf(),
                    pk,
                });
                match filter {
                    Some(own) => self
                        .problem
                        .layout()
                        .cde()
                        .collect_poly_collisions(pi.shape(), &own, &mut hits),
                    None => continue,
                }
                if !hits.is_empty() {
                    colliding.push((pk, pi.shape().bbox().x_min));
                }
            }
            if colliding.is_empty() {
                return true;
            }
            if self.evaluations >= self.budget {
                return false;
            }
            colliding.sort_by(|a, b| a.1.total_cmp(&b.1));
            for (pk, _) in colliding {
                if self.problem.layout().placed_items().contains_key(pk) {
                    self.relocate(pk, samples);
                }
            }
        }
        false
    }
}

/// Poles of each shape that the overlap measure compares (its largest inscribed circles).
const OVERLAP_POLES: usize = 16;

/// How deeply two colliding shapes overlap, from their largest poles (inscribed circles):
/// Σ over pole pairs of the depth by which they interpenetrate times the smaller radius (the
/// proxy of sparrow's separation: it grows with the overlap and falls as the shapes part).
fn pole_overlap(a: &SPolygon, b: &SPolygon) -> f32 {
    let (pa, pb) = (&a.surrogate().poles, &b.surrogate().poles);
    let mut sum = 0.0;
    for p in pa.iter().take(OVERLAP_POLES) {
        for q in pb.iter().take(OVERLAP_POLES) {
            let d = ((p.center.0 - q.center.0).powi(2) + (p.center.1 - q.center.1).powi(2)).sqrt();
            let depth = p.radius + q.radius - d;
            if depth > 0.0 {
                sum += depth * p.radius.min(q.radius);
            }
        }
    }
    sum
}

/// Item `item`'s pose with `rotation` (radians), reflected or not, measured with `buf`.
fn pose_of(item: &JaguaItem, buf: &mut SPolygon, reflected: bool, rotation: f32) -> Pose {
    let t = DTransformation::new(rotation, (0.0, 0.0))
        .with_reflection(reflected)
        .compose();
    buf.transform_from(item.shape_cd(), &t);
    let b = buf.bbox();
    Pose {
        reflected,
        rotation,
        lo: (b.x_min, b.y_min),
        hi: (b.x_max, b.y_max),
    }
}

/// The turns (radians) that lay a hull edge of `polygon` along the strip and give the least
/// extent along it or across it, and each half a turn on: the poses rotating calipers find
/// (the least extent of a convex polygon has one of its edges on a supporting line), where a
/// sampled turn only comes near them.
fn caliper_turns(polygon: &[Point2]) -> Vec<f32> {
    let hull = crate::geom::convex_hull(polygon);
    let n = hull.len();
    let extent = |a: f64| {
        let (s, c) = a.sin_cos();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &hull {
            let q = [c * p.x() - s * p.y(), s * p.x() + c * p.y()];
            for k in 0..2 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
        [hi[0] - lo[0], hi[1] - lo[1]]
    };
    let mut best = [(f64::INFINITY, 0.0); 2];
    for i in 0..n {
        let d = hull[(i + 1) % n] - hull[i];
        for a in [-d.y.atan2(d.x), std::f64::consts::FRAC_PI_2 - d.y.atan2(d.x)] {
            let e = extent(a);
            for k in 0..2 {
                if e[k] < best[k].0 {
                    best[k] = (e[k], a);
                }
            }
        }
    }
    best.iter()
        .filter(|b| b.0.is_finite())
        .flat_map(|&(_, a)| [a, a + std::f64::consts::PI])
        .map(|a| a.rem_euclid(std::f64::consts::TAU) as f32)
        .collect()
}

/// Every discrete pose of `item`; for a continuously turned one, evenly spaced samples and
/// then the `calipers` turns (the last poses, as many as [`caliper_turns`] gives, mirrored
/// ones after them).
fn poses_of(item: &JaguaItem, buf: &mut SPolygon, calipers: &[f32]) -> (Vec<Pose>, bool) {
    let o = item.allowed_orientations();
    let mut out = Vec::new();
    let mut favoured = Vec::new();
    let mut continuous = false;
    for (reflected, range) in [(false, Some(o.rotations())), (true, o.rotations_after_reflection())] {
        match range {
            Some(RotationRange::Discrete(angles)) => {
                out.extend(angles.iter().map(|&a| pose_of(item, buf, reflected, a)));
            }
            Some(RotationRange::None) => out.push(pose_of(item, buf, reflected, 0.0)),
            Some(RotationRange::Continuous) => {
                continuous = true;
                out.extend((0..CONTINUOUS_POSES).map(|k| {
                    pose_of(
                        item,
                        buf,
                        reflected,
                        k as f32 * std::f32::consts::TAU / CONTINUOUS_POSES as f32,
                    )
                }));
                // a mirror image turned by −a has the extents of the item turned by a
                favoured.extend(calipers.iter().map(|&a| {
                    let a = if reflected { std::f32::consts::TAU - a } else { a };
                    pose_of(item, buf, reflected, a)
                }));
            }
            None => {}
        }
    }
    out.extend(favoured);
    (out, continuous)
}

/// The least extent along the strip of the poses that fit across a strip `width` wide.
fn shortest_fitting(poses: &[Pose], width: f32) -> f32 {
    poses
        .iter()
        .filter(|q| q.hi.1 - q.lo.1 <= width)
        .map(|q| q.hi.0 - q.lo.0)
        .fold(f32::INFINITY, f32::min)
}

/// The greatest extent along the strip of the poses that fit across a strip `width` wide.
fn longest_fitting(poses: &[Pose], width: f32) -> f32 {
    poses
        .iter()
        .filter(|q| q.hi.1 - q.lo.1 <= width)
        .map(|q| q.hi.0 - q.lo.0)
        .fold(0.0, f32::max)
}

/// The jagua-rs instance of `inst`.
fn to_jagua(inst: &Instance) -> Result<SPInstance, NestError> {
    let items = inst
        .items
        .iter()
        .map(|it| ExtDemand {
            base: ExtItem {
                id: it.id,
                orientation: ExtOrientation {
                    rotation: match &it.rotations {
                        Rotations::Discrete(a) => ExtRotation::Discrete {
                            angles: a.iter().map(|&x| x as f32).collect(),
                        },
                        Rotations::Continuous => ExtRotation::Continuous {},
                    },
                    reflection_axes: if it.mirror { vec![90.0] } else { Vec::new() },
                },
                shape: ExtShape::SimplePolygon(ExtSPolygon(
                    it.polygon.iter().map(|p| (p.x() as f32, p.y() as f32)).collect(),
                )),
                min_quality: None,
            },
            demand: it.demand as u64,
        })
        .collect();
    let ext = ExtSPInstance {
        name: inst.name.clone(),
        min_item_separation: inst.spacing as f32,
        items,
        strip_height: inst.strip_width as f32,
    };
    let cde = CDEConfig {
        item_surrogate_config: SPSurrogateConfig {
            n_pole_limits: [(100, 0.0), (20, 0.75), (10, 0.9)],
            ff_pole_area_ratio: 0.5,
        },
    };
    let importer = Importer::new(cde, Some(0.001), None);
    jagua_rs::probs::spp::io::import_instance(&importer, &ext).map_err(|e| NestError::Engine(format!("{e:#}")))
}

/// Nest `inst` on its strip within `opts`' budget.
pub fn nest(inst: &Instance, opts: &NestOptions) -> Result<Nesting, NestError> {
    let jagua = to_jagua(inst)?;
    let mut items = Vec::new();
    let mut copies = Vec::new();
    for (idx, (item, qty)) in jagua.items.iter().enumerate() {
        items.push(item.clone());
        copies.extend(std::iter::repeat_n(idx, *qty));
    }
    let mut buffers: Vec<SPolygon> = items.iter().map(|i| (**i.shape_cd()).clone()).collect();
    let calipers: Vec<Vec<f32>> = items
        .iter()
        .map(|i| {
            inst.items
                .iter()
                .find(|it| it.id == i.external_id())
                .map_or_else(Vec::new, |it| caliper_turns(&it.polygon))
        })
        .collect();
    let (poses, continuous): (Vec<Vec<Pose>>, Vec<bool>) = items
        .iter()
        .zip(&mut buffers)
        .zip(&calipers)
        .map(|((i, b), c)| poses_of(i, b, c))
        .unzip();
    let favoured = calipers.iter().map(Vec::len).collect();
    // the engine grows each item by half the spacing and shrinks the strip by as much, so the
    // poses (the grown shapes) must fit the strip's width less the spacing
    let separation = inst.spacing as f32;
    let usable = inst.strip_width as f32 - separation;
    for (k, p) in poses.iter().enumerate() {
        let narrowest = p.iter().map(|q| q.hi.1 - q.lo.1).fold(f32::INFINITY, f32::min);
        if narrowest.is_nan() || narrowest > usable {
            return Err(NestError::TooWide {
                id: items[k].external_id(),
                narrowest: f64::from(narrowest - separation),
                width: inst.strip_width - 2.0 * inst.spacing,
            });
        }
    }
    // a strip long enough for every item side by side in whichever pose that fits it takes
    let room: f32 = copies.iter().map(|&i| longest_fitting(&poses[i], usable)).sum::<f32>() * 1.1 + 1.0;
    let mut problem = SPProblem::new(jagua).map_err(|e| NestError::Engine(format!("{e:#}")))?;
    problem
        .change_strip_width(room)
        .map_err(|e| NestError::Engine(format!("{e:#}")))?;
    let mut s = Search {
        problem,
        items,
        poses,
        continuous,
        favoured,
        buffers,
        rng: SplitMix64::new(opts.seed),
        evaluations: 0,
        budget: opts.budget,
    };
    if !s.place_all(copies.clone(), BUILD_SAMPLES) {
        return Err(NestError::Budget {
            budget: opts.budget,
            left: copies.len() - s.problem.n_placed_items(),
        });
    }
    compress(&mut s);
    Ok(nesting_of(inst, &s.problem))
}

/// The exploration and compression phase (see the module's doc).
fn compress(s: &mut Search) {
    let fit = |s: &mut Search| {
        let used = s.used();
        // the strip's length is the items' reach (jagua-rs's fit keeps a hair of slack)
        let _ = s.problem.change_strip_width(used * 1.000_01);
    };
    fit(s);
    let mut best = s.problem.save();
    let mut length = s.used();
    let mut shrink: f32 = 0.02;
    let mut explore = false;
    let mut round = 0usize;
    let mut mass = s.mass();
    // no layout is shorter than its area over the width, nor than its longest part turned
    // to its shortest
    let width = s.problem.strip().fixed_height;
    let area: f32 = s
        .problem
        .layout()
        .placed_items()
        .values()
        .map(|pi| pi.item().area())
        .sum();
    let longest = s.poses.iter().map(|p| shortest_fitting(p, width)).fold(0.0, f32::max);
    let bound = (area / width).max(longest);
    while s.evaluations < s.budget && length > bound * (1.0 + 1e-5) {
        s.problem.restore(&best);
        let target = if explore {
            length * 1.000_01
        } else {
            length * (1.0 - shrink)
        };
        let placed = if explore {
            // ruin and recreate at the same length: a part that finds no better place goes
            // back where it was, so the layout stays whole
            let extra = 1 + s.rng.below(3);
            let out = s.ruin_keeping(extra);
            if s.problem.change_strip_width(target).is_err() {
                break;
            }
            s.recreate(out, REPAIR_SAMPLES)
        } else {
            if s.problem.change_strip_width(target).is_err() {
                break;
            }
            // the parts past the new end overlap it: move parts until none overlaps, or take
            // them out with a few others and put them back into the holes
            if round.is_multiple_of(2) {
                s.separate(SEPARATE_ROUNDS, SEPARATE_SAMPLES)
            } else {
                let extra = 1 + s.rng.below(3);
                let out = s.ruin(target, extra);
                s.place_all(out, REPAIR_SAMPLES)
            }
        };
        if placed {
            fit(s);
            let used = s.used();
            // an exploration is kept when it leaves the parts' mass no further right
            if !explore || s.mass() <= mass * (1.0 + 1e-6) {
                best = s.problem.save();
                (length, mass) = (used, s.mass());
            }
            if !explore {
                shrink = (shrink * 1.2).min(0.05);
            }
        } else if !explore {
            shrink *= 0.7;
            if shrink < 1e-4 {
                shrink = 0.02;
            }
        }
        if !explore {
            round += 1;
        }
        explore = !explore;
    }
    s.problem.restore(&best);
}

/// The placements of `problem`'s layout in the instance's own coordinates.
fn nesting_of(inst: &Instance, problem: &SPProblem) -> Nesting {
    let ext = jagua_rs::io::export::export_layout_snapshot(&problem.layout().save(), 0);
    let mut placements: Vec<Placement> = ext
        .placed_items
        .iter()
        .map(|pi| {
            let t = &pi.transformation;
            // jagua-rs reflects across the local x axis before turning: the same as a mirror
            // across the local y axis and half a turn more
            let rotation = if t.reflected { t.rotation + 180.0 } else { t.rotation };
            Placement {
                item: pi.item_id,
                copy: 0,
                x: f64::from(t.translation.0),
                y: f64::from(t.translation.1),
                rotation_deg: f64::from(rotation).rem_euclid(360.0),
                mirrored: t.reflected,
            }
        })
        .collect();
    placements.sort_by(|a, b| a.item.cmp(&b.item).then(a.x.total_cmp(&b.x)).then(a.y.total_cmp(&b.y)));
    let mut last = None;
    let mut copy = 0;
    for p in &mut placements {
        copy = if last == Some(p.item) { copy + 1 } else { 0 };
        p.copy = copy;
        last = Some(p.item);
    }
    let polygon = |id: u64| inst.items.iter().find(|i| i.id == id).map(|i| &i.polygon);
    let length = placements
        .iter()
        .filter_map(|p| polygon(p.item).map(|poly| poly.iter().map(|&q| p.map(q).x()).fold(0.0, f64::max)))
        .fold(0.0, f64::max);
    let area = inst.item_area();
    Nesting {
        strip_width: inst.strip_width,
        length,
        density: if length > 0.0 {
            area / (inst.strip_width * length)
        } else {
            0.0
        },
        placements,
    }
}

/// The outline of placement `p` of `inst`'s item on the strip.
pub fn placed_outline(inst: &Instance, p: &Placement) -> Vec<Point2> {
    inst.items
        .iter()
        .find(|i| i.id == p.item)
        .map(|i| i.polygon.iter().map(|&q| p.map(q)).collect())
        .unwrap_or_default()
}
