//! Building a [`Map`] from the parsed file: flat lane table, lane links in driving
//! direction (CARLA's next/previous lanes), checks that every link target exists.

use std::collections::HashMap;

use crate::error::MapError;
use crate::map::{LaneInfo, Map};
use crate::model::{ContactPoint, ElementType, OpenDrive, Road};

fn link_err(file: &str, line: u32, element: &str, message: String) -> MapError {
    MapError::Element {
        file: file.to_string(),
        line,
        element: element.to_string(),
        message,
    }
}

pub(crate) fn build_map(name: String, file: &str, odr: OpenDrive) -> Result<Map, MapError> {
    let mut road_by_id: HashMap<u32, u32> = HashMap::with_capacity(odr.roads.len());
    for (i, r) in odr.roads.iter().enumerate() {
        if road_by_id.insert(r.id, i as u32).is_some() {
            return Err(link_err(
                file,
                r.line,
                "road",
                format!("duplicate road id {}", r.id),
            ));
        }
    }
    // Flat lane table, per section in id order, centre lane left out.
    let mut lanes = Vec::new();
    let mut section_first_lane = Vec::with_capacity(odr.roads.len());
    for (ri, r) in odr.roads.iter().enumerate() {
        let mut firsts = Vec::with_capacity(r.sections.len());
        for (si, sec) in r.sections.iter().enumerate() {
            firsts.push(lanes.len() as u32);
            for (raw, l) in sec.lanes.iter().enumerate() {
                if l.id == 0 {
                    continue;
                }
                lanes.push(LaneInfo {
                    road_index: ri as u32,
                    road_id: r.id,
                    section_index: si as u32,
                    lane_id: l.id,
                    lane_type: l.lane_type,
                    s0: sec.s,
                    s1: sec.s_end,
                    junction_id: r.junction,
                    raw_index: raw as u32,
                    next: (0, 0),
                    prev: (0, 0),
                });
            }
        }
        firsts.push(lanes.len() as u32);
        section_first_lane.push(firsts);
    }
    let find = |ri: usize, si: usize, id: i32| -> Option<u32> {
        let f = &section_first_lane[ri];
        (f[si]..f[si + 1]).find(|&k| lanes[k as usize].lane_id == id)
    };

    // Junction connections by incoming road, for lanes whose road ends in a junction.
    let mut junction_by_id: HashMap<i64, usize> = HashMap::new();
    for (i, j) in odr.junctions.iter().enumerate() {
        junction_by_id.insert(j.id as i64, i);
        for c in &j.connections {
            for (rid, what) in [
                (c.incoming_road, "incomingRoad"),
                (c.connecting_road, "connectingRoad"),
            ] {
                if !road_by_id.contains_key(&rid) {
                    return Err(link_err(
                        file,
                        c.line,
                        "connection",
                        format!(
                            "{what} {rid} of junction {} is not a road in the file",
                            j.id
                        ),
                    ));
                }
            }
        }
    }

    // Successor / predecessor lane lists along s (OpenDRIVE sense), per flat lane.
    let n = lanes.len();
    let mut warnings = Vec::new();
    let mut succ: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut pred: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (ri, r) in odr.roads.iter().enumerate() {
        let nsec = r.sections.len();
        for (si, sec) in r.sections.iter().enumerate() {
            for l in sec.lanes.iter().filter(|l| l.id != 0) {
                let me = find(ri, si, l.id).expect("lane in table") as usize;
                for (forward, ids) in [(true, &l.successors), (false, &l.predecessors)] {
                    let inner = if forward { si + 1 < nsec } else { si > 0 };
                    let mut out = Vec::new();
                    if inner {
                        let sj = if forward { si + 1 } else { si - 1 };
                        for &id in ids {
                            match find(ri, sj, id) {
                                Some(k) => out.push(k),
                                // Real towns (Town07) have these; libcarla drops them too.
                                None => warnings.push(format!(
                                    "{file}:{}: road {} lane {}: linked lane {id} is not in the neighbouring lane section; link ignored",
                                    l.line, r.id, l.id
                                )),
                            }
                        }
                    } else {
                        let link = if forward {
                            &r.successor
                        } else {
                            &r.predecessor
                        };
                        if let Some(link) = link {
                            road_end_links(
                                file,
                                &odr,
                                &road_by_id,
                                &junction_by_id,
                                &section_first_lane,
                                &lanes,
                                r,
                                l.id,
                                l.line,
                                ids,
                                link,
                                &mut out,
                                &mut warnings,
                            )?;
                        }
                    }
                    if forward {
                        succ[me] = out;
                    } else {
                        pred[me] = out;
                    }
                }
            }
        }
    }
    // CARLA's next lanes: successors for right lanes (driving along s), predecessors for
    // left lanes.
    let mut carla_next: Vec<Vec<u32>> = Vec::with_capacity(lanes.len());
    let mut carla_prev: Vec<Vec<u32>> = Vec::with_capacity(lanes.len());
    for (k, lane) in lanes.iter().enumerate() {
        let (nx, pv) = if lane.lane_id <= 0 {
            (&succ[k], &pred[k])
        } else {
            (&pred[k], &succ[k])
        };
        carla_next.push(nx.clone());
        carla_prev.push(pv.clone());
    }
    // libcarla also links every lane back from its next lanes: a road leaving a junction
    // names only the junction, so its predecessors are the connector lanes that name it.
    for (k, nexts) in carla_next.iter().enumerate() {
        for &n in nexts {
            let back = &mut carla_prev[n as usize];
            if !back.contains(&(k as u32)) {
                back.push(k as u32);
            }
        }
    }
    let mut links = Vec::new();
    for (k, lane) in lanes.iter_mut().enumerate() {
        let (nx, pv) = (&carla_next[k], &carla_prev[k]);
        let a = links.len() as u32;
        links.extend_from_slice(nx);
        let b = links.len() as u32;
        links.extend_from_slice(pv);
        let c = links.len() as u32;
        lane.next = (a, b);
        lane.prev = (b, c);
    }
    let mut map = Map {
        name,
        odr,
        road_by_id,
        lanes,
        section_first_lane,
        links,
        index: Default::default(),
        signals: Vec::new(),
        warnings,
        carla_road_order: Vec::new(),
    };
    let ids: Vec<u64> = map.odr.roads.iter().map(|r| r.id as u64).collect();
    map.carla_road_order = crate::carla_order::unordered_map_order(&ids)
        .into_iter()
        .map(|i| i as u32)
        .collect();
    map.index = crate::index::SpatialIndex::build(&map);
    map.signals = crate::signals::collect(&map);
    Ok(map)
}

