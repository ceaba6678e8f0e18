//! Writes one of each figure, with made-up data, into the folder given as the first argument
//! (default `target/report-gallery`): `cargo run -p siams-report --example gallery -- out`.

use siams_report::{
    CurvePoint, Curves, Figure, Heatmap, HeatmapLevel, Pca, PointColour, Scatter3, ScatterPoint,
    Series, hue_brightness,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/report-gallery".into()),
    );

    // Fig. 5: three levels; later levels are tested from later on, with more tasks.
    let levels = (1..=3)
        .map(|level| {
            let tasks = [4, 12, 60][level - 1];
            let columns: Vec<u64> = (0..16).map(|c| (c + 1) * 125_000).collect();
            let start = (level - 1) * 4;
            let cells = (0..tasks)
                .map(|t| {
                    (0..columns.len())
                        .map(|c| {
                            (c >= start).then(|| {
                                let p = (c - start) as f64 / 8.0 - (t % 5) as f64 * 0.1;
                                p.clamp(0.0, 1.0)
                            })
                        })
                        .collect()
                })
                .collect();
            HeatmapLevel {
                level,
                tasks: (0..tasks).map(|t| format!("F(a{t} & F b)")).collect(),
                columns,
                cells,
            }
        })
        .collect();
    let heatmap = Heatmap {
        title: "Curriculum (nav scenario 1)".into(),
        levels,
    };
    heatmap.write(out.join("heatmap"), None)?;

    let series = |label: &str, rate: f64| Series {
        label: label.into(),
        points: (0..=20)
            .map(|i| {
                let x = i as f64 * 250_000.0;
                let m = 1.0 - (-rate * i as f64).exp();
                CurvePoint {
                    x,
                    mean: m,
                    low: (m - 0.08).max(0.0),
                    high: (m + 0.08).min(1.0),
                }
            })
            .collect(),
    };
    let curves = Curves {
        title: "Success rate".into(),
        x_label: "environment steps".into(),
        y_label: "success".into(),
        series: vec![
            series("SIAMS", 0.3),
            series("Naive", 0.1),
            series("CARE", 0.15),
        ],
    };
    curves.write(out.join("curves"), None)?;

    // Fig. 6: embeddings of specs on a ring (angle θ, distance d), through PCA.
    let mut rows = Vec::new();
    let mut colours = Vec::new();
    for i in 0..400 {
        let theta = i as f64 / 400.0 * std::f64::consts::TAU;
        let d = (i % 10) as f64 / 9.0;
        let r = 1.0 + d;
        rows.push(
            (0..16)
                .map(|j| {
                    let j = j as f64;
                    (r * (theta + j).cos() + 0.3 * d * (j * 0.7).sin()) as f32
                })
                .collect::<Vec<f32>>(),
        );
        colours.push(PointColour::Rgb(hue_brightness(
            theta / std::f64::consts::TAU,
            d,
        )?));
    }
    let pca = Pca::fit(&rows, 3)?;
    let xyz = pca.transform3(&rows)?;
    let scatter = Scatter3 {
        title: format!(
            "Spec embeddings (PCA, {:.0}% of variance)",
            100.0 * pca.explained_variance_ratio().iter().sum::<f32>()
        ),
        points: xyz
            .into_iter()
            .zip(colours)
            .map(|(xyz, colour)| ScatterPoint { xyz, colour })
            .collect(),
        legend: vec![],
    };
    scatter.write(out.join("scatter"), None)?;
    scatter.plane().write(out.join("scatter-plane"), None)?;
    let labels: Vec<String> = (0..400).map(|i| format!("level {}", i % 4 + 1)).collect();
    let xyz = pca.transform3(&rows)?;
    Scatter3::categorical("Spec embeddings by level", &xyz, &labels)?
        .write(out.join("scatter-levels"), None)?;
    println!("wrote figures to {}", out.display());
    Ok(())
}
