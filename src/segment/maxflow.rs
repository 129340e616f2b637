//! Minimum s-t cut by maximum flow: Boykov and Kolmogorov's augmenting-path algorithm ("An
//! experimental comparison of min-cut/max-flow algorithms for energy minimization in vision",
//! PAMI 2004), written from the paper. Two search trees grow from the source and the sink and
//! are reused after each augmentation (orphans are re-adopted), which suits the short paths of
//! mesh- and grid-like graphs. Integer capacities make the result exact and deterministic.
//!
//! A two-label energy `sum_v U_v(l_v) + sum_(u,v) w_uv [l_u != l_v]` with `w_uv >= 0` is
//! minimised exactly by one cut: node `v` on the source side means label 0 (here: skin).

use std::collections::VecDeque;

/// Marks "no arc" (a free node) in [`MaxFlow`]'s parent links.
const NONE: u32 = u32::MAX;
/// A tree's root: its parent is a terminal.
const TERMINAL: u32 = u32::MAX - 1;
/// A node that lost its parent arc during an augmentation.
const ORPHAN: u32 = u32::MAX - 2;

/// Which search tree a node is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Tree {
    Free,
    Source,
    Sink,
}

/// A flow network on `n` nodes plus a source and a sink, solved by [`MaxFlow::solve`].
#[derive(Clone, Debug)]
pub struct MaxFlow {
    /// Residual capacity from the source (positive) or to the sink (negative) of each node.
    terminal: Vec<i64>,
    /// First arc out of each node (`NONE` if none).
    first: Vec<u32>,
    /// Arc heads; arcs come in pairs, arc `a ^ 1` is the reverse of arc `a`.
    head: Vec<u32>,
    /// Next arc out of the same tail.
    next: Vec<u32>,
    /// Residual capacities of the arcs.
    residual: Vec<i64>,
    /// Flow through the terminals pushed while adding both terminal capacities of a node.
    base_flow: i64,
    // Search state.
    tree: Vec<Tree>,
    parent: Vec<u32>,
    timestamp: Vec<u64>,
    dist: Vec<u32>,
    active: VecDeque<u32>,
    queued: Vec<bool>,
    orphans: VecDeque<u32>,
    time: u64,
    solved: bool,
}

impl MaxFlow {
    /// A network on `nodes` nodes, with room reserved for `edges` undirected edges.
    pub fn new(nodes: usize, edges: usize) -> Self {
        Self {
            terminal: vec![0; nodes],
            first: vec![NONE; nodes],
            head: Vec::with_capacity(2 * edges),
            next: Vec::with_capacity(2 * edges),
            residual: Vec::with_capacity(2 * edges),
            base_flow: 0,
            tree: Vec::new(),
            parent: Vec::new(),
            timestamp: Vec::new(),
            dist: Vec::new(),
            active: VecDeque::new(),
            queued: Vec::new(),
            orphans: VecDeque::new(),
            time: 0,
            solved: false,
        }
    }

    /// Number of nodes (terminals excluded).
    pub fn node_count(&self) -> usize {
        self.terminal.len()
    }

    /// Adds capacity `source` on the arc source -> `node` and `sink` on `node` -> sink (both
    /// non-negative; negative values count as 0). Cutting the first puts `node` on the sink
    /// side, cutting the second on the source side.
    pub fn add_terminal(&mut self, node: usize, source: i64, sink: i64) {
        let (mut source, mut sink) = (source.max(0), sink.max(0));
        // Flow through source -> node -> sink is pushed at once; only the difference remains.
        let left = self.terminal[node];
        if left > 0 {
            source += left;
        } else {
            sink -= left;
        }
        self.base_flow += source.min(sink);
        self.terminal[node] = source - sink;
        self.solved = false;
    }

    /// Adds an edge between `u` and `v` with capacity `forward` from `u` to `v` and `backward`
    /// from `v` to `u` (non-negative; negative values count as 0). Self-loops are ignored.
    pub fn add_edge(&mut self, u: usize, v: usize, forward: i64, backward: i64) {
        if u == v {
            return;
        }
        for (tail, head, cap) in [(u, v, forward), (v, u, backward)] {
            let a = self.head.len() as u32;
            self.head.push(head as u32);
            self.residual.push(cap.max(0));
            self.next.push(self.first[tail]);
            self.first[tail] = a;
        }
        self.solved = false;
    }

