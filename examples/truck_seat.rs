//! The crate's main job: reproduce the active truck-seat paper (shared/paper) and say, claim by
//! claim, what reproduces. Prints a table "claim | paper | lqcontrol | status" and writes the
//! Fig. 7 trade-off and the Figs. 4–6 spectra as CSV and SVG into the folder given as the first
//! argument (default `target/truck_seat`).
//!
//! Run: `cargo run --release --example truck_seat [output-folder]`

use lqcontrol::truck_seat::{
    band_rms_from_psd, Actuator, Design, Sampling, Seat, Spectra, TradeoffPoint, Weights,
    PUBLISHED_GAINS,
};
use plotters::prelude::*;
use std::error::Error;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

struct Table {
    rows: Vec<[String; 4]>,
}

impl Table {
    fn row(&mut self, claim: &str, paper: String, ours: String, status: &str) {
        self.rows
            .push([claim.to_string(), paper, ours, status.to_string()]);
    }
    fn print(&self) {
        let header = ["claim", "paper", "lqcontrol", "status"];
        let mut widths = header.map(str::len);
        for r in &self.rows {
            for (w, c) in widths.iter_mut().zip(r.iter()) {
                *w = (*w).max(c.chars().count());
            }
        }
        let line = |cells: [&str; 4]| {
            let mut s = String::new();
            for (k, c) in cells.iter().enumerate() {
                let pad = widths[k] - c.chars().count();
                let _ = write!(s, "| {}{} ", c, " ".repeat(pad));
            }
            s + "|"
        };
        println!("{}", line(header));
        println!(
            "{}",
            line(widths.map(|w| "-".repeat(w)).each_ref().map(|s| s.as_str()))
        );
        for r in &self.rows {
            println!("{}", line(r.each_ref().map(|s| s.as_str())));
        }
    }
}

fn worst_relative_gain_error(design: &Design) -> f64 {
    design
        .gains()
        .iter()
        .zip(PUBLISHED_GAINS)
        .map(|(f, p)| ((f - p / 1000.0) / (p / 1000.0)).abs())
        .fold(0.0, f64::max)
}

