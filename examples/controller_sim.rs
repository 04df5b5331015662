//! The paper's digital controller in the loop: the seat, the cab floor, anti-aliased
//! accelerometers and `truck_seat::Controller` (integrators, gains, voltage and force limits,
//! stroke guard), simulated for 60 s per case. Compares the linear prediction with the
//! simulation, shows how the limits act on a rougher floor (noise amplitude ×3, ×10), and writes
//! time series and rms as CSV and SVG into the folder given as first argument
//! (default `target/controller_sim`).
//!
//! Run: `cargo run --release --example controller_sim [output-folder]`

use lqcontrol::simulate::GaussianSource;
use lqcontrol::truck_seat::{
    Actuator, Controller, Limits, LoopRun, Sampling, Seat, Weights, DEFAULT_ANTI_ALIAS_HZ,
    DEFAULT_CORNER_HZ,
};
use plotters::prelude::*;
use std::error::Error;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn main() -> Result<(), Box<dyn Error>> {
    let out: PathBuf = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/controller_sim"));
    std::fs::create_dir_all(&out)?;
    let ts = 1e-3;
    let fitted = Seat::table1().with_actuator(Actuator::fitted_to_published_gains())?;
    let seat = fitted.with_floor(fitted.floor.with_floor_rms(1.158, 0.0..20.0)?)?;
    let gains = seat
        .design(&Weights::paper(), Sampling::Zoh { ts })?
        .gains();
    let sensors = seat.sensor_loop(ts, DEFAULT_ANTI_ALIAS_HZ)?;
    let predicted = sensors.predicted_rms(gains, DEFAULT_CORNER_HZ)?;
    println!("Integrator corner {DEFAULT_CORNER_HZ} Hz, anti-alias {DEFAULT_ANTI_ALIAS_HZ} Hz, Ts = 1 ms, gains {gains:.4?} V/m");
    println!("| case | hip rms [m/s²] | stroke rms [mm] | voltage rms [V] | force rms [N] | guard off | V limited | F limited |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    println!(
        "| linear prediction (no limits) | {:.3} | {:.2} | {:.3} | {:.0} | — | — | — |",
        predicted.hip_accel,
        1e3 * predicted.stroke,
        predicted.voltage,
        predicted.force
    );
    let mut csv = String::from(
        "case,hip_rms,stroke_rms_m,voltage_rms,force_rms,guard_off,voltage_limited,force_limited\n",
    );
    let mut runs = Vec::new();
    for (label, limits, scale) in [
        ("no limits, ×1", Limits::none(), 1.0),
        ("paper limits, ×1", Limits::paper(), 1.0),
        ("paper limits, ×3", Limits::paper(), 3.0),
        ("paper limits, ×10", Limits::paper(), 10.0),
    ] {
        let mut controller = Controller::new(gains, ts, seat.actuator, limits, DEFAULT_CORNER_HZ)?;
        let run = sensors.simulate(
            &mut controller,
            60_000,
            5_000,
            scale,
            &mut GaussianSource::new(2026),
        )?;
        println!(
            "| simulated, {label} | {:.3} | {:.2} | {:.3} | {:.0} | {:.1} % | {:.1} % | {:.1} % |",
            run.rms.hip_accel,
            1e3 * run.rms.stroke,
            run.rms.voltage,
            run.rms.force,
            100.0 * run.guard_off,
            100.0 * run.voltage_limited,
            100.0 * run.force_limited
        );
        let _ = writeln!(
            csv,
            "{label},{},{},{},{},{},{},{}",
            run.rms.hip_accel,
            run.rms.stroke,
            run.rms.voltage,
            run.rms.force,
            run.guard_off,
            run.voltage_limited,
            run.force_limited
        );
        runs.push((label, run));
    }
    std::fs::write(out.join("rms.csv"), csv)?;
    for (label, run) in &runs {
        let stem = label.replace([',', '×', ' '], "_").replace("__", "_");
        write_series(&out.join(format!("series_{stem}.csv")), run)?;
    }
    plot(&out.join("time_series.svg"), &runs)?;
    println!("\nWritten to {}", out.display());
    Ok(())
}

fn write_series(path: &Path, run: &LoopRun) -> Result<(), Box<dyn Error>> {
    let mut s = String::from("t_s,hip_m_s2,stroke_m,voltage_V,force_N\n");
    // Every 5th sample of the first 10 s keeps the files small.
    for k in (0..run.t.len().min(10_000)).step_by(5) {
        let _ = writeln!(
            s,
            "{},{},{},{},{}",
            run.t[k], run.hip_accel[k], run.stroke[k], run.voltage[k], run.force[k]
        );
    }
    std::fs::write(path, s)?;
    Ok(())
}

fn plot(path: &Path, runs: &[(&str, LoopRun)]) -> Result<(), Box<dyn Error>> {
    let root = SVGBackend::new(path, (1200, 900)).into_drawing_area();
    root.fill(&WHITE)?;
    let rows = root.split_evenly((3, 1));
    let colors = [RGBColor(120, 120, 120), BLUE, RGBColor(0, 150, 0), RED];
    type Pick = fn(&LoopRun, usize) -> f64;
    let panels: [(&str, &str, Pick); 3] = [
        ("stroke y1 − z", "mm", |r, k| 1e3 * r.stroke[k]),
        ("motor voltage v", "V", |r, k| r.voltage[k]),
        ("actuator force u", "N", |r, k| r.force[k]),
    ];
    let window = 3000; // the first 3 s
    for (area, (title, unit, pick)) in rows.iter().zip(panels.iter()) {
        let lim = runs
            .iter()
            .flat_map(|(_, r)| (0..window.min(r.t.len())).map(move |k| pick(r, k).abs()))
            .fold(0.0f64, f64::max)
            * 1.1;
        let mut chart = ChartBuilder::on(area)
            .caption(format!("{title} [{unit}]"), ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..3.0, -lim..lim)?;
        chart.configure_mesh().x_desc("t [s]").draw()?;
        for ((label, run), color) in runs.iter().zip(colors) {
            chart
                .draw_series(LineSeries::new(
                    (0..window.min(run.t.len())).map(|k| (run.t[k], pick(run, k))),
                    &color,
                ))?
                .label(*label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}
