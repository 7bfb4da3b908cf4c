//! The local-search engine behind [`super::heuristic`] and the fleet planner: path constructions
//! (nearest neighbour, cheapest insertion), 2-opt and Or-opt on asymmetric open paths with a fixed
//! first node, and a deterministic iterated local search that collects distinct local optima.

use super::{CostTable, NodeId};
use std::cmp::Ordering;
use std::collections::HashSet;
use std::ops::{Add, Sub};

/// A path cost that stays exact when legs are missing: the count of missing legs ranks first, then
/// the sum of the finite legs. Summing `f64::INFINITY` directly would turn every move delta into
/// NaN (INF - INF) and blind the search on sparse tables.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default)]
pub(crate) struct Cost {
    pub missing: i64,
    pub finite: f64,
}

impl Cost {
    pub const ZERO: Cost = Cost {
        missing: 0,
        finite: 0.0,
    };

    fn of(c: f64) -> Cost {
        if c.is_finite() {
            Cost {
                missing: 0,
                finite: c,
            }
        } else {
            Cost {
                missing: 1,
                finite: 0.0,
            }
        }
    }

    /// Total order (missing legs first), for sorting.
    pub fn cmp_total(&self, other: &Cost) -> Ordering {
        self.missing
            .cmp(&other.missing)
            .then(self.finite.total_cmp(&other.finite))
    }

    /// Whether `self` is better than `other` by more than the tolerance `eps`: strictness by a
    /// margin is what guarantees the local searches terminate despite rounding.
    pub fn beats(self, other: Cost, eps: f64) -> bool {
        let d = self - other;
        d.missing < 0 || (d.missing == 0 && d.finite < -eps)
    }
}

impl Add for Cost {
    type Output = Cost;
    fn add(self, o: Cost) -> Cost {
        Cost {
            missing: self.missing + o.missing,
            finite: self.finite + o.finite,
        }
    }
}

impl Sub for Cost {
    type Output = Cost;
    fn sub(self, o: Cost) -> Cost {
        Cost {
            missing: self.missing - o.missing,
            finite: self.finite - o.finite,
        }
    }
}

/// The cost table re-encoded as [`Cost`] values for the inner loops.
pub(crate) struct Legs {
    n: usize,
    m: Vec<Cost>,
    /// Improvement tolerance, scaled to the typical leg so it works in seconds or watt-hours.
    pub eps: f64,
}

impl Legs {
    pub fn new(costs: &CostTable) -> Legs {
        let n = costs.len();
        let mut m = Vec::with_capacity(n * n);
        let (mut sum, mut count) = (0.0_f64, 0_usize);
        for i in 0..n {
            for j in 0..n {
                let c = Cost::of(costs.get(i, j));
                if i != j && c.missing == 0 {
                    sum += c.finite.abs();
                    count += 1;
                }
                m.push(c);
            }
        }
        let mean = if count > 0 { sum / count as f64 } else { 1.0 };
        Legs {
            n,
            m,
            eps: 1e-9 * mean.max(f64::MIN_POSITIVE),
        }
    }

    #[inline]
    pub fn leg(&self, a: NodeId, b: NodeId) -> Cost {
        self.m[a * self.n + b]
    }

    #[inline]
    fn leg_opt(&self, a: NodeId, b: Option<NodeId>) -> Cost {
        b.map_or(Cost::ZERO, |b| self.leg(a, b))
    }

    pub fn path(&self, order: &[NodeId]) -> Cost {
        order
            .windows(2)
            .fold(Cost::ZERO, |acc, w| acc + self.leg(w[0], w[1]))
    }

    /// Cheapest place to insert `u` into `order` (never before the first node): the index to
    /// insert at and the cost change.
    pub fn best_insertion(&self, order: &[NodeId], u: NodeId) -> (usize, Cost) {
        let worst = Cost {
            missing: i64::MAX,
            finite: 0.0,
        };
        let mut best = (order.len(), worst);
        for (k, &a) in order.iter().enumerate() {
            let b = order.get(k + 1).copied();
            let d = self.leg(a, u) + self.leg_opt(u, b) - self.leg_opt(a, b);
            if d.cmp_total(&best.1) == Ordering::Less {
                best = (k + 1, d);
            }
        }
        best
    }
}