#[allow(clippy::too_many_arguments)]
fn road_end_links(
    file: &str,
    odr: &OpenDrive,
    road_by_id: &HashMap<u32, u32>,
    junction_by_id: &HashMap<i64, usize>,
    section_first_lane: &[Vec<u32>],
    lanes: &[LaneInfo],
    r: &Road,
    lane_id: i32,
    lane_line: u32,
    ids: &[i32],
    link: &crate::model::RoadLink,
    out: &mut Vec<u32>,
    warnings: &mut Vec<String>,
) -> Result<(), MapError> {
    let find = |ri: usize, si: usize, id: i32| -> Option<u32> {
        let f = &section_first_lane[ri];
        (f[si]..f[si + 1]).find(|&k| lanes[k as usize].lane_id == id)
    };
    let section_of = |ri: usize, cp: ContactPoint| match cp {
        ContactPoint::Start => 0,
        ContactPoint::End => odr.roads[ri].sections.len() - 1,
    };
    match link.element_type {
        ElementType::Road => {
            let target = u32::try_from(link.element_id).ok();
            let Some(&ti) = target.and_then(|t| road_by_id.get(&t)) else {
                return Err(link_err(
                    file,
                    link.line,
                    "link",
                    format!(
                        "road {} links to road {}, which is not in the file",
                        r.id, link.element_id
                    ),
                ));
            };
            let cp = link.contact_point.unwrap_or(ContactPoint::Start);
            let sj = section_of(ti as usize, cp);
            for &id in ids {
                match find(ti as usize, sj, id) {
                    Some(k) => out.push(k),
                    None => warnings.push(format!(
                        "{file}:{lane_line}: road {} lane {lane_id}: linked lane {id} does not exist in road {}; link ignored",
                        r.id, link.element_id
                    )),
                }
            }
        }
        ElementType::Junction => {
            let Some(&ji) = junction_by_id.get(&link.element_id) else {
                return Err(link_err(
                    file,
                    link.line,
                    "link",
                    format!(
                        "road {} links to junction {}, which is not in the file",
                        r.id, link.element_id
                    ),
                ));
            };
            // libcarla keeps a junction's connections in an unordered_map by id: successors
            // come out in that table's order (integer ids), else in file order.
            let conns = &odr.junctions[ji].connections;
            let ids: Option<Vec<u64>> = conns
                .iter()
                .map(|c| c.id.trim().parse::<u64>().ok())
                .collect();
            let order: Vec<usize> = match ids {
                Some(ids) => crate::carla_order::unordered_map_order(&ids),
                None => (0..conns.len()).collect(),
            };
            for c in order
                .into_iter()
                .map(|i| &conns[i])
                .filter(|c| c.incoming_road == r.id)
            {
                let ti = road_by_id[&c.connecting_road] as usize;
                let sj = section_of(ti, c.contact_point);
                for &(from, to) in &c.lane_links {
                    if from != lane_id {
                        continue;
                    }
                    match find(ti, sj, to) {
                        Some(k) => out.push(k),
                        None => warnings.push(format!(
                            "{file}:{}: connection laneLink to lane {to}, which does not exist in road {}; link ignored",
                            c.line, c.connecting_road
                        )),
                    }
                }
            }
        }
    }
    Ok(())
}