    /// Computes the maximum flow (= the minimum cut's capacity) from the source to the sink.
    pub fn solve(&mut self) -> i64 {
        let n = self.node_count();
        self.tree = vec![Tree::Free; n];
        self.parent = vec![NONE; n];
        self.timestamp = vec![0; n];
        self.dist = vec![0; n];
        self.queued = vec![false; n];
        self.active.clear();
        self.orphans.clear();
        self.time = 0;
        for v in 0..n {
            if self.terminal[v] != 0 {
                self.tree[v] = if self.terminal[v] > 0 {
                    Tree::Source
                } else {
                    Tree::Sink
                };
                self.parent[v] = TERMINAL;
                self.dist[v] = 1;
                self.set_active(v as u32);
            }
        }
        let mut flow = self.base_flow;
        let mut current: Option<u32> = None;
        loop {
            let node = match current.take() {
                Some(i) if self.parent[i as usize] != NONE => Some(i),
                Some(i) => {
                    self.queued[i as usize] = false;
                    self.next_active()
                }
                None => self.next_active(),
            };
            let Some(i) = node else { break };
            match self.grow(i) {
                Some(bridge) => {
                    current = Some(i);
                    self.time += 1;
                    flow += self.augment(bridge);
                    self.adopt_orphans();
                }
                None => self.queued[i as usize] = false,
            }
        }
        self.solved = true;
        flow
    }

    /// Whether `node` is on the source side of the minimum cut found by [`MaxFlow::solve`]
    /// (the nodes reachable from the source in the residual network; the rest, including
    /// nodes tied between both sides, are on the sink side). False before solving.
    pub fn is_source_side(&self, node: usize) -> bool {
        self.solved && self.tree[node] == Tree::Source
    }

    fn set_active(&mut self, i: u32) {
        if !self.queued[i as usize] {
            self.queued[i as usize] = true;
            self.active.push_back(i);
        }
    }

    /// The next active node still in a tree (free ones are dropped from the queue).
    fn next_active(&mut self) -> Option<u32> {
        while let Some(i) = self.active.pop_front() {
            if self.parent[i as usize] != NONE {
                return Some(i);
            }
            self.queued[i as usize] = false;
        }
        None
    }

    /// Grows `i`'s tree by one layer of neighbours; returns the arc (source tree -> sink tree)
    /// that joins the trees, if one is found.
    fn grow(&mut self, i: u32) -> Option<u32> {
        let iu = i as usize;
        let tree = self.tree[iu];
        let mut a = self.first[iu];
        while a != NONE {
            let au = a as usize;
            let j = self.head[au];
            let ju = j as usize;
            // The arc the flow would use: i -> j from the source tree, j -> i into the sink tree.
            let open = match tree {
                Tree::Source => self.residual[au] > 0,
                _ => self.residual[au ^ 1] > 0,
            };
            if open {
                if self.tree[ju] == Tree::Free {
                    self.tree[ju] = tree;
                    self.parent[ju] = a ^ 1;
                    self.timestamp[ju] = self.timestamp[iu];
                    self.dist[ju] = self.dist[iu] + 1;
                    self.set_active(j);
                } else if self.tree[ju] != tree {
                    return Some(if tree == Tree::Source { a } else { a ^ 1 });
                } else if self.timestamp[ju] <= self.timestamp[iu] && self.dist[ju] > self.dist[iu]
                {
                    // Shorter route to the terminal through i.
                    self.parent[ju] = a ^ 1;
                    self.timestamp[ju] = self.timestamp[iu];
                    self.dist[ju] = self.dist[iu] + 1;
                }
            }
            a = self.next[au];
        }
        None
    }

    /// Pushes the bottleneck flow along source -> ... -> tail(bridge) -> head(bridge) -> ... ->
    /// sink and collects the nodes whose parent arc saturated as orphans.
    fn augment(&mut self, bridge: u32) -> i64 {
        let b = bridge as usize;
        let (s_end, t_end) = (self.head[b ^ 1] as usize, self.head[b] as usize);
        // Bottleneck.
        let mut amount = self.residual[b];
        let mut i = s_end;
        loop {
            let a = self.parent[i];
            if a == TERMINAL {
                amount = amount.min(self.terminal[i]);
                break;
            }
            amount = amount.min(self.residual[a as usize ^ 1]);
            i = self.head[a as usize] as usize;
        }
        let mut i = t_end;
        loop {
            let a = self.parent[i];
            if a == TERMINAL {
                amount = amount.min(-self.terminal[i]);
                break;
            }
            amount = amount.min(self.residual[a as usize]);
            i = self.head[a as usize] as usize;
        }
        // Push.
        self.residual[b] -= amount;
        self.residual[b ^ 1] += amount;
        let mut i = s_end;
        loop {
            let a = self.parent[i];
            if a == TERMINAL {
                self.terminal[i] -= amount;
                if self.terminal[i] == 0 {
                    self.make_orphan(i);
                }
                break;
            }
            let au = a as usize;
            self.residual[au ^ 1] -= amount;
            self.residual[au] += amount;
            let up = self.head[au] as usize;
            if self.residual[au ^ 1] == 0 {
                self.make_orphan(i);
            }
            i = up;
        }
        let mut i = t_end;
        loop {
            let a = self.parent[i];
            if a == TERMINAL {
                self.terminal[i] += amount;
                if self.terminal[i] == 0 {
                    self.make_orphan(i);
                }
                break;
            }
            let au = a as usize;
            self.residual[au] -= amount;
            self.residual[au ^ 1] += amount;
            let up = self.head[au] as usize;
            if self.residual[au] == 0 {
                self.make_orphan(i);
            }
            i = up;
        }
        amount
    }