/// Tiny deterministic generator (splitmix64), so the heuristic is reproducible bit for bit
/// without a dependency or any ambient randomness.
pub(crate) struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..bound` (bound > 0); the modulo bias is irrelevant for perturbations.
    pub fn below(&mut self, bound: usize) -> usize {
        (self.next_u64() % bound as u64) as usize
    }
}

/// Greedy: always fly to the cheapest unvisited node (missing legs last, ties to the lower id).
pub(crate) fn nearest_neighbour(legs: &Legs, start: NodeId) -> Vec<NodeId> {
    let mut visited = vec![false; legs.n];
    visited[start] = true;
    let mut order = vec![start];
    let mut cur = start;
    for _ in 1..legs.n {
        let mut best: Option<(NodeId, Cost)> = None;
        for v in (0..legs.n).filter(|&v| !visited[v]) {
            let c = legs.leg(cur, v);
            if best.is_none_or(|(_, b)| c.cmp_total(&b) == Ordering::Less) {
                best = Some((v, c));
            }
        }
        let Some((v, _)) = best else { break };
        visited[v] = true;
        order.push(v);
        cur = v;
    }
    order
}

/// Cheapest insertion for an open path anchored at `start`. Each unvisited node caches its best
/// insertion edge; inserting `x` after `a` destroys only the edge leaving `a`, so only nodes whose
/// cached edge was that one need a full rescan, keeping this near O(n^2).
pub(crate) fn cheapest_insertion(legs: &Legs, start: NodeId) -> Vec<NodeId> {
    const NONE: usize = usize::MAX;
    let n = legs.n;
    let mut next = vec![NONE; n];
    let mut in_path = vec![false; n];
    in_path[start] = true;
    let succ = |next: &[usize], a: usize| (next[a] != NONE).then_some(next[a]);
    let delta = |a: usize, b: Option<usize>, u: usize| {
        legs.leg(a, u) + legs.leg_opt(u, b) - legs.leg_opt(a, b)
    };
    let mut best_after = vec![start; n];
    let mut best_delta: Vec<Cost> = (0..n).map(|u| legs.leg(start, u)).collect();
    for _ in 1..n {
        let mut pick: Option<usize> = None;
        for u in (0..n).filter(|&u| !in_path[u]) {
            if pick.is_none_or(|p| best_delta[u].cmp_total(&best_delta[p]) == Ordering::Less) {
                pick = Some(u);
            }
        }
        let Some(x) = pick else { break };
        let a = best_after[x];
        let b = succ(&next, a);
        next[x] = next[a];
        next[a] = x;
        in_path[x] = true;
        for w in (0..n).filter(|&w| !in_path[w]) {
            if best_after[w] == a {
                // Its cached edge a->b is gone: rescan the whole path.
                let (mut node, mut bd, mut ba) = (start, None::<Cost>, start);
                loop {
                    let d = delta(node, succ(&next, node), w);
                    if bd.is_none_or(|b| d.cmp_total(&b) == Ordering::Less) {
                        (bd, ba) = (Some(d), node);
                    }
                    if next[node] == NONE {
                        break;
                    }
                    node = next[node];
                }
                best_delta[w] = bd.unwrap_or(best_delta[w]);
                best_after[w] = ba;
            } else {
                for (p, q) in [(a, Some(x)), (x, b)] {
                    let d = delta(p, q, w);
                    if d.cmp_total(&best_delta[w]) == Ordering::Less {
                        best_delta[w] = d;
                        best_after[w] = p;
                    }
                }
            }
        }
    }
    let mut order = vec![start];
    let mut node = start;
    while next[node] != NONE {
        node = next[node];
        order.push(node);
    }
    order
}

/// Prefix sums of the path's legs flown forwards and backwards, so a reversed segment's true
/// (asymmetric) cost is an O(1) difference.
fn prefix_sums(legs: &Legs, order: &[NodeId], fwd: &mut Vec<Cost>, bwd: &mut Vec<Cost>) {
    fwd.clear();
    bwd.clear();
    let (mut f, mut b) = (Cost::ZERO, Cost::ZERO);
    fwd.push(f);
    bwd.push(b);
    for w in order.windows(2) {
        f = f + legs.leg(w[0], w[1]);
        b = b + legs.leg(w[1], w[0]);
        fwd.push(f);
        bwd.push(b);
    }
}

/// One sweep of 2-opt (reverse `order[i..=j]`), applying every improving move found.
fn two_opt_pass(
    legs: &Legs,
    order: &mut [NodeId],
    fwd: &mut Vec<Cost>,
    bwd: &mut Vec<Cost>,
) -> bool {
    let n = order.len();
    let mut improved = false;
    prefix_sums(legs, order, fwd, bwd);
    for i in 1..n.saturating_sub(1) {
        let mut j = i + 1;
        while j < n {
            let (pi, pa, pb) = (order[i - 1], order[i], order[j]);
            let after = order.get(j + 1).copied();
            let old = legs.leg(pi, pa) + (fwd[j] - fwd[i]) + legs.leg_opt(pb, after);
            let new = legs.leg(pi, pb) + (bwd[j] - bwd[i]) + legs.leg_opt(pa, after);
            if new.beats(old, legs.eps) {
                order[i..=j].reverse();
                prefix_sums(legs, order, fwd, bwd);
                improved = true;
            }
            j += 1;
        }
    }
    improved
}

/// One sweep of Or-opt: move a segment of 1..=3 nodes elsewhere, forwards or reversed, taking the
/// best destination for each segment.
fn or_opt_pass(legs: &Legs, order: &mut Vec<NodeId>) -> bool {
    let n = order.len();
    let mut improved = false;
    for len in 1..=3usize {
        let mut i = 1;
        while i + len <= n {
            let seg = &order[i..i + len];
            let (s0, sl) = (seg[0], seg[len - 1]);
            let internal = |s: &[NodeId], rev: bool| {
                s.windows(2).fold(Cost::ZERO, |acc, w| {
                    acc + if rev {
                        legs.leg(w[1], w[0])
                    } else {
                        legs.leg(w[0], w[1])
                    }
                })
            };
            let (int_f, int_r) = (internal(seg, false), internal(seg, true));
            let prev = order[i - 1];
            let next = order.get(i + len).copied();
            let removed = legs.leg(prev, s0) + legs.leg_opt(sl, next) - legs.leg_opt(prev, next);
            let mut best: Option<(Cost, usize, bool)> = None;
            for k in (0..n).filter(|&k| k + 1 < i || k >= i + len) {
                let a = order[k];
                let b = order.get(k + 1).copied();
                let base = removed + legs.leg_opt(a, b) + int_f;
                let fwd = legs.leg(a, s0) + int_f + legs.leg_opt(sl, b);
                let rev = legs.leg(a, sl) + int_r + legs.leg_opt(s0, b);
                for (c, reversed) in [(fwd, false), (rev, true)] {
                    let d = c - base;
                    if d.beats(Cost::ZERO, legs.eps)
                        && best.is_none_or(|(bd, _, _)| d.cmp_total(&bd) == Ordering::Less)
                    {
                        best = Some((d, k, reversed));
                    }
                }
            }
            if let Some((_, k, reversed)) = best {
                let mut moved: Vec<NodeId> = order.drain(i..i + len).collect();
                if reversed {
                    moved.reverse();
                }
                let at = if k < i { k + 1 } else { k + 1 - len };
                order.splice(at..at, moved);
                improved = true;
            }
            i += 1;
        }
    }
    improved
}

/// 2-opt and Or-opt until neither improves; `order[0]` never moves.
pub(crate) fn local_search(legs: &Legs, order: &mut Vec<NodeId>) {
    let (mut fwd, mut bwd) = (Vec::new(), Vec::new());
    // Each applied move lowers the cost by more than eps, so this cap is only a backstop.
    for _ in 0..10_000 {
        let a = two_opt_pass(legs, order, &mut fwd, &mut bwd);
        let b = or_opt_pass(legs, order);
        if !a && !b {
            break;
        }
    }
}

/// Double bridge restricted to nearby segments: swap two adjacent segments without reversing
/// them, a kick 2-opt and Or-opt cannot undo in one move, and safe on asymmetric costs.
fn perturb(order: &mut [NodeId], rng: &mut SplitMix64) {
    let n = order.len();
    if n < 3 {
        return;
    }
    let max_len = ((n - 1) / 2).clamp(1, 30);
    let l1 = 1 + rng.below(max_len);
    let l2 = 1 + rng.below(max_len);
    let a = 1 + rng.below(n - l1 - l2);
    order[a..a + l1 + l2].rotate_left(l1);
}

/// Distinct good orders from `start`, best first, at most `wanted` (at least one when n >= 1).
pub(crate) fn search(legs: &Legs, start: NodeId, wanted: usize) -> Vec<(Cost, Vec<NodeId>)> {
    let n = legs.n;
    let mut seen: HashSet<Vec<NodeId>> = HashSet::new();
    let mut pool: Vec<(Cost, Vec<NodeId>)> = Vec::new();
    let mut add = |order: Vec<NodeId>, pool: &mut Vec<(Cost, Vec<NodeId>)>| {
        if seen.insert(order.clone()) {
            pool.push((legs.path(&order), order));
        }
    };
    let mut best: Option<(Cost, Vec<NodeId>)> = None;
    for mut order in [
        nearest_neighbour(legs, start),
        cheapest_insertion(legs, start),
    ] {
        local_search(legs, &mut order);
        let c = legs.path(&order);
        if best.as_ref().is_none_or(|(b, _)| c.beats(*b, legs.eps)) {
            best = Some((c, order.clone()));
        }
        add(order, &mut pool);
    }
    let Some((mut best_cost, mut best_order)) = best else {
        return pool;
    };
    let mut rng = SplitMix64::new(0x05EE_D0F6_11DE ^ ((n as u64) << 32) ^ start as u64);
    // Enough kicks to reach near-optimal tours on tens of nodes; fewer per candidate on big
    // instances, where each local search costs O(n^2) per pass.
    let iterations = if n < 3 { 0 } else { 12 + 4 * wanted.min(25) };
    for _ in 0..iterations {
        let mut order = best_order.clone();
        perturb(&mut order, &mut rng);
        local_search(legs, &mut order);
        let c = legs.path(&order);
        if c.beats(best_cost, legs.eps) {
            (best_cost, best_order) = (c, order.clone());
        }
        add(order, &mut pool);
    }
    // Too few distinct local optima (tiny instances): pad with the cheapest single-node
    // relocations of the best orders, breadth first, the closest alternatives a planner has.
    sort_pool(&mut pool);
    let mut base = 0;
    while pool.len() < wanted && base < pool.len() {
        let mut extra: Vec<(Cost, Vec<NodeId>)> = Vec::new();
        for i in 1..n {
            for j in (1..n).filter(|&j| j != i) {
                let mut o = pool[base].1.clone();
                let v = o.remove(i);
                o.insert(j, v);
                extra.push((legs.path(&o), o));
            }
        }
        sort_pool(&mut extra);
        for (_, o) in extra {
            if pool.len() >= wanted {
                break;
            }
            add(o, &mut pool);
        }
        base += 1;
    }
    sort_pool(&mut pool);
    pool.truncate(wanted);
    pool
}

fn sort_pool(pool: &mut [(Cost, Vec<NodeId>)]) {
    pool.sort_by(|a, b| a.0.cmp_total(&b.0).then_with(|| a.1.cmp(&b.1)));
}
