use lqcontrol::truck_seat::*;
fn main() {
    let seat = Seat::table1().with_actuator(Actuator::fitted_to_published_gains()).unwrap();
    let seat = seat.with_floor(seat.floor.with_floor_rms(1.158, 0.0..20.0).unwrap()).unwrap();
    println!("phi {}", seat.floor.intensity);
    for s in [Sampling::Continuous, Sampling::Zoh { ts: 1e-3 }] {
        let d = seat.design(&Weights::paper(), s).unwrap();
        let r = seat.rms_report(&d).unwrap();
        println!("{r:#?}");
    }
    let d = seat.design(&Weights::paper(), Sampling::Zoh { ts: 1e-3 }).unwrap();
    let f: Vec<f64> = (1..=400).map(|k| k as f64 * 0.05).collect();
    let sp = seat.spectra(&d, &f).unwrap();
    println!("hip active band rms {} passive {}", band_rms_from_psd(&f, &sp.hip_active, 0.0..20.0), band_rms_from_psd(&f, &sp.hip_passive, 0.0..20.0));
    let rs: Vec<f64> = (0..=8).map(|k| 10f64.powf(1.5 + 0.25 * k as f64)).collect();
    for p in seat.tradeoff(&Weights::paper(), Sampling::Zoh { ts: 1e-3 }, &rs).unwrap() { println!("{p:?}"); }
}