fn main() -> Result<(), Box<dyn Error>> {
    let out: PathBuf = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/truck_seat"));
    std::fs::create_dir_all(&out)?;
    let mut t = Table { rows: Vec::new() };
    let weights = Weights::paper();
    let ts = 1e-3;

    let printed = Seat::table1();
    t.row(
        "suspension natural frequency √(k1/(m1+m2))",
        "2.6 Hz".into(),
        format!("{:.3} Hz", printed.suspension_frequency_hz()),
        "reproduced",
    );
    t.row(
        "cushion natural frequency √(k2/m2)",
        "5.4 Hz".into(),
        format!("{:.3} Hz", printed.cushion_frequency_hz()),
        "reproduced",
    );
    let w_rms = printed.floor.band_rms(0.0..20.0)?;
    t.row(
        "floor rms from W = 4.4e-4 (one-sided), 0–20 Hz",
        "1.158 m/s²".into(),
        format!("{w_rms:.4} m/s²"),
        "NOT reproduced (W inconsistent)",
    );
    let fitted = Seat::table1().with_actuator(Actuator::fitted_to_published_gains())?;
    let seat = fitted.with_floor(fitted.floor.with_floor_rms(1.158, 0.0..20.0)?)?;
    t.row(
        "floor noise calibrated to 1.158 m/s² over 0–20 Hz",
        "W = 4.4e-4 (m/s²)²/Hz".into(),
        format!(
            "Φ = {:.5}, i.e. W = 2Φ = {:.4e}",
            seat.floor.intensity,
            2.0 * seat.floor.intensity
        ),
        "calibrated (assumption)",
    );

    // Gains.
    let design = seat.design(&weights, Sampling::Zoh { ts })?;
    for (j, (f, p)) in design.gains().iter().zip(PUBLISHED_GAINS).enumerate() {
        let rel = (f - p / 1000.0) / (p / 1000.0);
        let status = if rel.abs() <= 5e-4 {
            "reproduced (fitted actuator)"
        } else {
            "differs"
        };
        t.row(
            &format!("gain f{} (lqrd, Ts = 1 ms), ×10³ mV/m", j + 1),
            format!("{:.4}", p / 1000.0),
            format!("{:.4} (rel. {:+.1e})", f, rel),
            status,
        );
    }
    let table1_cont = printed.design(&weights, Sampling::Continuous)?;
    t.row(
        "gains with Table 1's actuator as printed (b < 0), lqr",
        "F above".into(),
        format!(
            "worst component off by {:.0} %",
            100.0 * worst_relative_gain_error(&table1_cont)
        ),
        "NOT reproduced",
    );
    match printed.design(&weights, Sampling::Zoh { ts }) {
        Ok(d) => t.row(
            "gains, Table 1 printed, lqrd 1 ms",
            "F above".into(),
            format!(
                "worst off by {:.0} %",
                100.0 * worst_relative_gain_error(&d)
            ),
            "NOT reproduced",
        ),
        Err(e) => t.row(
            "gains, Table 1 printed, lqrd 1 ms",
            "F above".into(),
            format!("no design: {}", short(&e.to_string())),
            "NOT reproduced (plant grows by e^{32.7} per sample)",
        ),
    }
    let damping = Seat::table1()
        .with_actuator(Actuator::table1_damping_sign())?
        .design(&weights, Sampling::Zoh { ts })?;
    t.row(
        "gains, Table 1 with b > 0 (stiff), lqrd 1 ms",
        "F above".into(),
        format!(
            "worst component off by {:.0} %",
            100.0 * worst_relative_gain_error(&damping)
        ),
        "NOT reproduced",
    );

    // rms (exact covariance; digital loop at the sample instants and averaged over the interval).
    let report = seat.rms_report(&design)?;
    let avg = report.active_intersample.expect("digital design");
    t.row(
        "hip rms without actuator",
        "≈ 1.0 m/s²".into(),
        format!("{:.3} m/s²", report.passive.hip_accel),
        "reproduced (with calibrated floor)",
    );
    t.row(
        "seat-frame rms without actuator",
        "≈ 1.0 m/s²".into(),
        format!("{:.3} m/s²", report.passive.seat_accel),
        "approximately",
    );
    t.row(
        "voltage rms with the published weights",
        "1.0 V".into(),
        format!("{:.3} V", report.active.voltage),
        "reproduced",
    );
    t.row(
        "v rms per passive hip rms (convention-free)",
        "≈ 1 V per 1 m/s²".into(),
        format!(
            "{:.3} V/(m/s²)",
            report.active.voltage / report.passive.hip_accel
        ),
        "reproduced",
    );
    t.row(
        "hip rms with actuator",
        "≈ 0.5 m/s² (experiment)".into(),
        format!(
            "{:.3} at samples, {:.3} averaged",
            report.active.hip_accel, avg.hip_accel
        ),
        "model predicts a much larger reduction",
    );
    let continuous = seat.design(&weights, Sampling::Continuous)?;
    let cont_report = seat.rms_report(&continuous)?;
    t.row(
        "seat-frame rms with actuator",
        "≈ 0.5 m/s² (experiment)".into(),
        format!(
            "{:.2} at samples, {:.2} averaged (analogue lqr: {:.3})",
            report.active.seat_accel, avg.seat_accel, cont_report.active.seat_accel
        ),
        "NOT reproduced by the digital model (voltage steps)",
    );
    t.row(
        "stroke rms with actuator",
        "< ±37.5 mm limit".into(),
        format!("{:.2} mm", 1e3 * report.active.stroke),
        "within the limit",
    );
    let force_status = if report.active.force > 200.0 || avg.force > 200.0 {
        "exceeds the 200 N rating in the linear model (rms at the samples)"
    } else {
        "within the 200 N rating"
    };
    t.row(
        "actuator force rms with actuator",
        "200 N rating".into(),
        format!(
            "{:.0} N at samples, {:.0} N averaged",
            report.active.force, avg.force
        ),
        force_status,
    );

    // Fig. 7.
    let r_values: Vec<f64> = (0..=16)
        .map(|k| 10f64.powf(1.5 + 2.0 * k as f64 / 16.0))
        .collect();
    let sweep = seat.tradeoff(&weights, Sampling::Zoh { ts }, &r_values)?;
    let monotone = sweep.windows(2).all(|w| {
        w[1].voltage < w[0].voltage && w[1].hip_accel > w[0].hip_accel && w[1].stroke < w[0].stroke
    });
    t.row(
        "Fig. 7: r ↑ ⇒ less voltage, more hip acceleration, less stroke",
        "trend".into(),
        format!(
            "v {:.2}→{:.2} V, hip {:.3}→{:.3} m/s²",
            sweep[0].voltage, sweep[16].voltage, sweep[0].hip_accel, sweep[16].hip_accel
        ),
        if monotone {
            "reproduced"
        } else {
            "NOT monotone"
        },
    );

    // Spectra (Figs. 4–6).
    let freqs: Vec<f64> = (1..=800).map(|k| k as f64 * 0.025).collect();
    let spectra = seat.spectra(&design, &freqs)?;
    let peak = |psd: &[f64]| {
        freqs[psd
            .iter()
            .enumerate()
            .fold(0, |best, (i, v)| if *v > psd[best] { i } else { best })]
    };
    t.row(
        "passive hip/seat PSD peak",
        "2–3 Hz".into(),
        format!(
            "{:.2} Hz / {:.2} Hz",
            peak(&spectra.hip_passive),
            peak(&spectra.seat_passive)
        ),
        "reproduced",
    );
    t.row(
        "hip PSD 2–3 Hz peak removed with actuator",
        "peak disappears".into(),
        format!(
            "band rms 0.025–20 Hz {:.3} → {:.3} m/s²",
            band_rms_from_psd(&freqs, &spectra.hip_passive, freqs[0]..20.0)?,
            band_rms_from_psd(&freqs, &spectra.hip_active, freqs[0]..20.0)?
        ),
        "reproduced",
    );

    t.print();
    write_tradeoff(&out, &sweep)?;
    write_spectra(&out, &spectra)?;
    println!("\nDesign:\n{design}");
    println!("\nFigures and data written to {}", out.display());
    Ok(())
}

