//! `priboot bev`: PRIBOOT's bird's-eye view of a map at one ego pose, with an optional route,
//! as a PNG (full 1000x800 or the network's 224x224) and optionally its 14 masks.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::Args;
use priboot_bev::{write_png, BevConfig, BevRenderer, Layer, Preset, FULL_COLS, FULL_ROWS};
use priboot_map::Map;
use priboot_snapshot::{ActorClass, ActorState, Pose, Vec3, WorldSnapshot};

#[derive(Args)]
pub struct BevArgs {
    /// OpenDRIVE map
    #[arg(long)]
    pub map: PathBuf,
    /// Ego pose: x,y,yaw (CARLA frame, metres, degrees)
    #[arg(long, allow_hyphen_values = true)]
    pub at: String,
    /// Route file (Leaderboard / Bench2Drive XML); the dense route is planned through the
    /// keypoints of --route-id and drawn from the point nearest the ego
    #[arg(long, requires = "route_id", conflicts_with = "route_points")]
    pub route: Option<PathBuf>,
    /// Route id in --route
    #[arg(long, requires = "route")]
    pub route_id: Option<String>,
    /// Route polyline given directly: "x,y;x,y;..." (CARLA frame, metres; drawn as given)
    #[arg(long, allow_hyphen_values = true)]
    pub route_points: Option<String>,
    /// faithful (the original's drawing, quirks included) or priboot (quirks fixed)
    #[arg(long, default_value = "faithful")]
    pub preset: String,
    /// full (1000x800 at 10 px/m) or net (the network's 224x224 view, drawn directly)
    #[arg(long, default_value = "full")]
    pub size: String,
    /// Also write the 14 full-size masks as 0/255 PNGs into this folder
    #[arg(long)]
    pub masks_dir: Option<PathBuf>,
    #[arg(short, long)]
    pub output: PathBuf,
}

fn numbers(text: &str, what: &str) -> anyhow::Result<Vec<f64>> {
    text.split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .with_context(|| format!("{what}: {v:?} in {text:?} is not a number"))
        })
        .collect()
}

fn parse_at(text: &str) -> anyhow::Result<(f64, f64, f64)> {
    match numbers(text, "--at")?[..] {
        [x, y, yaw] => Ok((x, y, yaw)),
        _ => bail!("--at wants x,y,yaw (three numbers), got {text:?}"),
    }
}

fn parse_points(text: &str) -> anyhow::Result<Vec<Vec3>> {
    text.split(';')
        .filter(|p| !p.trim().is_empty())
        .map(|p| match numbers(p, "--route-points")?[..] {
            [x, y] => Ok(Vec3::new(x, y, 0.0)),
            [x, y, z] => Ok(Vec3::new(x, y, z)),
            _ => bail!("--route-points: {p:?} is not x,y"),
        })
        .collect()
}

/// The dense route of `id` in `file`, from the point nearest the ego on.
fn planned_route(map: &Map, file: &Path, id: &str, ego: (f64, f64)) -> anyhow::Result<Vec<Vec3>> {
    let routes = priboot_routes::read_route_file(file)?;
    let Some(route) = routes.route(id) else {
        bail!("{}: no route with id {id:?}", file.display());
    };
    let planner = priboot_routes::RoutePlanner::new(map);
    let dense = planner
        .plan(&route.keypoints)
        .with_context(|| format!("{}: planning route {id:?}", file.display()))?;
    let pts: Vec<Vec3> = dense.points.iter().map(|p| p.location().into()).collect();
    let nearest = pts
        .iter()
        .enumerate()
        .min_by(|a, b| {
            let da = (a.1.x - ego.0).hypot(a.1.y - ego.1);
            let db = (b.1.x - ego.0).hypot(b.1.y - ego.1);
            da.total_cmp(&db)
        })
        .map(|(i, _)| i)
        .unwrap_or(0);
    Ok(pts[nearest..].to_vec())
}

pub fn run(a: BevArgs) -> anyhow::Result<()> {
    let Some(preset) = Preset::parse(&a.preset) else {
        bail!("--preset must be faithful or priboot, got {:?}", a.preset);
    };
    let net = match a.size.as_str() {
        "full" => false,
        "net" => true,
        s => bail!("--size must be full or net, got {s:?}"),
    };
    let (x, y, yaw) = parse_at(&a.at)?;
    let map = Map::from_file(&a.map)?;
    let route = match (&a.route, &a.route_id, &a.route_points) {
        (Some(file), Some(id), _) => planned_route(&map, file, id, (x, y))?,
        (_, _, Some(pts)) => parse_points(pts)?,
        _ => Vec::new(),
    };
    let snap = WorldSnapshot {
        frame: 0,
        time_s: 0.0,
        ego: ActorState {
            id: 0,
            class: ActorClass::Vehicle,
            type_id: "vehicle.lincoln.mkz_2020".into(),
            pose: Pose::flat(x, y, yaw),
            // The Leaderboard's ego (Lincoln MKZ 2020) half sizes.
            extent: Vec3::new(2.44, 1.06, 0.76),
            velocity: Vec3::default(),
        },
        actors: Vec::new(),
        traffic_lights: Vec::new(),
        stop_zone: None,
        route,
    };
    let mut bev = BevRenderer::new(&map, BevConfig::new(preset));
    let img = if net {
        bev.render_network_rgb(&snap)
    } else {
        bev.render_rgb(&snap)
    };
    img.save_png(&a.output)?;
    println!(
        "wrote {} ({}x{})",
        a.output.display(),
        img.width,
        img.height
    );
    if let Some(dir) = &a.masks_dir {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create", dir.display()))?;
        let masks = bev.render_masks(&snap);
        for layer in Layer::ALL {
            let data: Vec<u8> = masks.layer(layer).iter().map(|&v| v * 255).collect();
            let path = dir.join(format!("{:02}_{}.png", layer.index(), layer.name()));
            write_png(
                &path,
                FULL_COLS,
                FULL_ROWS,
                png::ColorType::Grayscale,
                &data,
            )?;
        }
        println!("wrote 14 masks to {}", dir.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_and_points_parse_or_say_why() {
        assert_eq!(parse_at("1.5,-2,90").unwrap(), (1.5, -2.0, 90.0));
        assert!(parse_at("1,2")
            .unwrap_err()
            .to_string()
            .contains("three numbers"));
        assert!(parse_at("1,x,3").unwrap_err().to_string().contains("\"x\""));
        let p = parse_points("0,0; 10,-2;").unwrap();
        assert_eq!(p.len(), 2);
        assert_eq!(p[1], Vec3::new(10.0, -2.0, 0.0));
        assert!(parse_points("1,2,3,4").is_err());
    }
}
