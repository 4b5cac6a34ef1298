//! Every rejection path of the core, each asserting its specific error (issue 2).

use accalib_core::{
    CalibrateRequest, Error, IterationOptions, Observations, Plan, PriorBudget, Sample, Simulation,
    calibrate, iterate, simulate,
};

fn ideal(plan: &Plan, g: f64) -> Vec<[f64; 3]> {
    plan.directions()
        .iter()
        .map(|n| [g * n[0], g * n[1], g * n[2]])
        .collect()
}

#[test]
fn nan_and_infinite_readings() {
    let plan = Plan::optimal18();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut r = ideal(&plan, 9.81);
        r[11][2] = bad;
        let e = Observations::from_means(&plan, &r, 9.81).unwrap_err();
        assert!(matches!(e, Error::NonFinite { .. }), "{e:?}");
        assert!(e.to_string().contains("position 12, axis a3"), "{e}");
    }
}

#[test]
fn directions_that_are_not_unit_vectors() {
    let plan = Plan::optimal18();
    let obs = Observations::from_means(&plan, &ideal(&plan, 9.81), 9.81).unwrap();
    let mut d: Vec<[f64; 3]> = plan.directions();
    d[4] = [0.0, 0.0, 0.98];
    let e = obs.clone().with_directions(&d).unwrap_err();
    assert!(
        matches!(e, Error::NotUnitDirection { position: 5, .. }),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .contains("norm 0.980000, not 1 (tolerance 1e-3)"),
        "{e}"
    );
    // Within the tolerance the direction is renormalised.
    d[4] = [0.0, 0.0, 0.9995];
    let ok = obs.with_directions(&d).unwrap();
    assert_eq!(ok.positions()[4].direction, [0.0, 0.0, 1.0]);
}

#[test]
fn reading_count_that_does_not_match_the_plan() {
    let plan = Plan::optimal18();
    let r = ideal(&Plan::six(), 9.81);
    let e = Observations::from_means(&plan, &r, 9.81).unwrap_err();
    assert_eq!(
        e.to_string(),
        "number of readings for plan `optimal18`: expected 18, found 6; give one mean reading per plan position, in plan order (or raw samples with position labels)"
    );
}

#[test]
fn readings_far_from_g_are_a_unit_mix_up() {
    let plan = Plan::six();
    let e = Observations::from_means(&plan, &ideal(&plan, 1.0), 9.80665).unwrap_err();
    assert!(matches!(e, Error::UnitMismatch { .. }));
    assert!(
        e.to_string()
            .contains("look like they are in g: pass g = 1"),
        "{e}"
    );
    let e = Observations::from_means(&plan, &ideal(&plan, 9.81), 1.0).unwrap_err();
    assert!(
        e.to_string().contains("in m/s² while g' was given in g"),
        "{e}"
    );
    let e = Observations::from_means(&plan, &ideal(&plan, 1000.0), 9.80665).unwrap_err();
    assert!(e.to_string().contains("in mg: pass g = 1000"), "{e}");
    let e = Observations::from_means(&plan, &ideal(&plan, 4096.0), 9.80665).unwrap_err();
    assert!(e.to_string().contains("ADC counts"), "{e}");
}

#[test]
fn duplicated_positions_name_the_unidentified_parameter() {
    let plan = Plan::six();
    let obs = Observations::from_means(&plan, &ideal(&plan, 9.81), 9.81).unwrap();
    // The operator put +p2 up twice instead of +p2, −p2.
    let mut d: Vec<[f64; 3]> = plan.directions();
    d[3] = d[2];
    let obs = obs.with_directions(&d).unwrap();
    let e = iterate(&obs, &IterationOptions::default()).unwrap_err();
    match &e {
        Error::NotIdentifiable { parameters, .. } => {
            assert_eq!(parameters, &["bias_2", "scale_error_2"])
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("duplicated positions"), "{e}");
    // A user plan that never turns p3 down cannot give bias 3 and scale 3.
    let d: Vec<[f64; 3]> = vec![
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, 1.0],
    ];
    let plan = Plan::from_directions("no -p3", &d).unwrap();
    let obs = Observations::from_means(&plan, &ideal(&plan, 9.81), 9.81).unwrap();
    let e = iterate(&obs, &IterationOptions::default()).unwrap_err();
    assert!(
        matches!(&e, Error::NotIdentifiable { parameters, .. } if parameters == &["bias_3", "scale_error_3"]),
        "{e}"
    );
}