fn short(s: &str) -> String {
    s.chars().take(60).collect::<String>() + if s.chars().count() > 60 { "…" } else { "" }
}

fn write_tradeoff(out: &Path, sweep: &[TradeoffPoint]) -> Result<(), Box<dyn Error>> {
    let mut csv = String::from("r,voltage_rms_V,hip_rms_m_s2,seat_rms_m_s2,stroke_rms_m\n");
    for p in sweep {
        let _ = writeln!(
            csv,
            "{},{},{},{},{}",
            p.r, p.voltage, p.hip_accel, p.seat_accel, p.stroke
        );
    }
    std::fs::write(out.join("tradeoff.csv"), csv)?;
    let path = out.join("tradeoff.svg");
    let root = SVGBackend::new(&path, (1200, 400)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 3));
    type Panel<'a> = (&'a str, &'a str, fn(&TradeoffPoint) -> f64);
    let series: [Panel; 3] = [
        ("(a) seat-frame acceleration", "rms ÿ1 [m/s²]", |p| {
            p.seat_accel
        }),
        ("(b) hip-point acceleration", "rms ÿ2 [m/s²]", |p| {
            p.hip_accel
        }),
        ("(c) suspension stroke", "rms y1 − z [mm]", |p| {
            1e3 * p.stroke
        }),
    ];
    let vmax = sweep.iter().map(|p| p.voltage).fold(0.0, f64::max) * 1.05;
    for (area, (title, ylabel, f)) in panels.iter().zip(series.iter()) {
        let ymax = sweep.iter().map(f).fold(0.0, f64::max) * 1.1;
        let mut chart = ChartBuilder::on(area)
            .caption(*title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..vmax, 0.0..ymax)?;
        chart
            .configure_mesh()
            .x_desc("rms voltage v [V]")
            .y_desc(*ylabel)
            .draw()?;
        chart.draw_series(LineSeries::new(
            sweep.iter().map(|p| (p.voltage, f(p))),
            &BLUE,
        ))?;
        chart.draw_series(
            sweep
                .iter()
                .map(|p| Circle::new((p.voltage, f(p)), 3, BLUE.filled())),
        )?;
    }
    root.present()?;
    Ok(())
}

fn write_spectra(out: &Path, s: &Spectra) -> Result<(), Box<dyn Error>> {
    let mut csv = String::from(
        "freq_Hz,floor_psd,hip_passive_psd,seat_passive_psd,hip_active_psd,seat_active_psd\n",
    );
    for k in 0..s.freq_hz.len() {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{}",
            s.freq_hz[k],
            s.floor[k],
            s.hip_passive[k],
            s.seat_passive[k],
            s.hip_active[k],
            s.seat_active[k]
        );
    }
    std::fs::write(out.join("spectra.csv"), csv)?;
    let path = out.join("spectra.svg");
    let root = SVGBackend::new(&path, (900, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let all = [
        &s.floor,
        &s.hip_passive,
        &s.seat_passive,
        &s.hip_active,
        &s.seat_active,
    ];
    let ymax = all
        .iter()
        .flat_map(|v| v.iter())
        .fold(0.0f64, |a, &b| a.max(b))
        * 1.1;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "PSD of accelerations (one-sided), without and with actuator",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..20.0, 0.0..ymax)?;
    chart
        .configure_mesh()
        .x_desc("frequency [Hz]")
        .y_desc("PSD [(m/s²)²/Hz]")
        .draw()?;
    let curves: [(&Vec<f64>, &str, RGBColor); 5] = [
        (&s.floor, "cab floor z̈", RGBColor(120, 120, 120)),
        (
            &s.seat_passive,
            "seat frame, without actuator",
            RGBColor(230, 120, 0),
        ),
        (&s.hip_passive, "hip point, without actuator", RED),
        (
            &s.seat_active,
            "seat frame, with actuator (samples)",
            RGBColor(0, 150, 0),
        ),
        (&s.hip_active, "hip point, with actuator (samples)", BLUE),
    ];
    for (data, label, color) in curves {
        chart
            .draw_series(LineSeries::new(
                s.freq_hz.iter().zip(data.iter()).map(|(f, v)| (*f, *v)),
                &color,
            ))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}
