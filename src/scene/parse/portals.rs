//! `[[portals]]`: rectangles through which the sky enters the scene (a
//! window, a door). Each is `vertices = [v0, v1, v2, v3]` like a quad; its
//! normal (v1 − v0) × (v2 − v0) faces into the scene, the side the sky's
//! light goes to. Portals are not geometry: nothing hits them.

use glam::Vec3;

use super::super::reader::{array, err, vec3, Result, Table, Value};
use super::super::PortalDesc;
use super::keys::*;
use super::{v3, COORD};

pub(super) fn parse_portals(v: Option<&Value>, has_sky: bool) -> Result<Vec<PortalDesc>> {
    let Some(v) = v else { return Ok(Vec::new()) };
    let a = array(v, "portals", "an array of tables: [[portals]]")?;
    if !has_sky && !a.is_empty() {
        return err(v.span(), "portals need a sky: they say where the sky's light enters", "a [sky] table");
    }
    if a.len() > crate::lights::portal::MAX_PORTALS {
        return err(v.span(), format!("{} portals, more than the {} liar-gpu samples", a.len(), crate::lights::portal::MAX_PORTALS), "fewer portals");
    }
    a.iter().enumerate().map(|(i, p)| parse_portal(i, p)).collect()
}

fn parse_portal(i: usize, v: &Value) -> Result<PortalDesc> {
    let t = Table::from_value(format!("portals[{i}]"), v, PORTAL)?;
    let a = t.array("vertices", "4 points [[x, y, z], ...]")?;
    let span = t.get("vertices").unwrap().span();
    if a.len() != 4 {
        return err(span, format!("a portal needs 4 vertices, found {}", a.len()), "4 points");
    }
    let p: Vec<Vec3> = a.iter().map(|p| vec3(p, "vertices", -COORD, COORD).map(v3)).collect::<Result<_>>()?;
    let (e1, e2) = (p[1] - p[0], p[3] - p[0]);
    let size = e1.length().max(e2.length());
    let area = e1.cross(e2).length();
    if !(area > 0.0 && area.is_finite()) {
        return err(span, "the portal has no area", "4 corners of a rectangle");
    }
    // A rectangle: v2 = v1 + v3 − v0 and perpendicular edges (the sampling
    // and the ray test use the edges as an orthogonal frame).
    if (p[2] - (p[1] + e2)).length() > 1e-4 * size || e1.dot(e2).abs() > 1e-4 * e1.length() * e2.length() {
        return err(span, "the portal is not a rectangle", "corners v0 v1 v2 v3 of a rectangle, in order");
    }
    Ok(PortalDesc { corner: p[0], edge1: e1, edge2: e2 })
}