#[test]
fn errors_beyond_the_method_range_diverge_with_a_message() {
    // A block with errors of up to 20 % on a stand up to 0.3 rad off: outside the method's range.
    let sim = Simulation::new(Plan::optimal18(), 5)
        .block_bound(0.2)
        .bias_bound(0.2)
        .stand_error(0.3);
    let data = simulate(&sim).unwrap();
    let closed = IterationOptions::default().estimator(accalib_core::Estimator::Closed);
    let e = iterate(&data.observations, &closed).unwrap_err();
    assert!(matches!(e, Error::Diverged { .. }), "{e:?}");
    assert!(
        e.to_string().contains("the method assumes small errors"),
        "{e}"
    );
    // Least squares on the same noise-free data reaches the exact fit, and it is the truth
    // (recorded: it converges in 15 iterations to |Z| ≈ 0.18).
    let fit = iterate(&data.observations, &IterationOptions::default()).unwrap();
    for i in 0..3 {
        assert!((fit.parameters.bias[i] - data.truth.bias[i]).abs() < 1e-6);
        assert!((fit.parameters.scale_error[i] - data.truth.scale_error[i]).abs() < 1e-6);
    }
}

#[test]
fn bad_options() {
    let plan = Plan::six();
    let obs = Observations::from_means(&plan, &ideal(&plan, 9.81), 9.81).unwrap();
    for opts in [
        IterationOptions::default().max_iterations(0),
        IterationOptions::default().min_iterations(101),
        IterationOptions::default().tolerance(f64::NAN),
        IterationOptions::default().tolerance(-1.0),
    ] {
        assert!(matches!(
            iterate(&obs, &opts),
            Err(Error::InvalidOption { .. })
        ));
    }
    for budget in [
        PriorBudget::default().noise(0.0),
        PriorBudget::default().noise(-1e-5),
        PriorBudget::default().stand_error(f64::NAN),
    ] {
        let req = CalibrateRequest::default().budget(Some(budget));
        let e = calibrate(&obs, &req).unwrap_err();
        assert!(matches!(e, Error::InvalidOption { .. }), "{e:?}");
    }
    // A per-axis noise bound with one axis out of range names the axis.
    let req = CalibrateRequest::default().budget(Some(
        accalib_core::BudgetSpec::from_data().noise([1e-5, 0.5, 1e-5]),
    ));
    let e = calibrate(&obs, &req).unwrap_err();
    assert!(matches!(e, Error::InvalidOption { .. }), "{e:?}");
    assert!(
        e.to_string()
            .contains("the budget's noise bound of axis 2 must be a number between 0 and 0.1"),
        "{e}"
    );
    let req = CalibrateRequest::default().budget(Some(
        accalib_core::BudgetSpec::from_data().noise([1e-5, 1e-5, 0.0]),
    ));
    let e = calibrate(&obs, &req).unwrap_err();
    assert!(
        e.to_string()
            .contains("the noise bound of axis 3 must be positive"),
        "{e}"
    );
}

#[test]
fn samples_with_and_without_directions_cannot_mix() {
    let plan = Plan::six();
    let mut samples: Vec<Sample> = ideal(&plan, 9.81)
        .into_iter()
        .enumerate()
        .map(|(s, r)| Sample {
            position: s + 1,
            reading: r,
            direction: None,
        })
        .collect();
    samples[2].direction = Some([0.0, 1.0, 0.0]);
    let e = Observations::from_samples(&plan, &samples, 9.81).unwrap_err();
    assert!(
        e.to_string().contains("for every sample or for none"),
        "{e}"
    );
}
