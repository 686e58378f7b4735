//! A tree of spherical envelopes over the static solids of a cell (the thesis's tree of
//! Fig. 6.14, built once): each node's envelope is its children's merged by eqs. 6.5–6.6,
//! so a query goes down only where envelopes meet and costs about `log n` per solid near it.

use std::ops::ControlFlow;

use crate::Envelope;

/// Deepest a tree of median splits gets for any slice that fits in memory.
const MAX_DEPTH: usize = 64;

#[derive(Debug, Clone)]
pub(crate) struct EnvelopeTree {
    nodes: Vec<Node>,
}

#[derive(Debug, Clone, Copy)]
struct Node {
    envelope: Envelope,
    /// Children's indices, or `LEAF` and the item.
    left: u32,
    right: u32,
}

const LEAF: u32 = u32::MAX;

impl EnvelopeTree {
    /// A tree over `(item, envelope)` pairs.
    pub fn new(mut items: Vec<(usize, Envelope)>) -> Self {
        let mut nodes = Vec::with_capacity(2 * items.len());
        if !items.is_empty() {
            build(&mut items, &mut nodes);
        }
        Self { nodes }
    }

    /// Calls `visit` with every item whose envelope meets `probe` enlarged by `safety_mm`,
    /// until it breaks. Allocation-free.
    #[inline]
    pub fn visit<B>(
        &self,
        probe: &Envelope,
        safety_mm: f64,
        mut visit: impl FnMut(usize) -> ControlFlow<B>,
    ) -> ControlFlow<B> {
        if self.nodes.is_empty() {
            return ControlFlow::Continue(());
        }
        let mut stack = [0u32; MAX_DEPTH];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if !node.envelope.meets(probe, safety_mm) {
                continue;
            }
            if node.left == LEAF {
                visit(node.right as usize)?;
            } else {
                stack[top] = node.left;
                stack[top + 1] = node.right;
                top += 2;
            }
        }
        ControlFlow::Continue(())
    }
}

/// Splits at the median along the widest spread of centres; returns the node's index.
fn build(items: &mut [(usize, Envelope)], nodes: &mut Vec<Node>) -> u32 {
    let index = nodes.len() as u32;
    if let [(item, envelope)] = items {
        nodes.push(Node { envelope: *envelope, left: LEAF, right: *item as u32 });
        return index;
    }
    let (lo, hi) = items.iter().fold(
        (nalgebra::Vector3::repeat(f64::INFINITY), nalgebra::Vector3::repeat(f64::NEG_INFINITY)),
        |(lo, hi), (_, e)| (lo.inf(&e.centre_mm), hi.sup(&e.centre_mm)),
    );
    let axis = (hi - lo).imax();
    let mid = items.len() / 2;
    items.select_nth_unstable_by(mid, |a, b| a.1.centre_mm[axis].total_cmp(&b.1.centre_mm[axis]));
    nodes.push(Node { envelope: items[0].1, left: 0, right: 0 });
    let (left_items, right_items) = items.split_at_mut(mid);
    let left = build(left_items, nodes);
    let right = build(right_items, nodes);
    let envelope = nodes[left as usize].envelope.merge(&nodes[right as usize].envelope);
    nodes[index as usize] = Node { envelope, left, right };
    index
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn finds_exactly_the_envelopes_a_scan_finds() {
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let items: Vec<(usize, Envelope)> = (0..500)
            .map(|i| (i, Envelope::new(Vector3::new(next() * 2000.0, next() * 2000.0, next() * 2000.0), next() * 50.0)))
            .collect();
        let tree = EnvelopeTree::new(items.clone());
        for _ in 0..200 {
            let probe = Envelope::new(Vector3::new(next() * 2000.0, next() * 2000.0, next() * 2000.0), next() * 200.0);
            let mut found = Vec::new();
            let _ = tree.visit(&probe, 5.0, |i| {
                found.push(i);
                ControlFlow::<()>::Continue(())
            });
            found.sort_unstable();
            let scan: Vec<usize> = items.iter().filter(|(_, e)| e.meets(&probe, 5.0)).map(|(i, _)| *i).collect();
            assert_eq!(found, scan);
        }
        assert!(EnvelopeTree::new(Vec::new()).visit(&items[0].1, 0.0, |_| ControlFlow::Break(())).is_continue());
    }
}
