//! Collision of two objects, each at the pose its own file gives it (Obstáculo's check of
//! one definition against another).

use serde::Serialize;
use trajeto_kin::Pose;

use super::{Engine, Solid};
use crate::{Envelope, Object, ObjectKind};

/// Whether two objects collide, which parts do, and (exact engine) how far apart they are.
///
/// Serialises as `{"collide":bool,"distance_mm":d|null,"pairs":[["part","part"],…]}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObjectCollision {
    pub collide: bool,
    /// The minimum distance between the objects (exact engine only), mm.
    pub distance_mm: Option<f64>,
    /// Paths (names from the top object down, joined by `/`) of the colliding primitives.
    pub pairs: Vec<[String; 2]>,
}

/// An object tree with every node placed in the world.
struct Placed<'a> {
    object: &'a Object,
    pose: Pose,
    envelope: Envelope,
    path: String,
    children: Vec<Placed<'a>>,
}

impl<'a> Placed<'a> {
    fn new(object: &'a Object, parent: &Pose, prefix: &str) -> Self {
        let pose = parent.compose(&object.placement.pose());
        let path = if prefix.is_empty() { object.name.clone() } else { format!("{prefix}/{}", object.name) };
        let children = match &object.kind {
            ObjectKind::Group(children) => children.iter().map(|c| Placed::new(c, &pose, &path)).collect(),
            ObjectKind::Primitive(_) => Vec::new(),
        };
        Self { object, envelope: object.envelope().placed(parent), pose, path, children }
    }

    /// Every primitive as a solid with its world pose and path.
    fn leaves(&self, out: &mut Vec<(Solid, Pose, String)>) {
        if let ObjectKind::Primitive(shape) = &self.object.kind {
            out.push((Solid::new(shape), self.pose, self.path.clone()));
        }
        for c in &self.children {
            c.leaves(out);
        }
    }
}

/// Collides `a` with `b`. The thesis's engine walks both trees (Fig. 6.14), going down a
/// branch only where the envelopes meet; the exact engine measures every pair of primitives
/// to give the minimum distance.
pub fn collide_objects(a: &Object, b: &Object, safety_mm: f64, engine: Engine) -> ObjectCollision {
    let (ta, tb) = (Placed::new(a, &Pose::IDENTITY, ""), Placed::new(b, &Pose::IDENTITY, ""));
    let mut pairs = Vec::new();
    let distance_mm = match engine {
        Engine::Thesis => {
            descend(&ta, &tb, safety_mm, &mut pairs);
            None
        }
        Engine::Exact => {
            let (mut la, mut lb) = (Vec::new(), Vec::new());
            ta.leaves(&mut la);
            tb.leaves(&mut lb);
            let mut min = f64::INFINITY;
            for (sa, pa, na) in &la {
                for (sb, pb, nb) in &lb {
                    let d = sa.distance_mm(pa, sb, pb);
                    min = min.min(d);
                    if d <= safety_mm {
                        pairs.push([na.clone(), nb.clone()]);
                    }
                }
            }
            min.is_finite().then_some(min)
        }
    };
    ObjectCollision { collide: !pairs.is_empty(), distance_mm, pairs }
}

fn descend(a: &Placed<'_>, b: &Placed<'_>, safety_mm: f64, pairs: &mut Vec<[String; 2]>) {
    if !a.envelope.meets(&b.envelope, safety_mm) {
        return;
    }
    match (&a.object.kind, &b.object.kind) {
        (ObjectKind::Group(_), _) => a.children.iter().for_each(|c| descend(c, b, safety_mm, pairs)),
        (_, ObjectKind::Group(_)) => b.children.iter().for_each(|c| descend(a, c, safety_mm, pairs)),
        (ObjectKind::Primitive(sa), ObjectKind::Primitive(sb)) => {
            if Solid::new(sa).meets_thesis(&a.pose, &Solid::new(sb), &b.pose, safety_mm) {
                pairs.push([a.path.clone(), b.path.clone()]);
            }
        }
    }
}
