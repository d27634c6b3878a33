//! Merging parts: every part must come from the same render (scene, seed,
//! backend, settings, build), hold no NaN, and together the parts must hold
//! every sample index `0 .. spp` exactly once. The merge is exact, so its
//! image equals a one-machine render of the whole range bit for bit.

use super::part::Part;
use crate::film::Accum;

/// `parts` are (name for messages, part). Returns the merged accumulator.
pub fn merge_parts(parts: &[(String, Part)]) -> Result<Accum, String> {
    let (first_name, first) = parts.first().ok_or("no parts to merge")?;
    let id0 = first.header.identity();
    for (name, p) in parts {
        for ((field, a), (_, b)) in id0.iter().zip(p.header.identity()) {
            if *a != b {
                let scenes = if *field == "scene_hash" || p.header.scene != first.header.scene { format!("; it renders `{}`, `{first_name}` renders `{}`", p.header.scene, first.header.scene) } else { String::new() };
                return Err(format!(
                    "`{name}` is not a part of the same render as `{first_name}`: its {field} is `{b}`, not `{a}`{}{scenes}",
                    hint(field)
                ));
            }
        }
        if let Some(&px) = p.accum.non_finite.iter().next() {
            let w = p.header.width;
            return Err(format!(
                "`{name}` has NaN or infinite values in {} pixel(s), the first at x = {}, y = {}; render that shard again (and report the scene: it is a bug)",
                p.accum.non_finite.len(),
                px % w,
                px / w
            ));
        }
    }
    // Coverage: sorted by first sample, each part must start where the
    // previous one ended.
    let mut order: Vec<usize> = (0..parts.len()).collect();
    order.sort_by_key(|&k| (parts[k].1.header.sample_start, parts[k].1.header.sample_end));
    let spp = first.header.spp;
    let describe = |k: usize| {
        let h = &parts[k].1.header;
        format!("`{}` (shard {}/{}, samples {} .. {})", parts[k].0, h.shard_index, h.shard_count, h.sample_start, h.sample_end)
    };
    let mut next = 0u32;
    let mut prev: Option<usize> = None;
    for &k in &order {
        let h = &parts[k].1.header;
        if h.sample_start < next {
            let p = prev.expect("a part before");
            let what = if (h.sample_start, h.sample_end) == (parts[p].1.header.sample_start, parts[p].1.header.sample_end) { "duplicates" } else { "overlaps" };
            return Err(format!("{} {what} {}: every sample must be in exactly one part", describe(k), describe(p)));
        }
        if h.sample_start > next {
            return Err(format!("samples {next} .. {} of {spp} are in no part: a shard is missing{}", h.sample_start, missing_shard(h.shard_count, spp, next)));
        }
        next = h.sample_end;
        prev = Some(k);
    }
    if next < spp {
        return Err(format!("samples {next} .. {spp} of {spp} are in no part: a shard is missing{}", missing_shard(first.header.shard_count, spp, next)));
    }
    let mut acc = first.accum.clone();
    for (_, p) in &parts[1..] {
        acc.merge(&p.accum);
    }
    acc.sample_start = 0;
    acc.sample_end = spp;
    Ok(acc)
}

/// Names the shard of `n` that starts at sample `at`, when there is one.
fn missing_shard(n: u32, spp: u32, at: u32) -> String {
    (0..n)
        .find(|&i| super::shard::shard_range(spp, i, n).map(|r| r.0 == at).unwrap_or(false))
        .map(|i| format!(" (shard {i}/{n})"))
        .unwrap_or_default()
}

fn hint(field: &str) -> &'static str {
    match field {
        "scene_hash" => " (a part from another scene, or the scene changed between shards)",
        "backend" => " (shards must render on the same backend: give every shard the same --backend and adapter)",
        "renderer" => " (shards must run the same build of liar-gpu)",
        _ => "",
    }
}