    fn make_orphan(&mut self, i: usize) {
        self.parent[i] = ORPHAN;
        self.orphans.push_back(i as u32);
    }

    /// Finds each orphan a new parent in its own tree, or frees it (its children become
    /// orphans, its neighbours in the tree become active).
    fn adopt_orphans(&mut self) {
        while let Some(i) = self.orphans.pop_front() {
            self.adopt(i as usize);
        }
    }

    fn adopt(&mut self, i: usize) {
        let tree = self.tree[i];
        let mut best: Option<(u32, u32)> = None;
        let mut a = self.first[i];
        while a != NONE {
            let au = a as usize;
            let j = self.head[au] as usize;
            // Flow must be able to reach i from j in the source tree, leave i via j in the sink tree.
            let open = match tree {
                Tree::Source => self.residual[au ^ 1] > 0,
                _ => self.residual[au] > 0,
            };
            if open && self.tree[j] == tree && self.parent[j] != NONE {
                if let Some(d) = self.origin_distance(j) {
                    if best.is_none_or(|(_, bd)| d < bd) {
                        best = Some((a, d));
                    }
                }
            }
            a = self.next[au];
        }
        if let Some((a, d)) = best {
            self.parent[i] = a;
            self.timestamp[i] = self.time;
            self.dist[i] = d + 1;
            return;
        }
        // No valid parent: i leaves its tree.
        let mut a = self.first[i];
        while a != NONE {
            let au = a as usize;
            let j = self.head[au] as usize;
            if self.tree[j] == tree && self.parent[j] != NONE {
                let open = match tree {
                    Tree::Source => self.residual[au ^ 1] > 0,
                    _ => self.residual[au] > 0,
                };
                if open {
                    self.set_active(j as u32);
                }
                let pj = self.parent[j];
                if pj != TERMINAL && pj != ORPHAN && self.head[pj as usize] as usize == i {
                    self.make_orphan(j);
                }
            }
            a = self.next[au];
        }
        self.tree[i] = Tree::Free;
        self.parent[i] = NONE;
    }

    /// Distance from `j` to its tree's terminal if its parent chain reaches the terminal (not
    /// an orphan); marks the chain's nodes with this round's timestamp and their distances.
    fn origin_distance(&mut self, j: usize) -> Option<u32> {
        let mut d = 0u32;
        let mut k = j;
        loop {
            if self.timestamp[k] == self.time {
                d += self.dist[k];
                break;
            }
            let a = self.parent[k];
            d += 1;
            if a == TERMINAL {
                self.timestamp[k] = self.time;
                self.dist[k] = 1;
                break;
            }
            if a == ORPHAN {
                return None;
            }
            k = self.head[a as usize] as usize;
        }
        let total = d;
        let mut k = j;
        let mut dk = total;
        while self.timestamp[k] != self.time {
            self.timestamp[k] = self.time;
            self.dist[k] = dk;
            dk -= 1;
            k = self.head[self.parent[k] as usize] as usize;
        }
        Some(total)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix;

    /// A random graph: terminal capacities per node and directed edge capacities.
    struct Instance {
        n: usize,
        source: Vec<i64>,
        sink: Vec<i64>,
        edges: Vec<(usize, usize, i64, i64)>,
    }

    fn random_instance(seed: u64, n: usize, density: f64) -> Instance {
        let mut rng = SplitMix::new(seed);
        let cap = |rng: &mut SplitMix, p: f64| {
            if rng.unit() < p {
                (rng.next_u64() % 20) as i64
            } else {
                0
            }
        };
        let source = (0..n).map(|_| cap(&mut rng, 0.5)).collect();
        let sink = (0..n).map(|_| cap(&mut rng, 0.5)).collect();
        let mut edges = Vec::new();
        for u in 0..n {
            for v in u + 1..n {
                if rng.unit() < density {
                    edges.push((u, v, cap(&mut rng, 0.8), cap(&mut rng, 0.8)));
                }
            }
        }
        Instance {
            n,
            source,
            sink,
            edges,
        }
    }

    fn build(inst: &Instance) -> MaxFlow {
        let mut g = MaxFlow::new(inst.n, inst.edges.len());
        for v in 0..inst.n {
            g.add_terminal(v, inst.source[v], inst.sink[v]);
        }
        for &(u, v, f, b) in &inst.edges {
            g.add_edge(u, v, f, b);
        }
        g
    }

    /// The capacity of the cut whose source side is `side`.
    fn cut_value(inst: &Instance, side: &[bool]) -> i64 {
        let mut c: i64 = (0..inst.n)
            .map(|v| {
                if side[v] {
                    inst.sink[v]
                } else {
                    inst.source[v]
                }
            })
            .sum();
        for &(u, v, f, b) in &inst.edges {
            if side[u] && !side[v] {
                c += f;
            }
            if side[v] && !side[u] {
                c += b;
            }
        }
        c
    }

    #[test]
    fn equals_the_brute_force_minimum_cut() {
        for seed in 0..200 {
            let n = 1 + (seed as usize % 10);
            let inst = random_instance(seed, n, 0.5);
            let mut g = build(&inst);
            let flow = g.solve();
            let side: Vec<bool> = (0..n).map(|v| g.is_source_side(v)).collect();
            assert_eq!(cut_value(&inst, &side), flow, "seed {seed}");
            let best = (0..1u32 << n)
                .map(|mask| {
                    let side: Vec<bool> = (0..n).map(|v| mask >> v & 1 == 1).collect();
                    cut_value(&inst, &side)
                })
                .min()
                .unwrap();
            assert_eq!(flow, best, "seed {seed}");
        }
    }

    /// Edmonds-Karp on a dense matrix, as an independent reference on larger graphs.
    fn reference_flow(inst: &Instance) -> i64 {
        let (s, t, m) = (inst.n, inst.n + 1, inst.n + 2);
        let mut cap = vec![vec![0i64; m]; m];
        for (v, (&from_source, &to_sink)) in inst.source.iter().zip(&inst.sink).enumerate() {
            cap[s][v] += from_source;
            cap[v][t] += to_sink;
        }
        for &(u, v, f, b) in &inst.edges {
            cap[u][v] += f;
            cap[v][u] += b;
        }
        let mut flow = 0;
        loop {
            let mut prev = vec![usize::MAX; m];
            prev[s] = s;
            let mut queue = VecDeque::from([s]);
            while let Some(u) = queue.pop_front() {
                for v in 0..m {
                    if prev[v] == usize::MAX && cap[u][v] > 0 {
                        prev[v] = u;
                        queue.push_back(v);
                    }
                }
            }
            if prev[t] == usize::MAX {
                return flow;
            }
            let mut amount = i64::MAX;
            let mut v = t;
            while v != s {
                amount = amount.min(cap[prev[v]][v]);
                v = prev[v];
            }
            let mut v = t;
            while v != s {
                cap[prev[v]][v] -= amount;
                cap[v][prev[v]] += amount;
                v = prev[v];
            }
            flow += amount;
        }
    }

    #[test]
    fn equals_edmonds_karp_on_larger_graphs() {
        for seed in 0..20 {
            let inst = random_instance(1000 + seed, 60 + seed as usize * 5, 0.08);
            let mut g = build(&inst);
            let flow = g.solve();
            assert_eq!(flow, reference_flow(&inst), "seed {seed}");
            let side: Vec<bool> = (0..inst.n).map(|v| g.is_source_side(v)).collect();
            assert_eq!(cut_value(&inst, &side), flow, "seed {seed}");
        }
    }

    #[test]
    fn grid_segmentation_and_edge_cases() {
        // A 20x20 grid: left half prefers the source, right half the sink; smoothness keeps
        // one straight boundary.
        let (w, h) = (20, 20);
        let mut g = MaxFlow::new(w * h, 2 * w * h);
        for y in 0..h {
            for x in 0..w {
                let v = y * w + x;
                if x < w / 2 {
                    g.add_terminal(v, 5, 0);
                } else {
                    g.add_terminal(v, 0, 5);
                }
                if x + 1 < w {
                    g.add_edge(v, v + 1, 3, 3);
                }
                if y + 1 < h {
                    g.add_edge(v, v + w, 3, 3);
                }
            }
        }
        // One noisy pixel is smoothed away.
        g.add_terminal(5 * w + 3, 0, 8);
        let flow = g.solve();
        assert_eq!(flow, 3 * h as i64 + 8);
        for y in 0..h {
            for x in 0..w {
                assert_eq!(g.is_source_side(y * w + x), x < w / 2, "{x} {y}");
            }
        }
        // No nodes, isolated nodes, self-loops.
        assert_eq!(MaxFlow::new(0, 0).solve(), 0);
        let mut g = MaxFlow::new(3, 1);
        g.add_terminal(0, 4, 1);
        g.add_edge(1, 1, 5, 5);
        assert_eq!(g.solve(), 1);
        assert!(g.is_source_side(0));
        assert!(!g.is_source_side(1) && !g.is_source_side(2));
    }
}
