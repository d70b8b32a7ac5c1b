use super::*;

/// A free-test experiment of `team` with spring `k_s` measuring `f_hz` and `zeta`, on the
/// Table 1 bench otherwise.
pub(crate) fn free_run(team: &str, k: usize, k_s: f64, f_hz: f64, zeta: f64) -> ClassRun {
    let params = Params {
        k_s,
        ..Params::TABLE1
    };
    ClassRun {
        id: format!("{team}-{k_s}-{k}"),
        name: format!("release {k}"),
        team: team.to_string(),
        author: None,
        origin: Origin::Experiment,
        condition: Condition {
            test: TestKind::Free,
            k_s_n_m: Some(k_s),
            load_kg: None,
            rpm: None,
        },
        params: Some(params),
        measured: Measured {
            frequency_hz: Some(f_hz),
            damping_ratio: Some(zeta),
            ..Measured::default()
        },
        model: Some(ModelValues::of(&params, None)),
        fitted: None,
    }
}

fn runs(team: &str, k_s: f64, f_hz: &[f64]) -> Vec<ClassRun> {
    f_hz.iter()
        .enumerate()
        .map(|(k, f)| free_run(team, k, k_s, *f, 0.2))
        .collect()
}

#[test]
fn the_model_of_table_1_is_the_papers_body_mode() {
    // |λ|/2π of the reference values: 1.7652 Hz (k_s = 200), 2.4715 Hz (k_s = 400).
    let soft = ModelValues::of(&Params::TABLE1, None);
    let stiff = ModelValues::of(
        &Params {
            k_s: 400.0,
            ..Params::TABLE1
        },
        None,
    );
    assert!((soft.frequency_hz - 1.7652).abs() < 1e-4, "{soft:?}");
    assert!((stiff.frequency_hz - 2.4715).abs() < 1e-4, "{stiff:?}");
    assert!((soft.damping_ratio - 0.217).abs() < 1e-3);
    // A 1 kg load lowers the body mode.
    assert!(ModelValues::of(&Params::TABLE1, Some(1.0)).frequency_hz < soft.frequency_hz);
}

#[test]
fn three_teams_one_far_off_the_class() {
    let mut all = runs("B", 200.0, &[1.78, 1.80, 1.79, 1.81]);
    all.extend(runs("C", 205.0, &[2.30, 2.32]));
    all.extend(runs("A", 200.0, &[1.74, 1.76, 1.75, 1.77]));
    let summary = summarise(&all);
    let teams: Vec<&str> = summary.rows.iter().map(|r| r.team.as_str()).collect();
    assert_eq!(teams, ["A", "B", "C"]);
    let [a, b, c] = &summary.rows[..] else {
        panic!("three rows")
    };
    assert_eq!((a.runs, b.runs, c.runs), (4, 4, 2));
    // A: mean 1.755 Hz against the model's 1.7652 Hz.
    let f = a.frequency_hz.unwrap();
    assert!((f.mean - 1.755).abs() < 1e-12);
    let expected = 100.0 * (1.755 - 1.7652) / 1.7652;
    assert!((a.frequency_difference_pct.unwrap() - expected).abs() < 0.01);
    // C's spring is within 10 % of 200 N/m, so the three are compared: median of the
    // means 1.795, MAD |1.755 − 1.795| = 0.04 (the middle deviation), robust SD 0.0593.
    assert!(comparable(&a.condition, &c.condition));
    assert!((c.class_median_hz.unwrap() - 1.795).abs() < 1e-12);
    assert!(c.flags.far_from_class && c.flags.too_few_runs && c.flags.far_from_model);
    for row in [a, b] {
        assert_eq!(row.flags, Flags::default(), "{row:?}");
    }
}

#[test]
fn the_papers_bench_stands_out_on_its_stiff_spring() {
    // Both springs measure about 1.7 Hz where the model says 1.7652 and 2.4715 Hz.
    let mut all = runs("paper", 200.0, &[1.69, 1.70, 1.71]);
    all.extend(runs("paper", 400.0, &[1.70, 1.71, 1.69]));
    let summary = summarise(&all);
    let [soft, stiff] = &summary.rows[..] else {
        panic!("two rows")
    };
    assert_eq!(
        (soft.condition.k_s_n_m, stiff.condition.k_s_n_m),
        (Some(200.0), Some(400.0))
    );
    let soft_pct = soft.frequency_difference_pct.unwrap();
    let stiff_pct = stiff.frequency_difference_pct.unwrap();
    assert!((soft_pct - 100.0 * (1.70 - 1.7652) / 1.7652).abs() < 0.01);
    assert!((stiff_pct - 100.0 * (1.70 - 2.4715) / 2.4715).abs() < 0.01);
    assert!(!soft.flags.far_from_model);
    assert!(stiff.flags.far_from_model, "{stiff_pct}");
    assert!(!stiff.flags.too_few_runs);
}

#[test]
fn simulations_make_no_rows_and_conditions_split_a_team() {
    let mut all = runs("A", 200.0, &[1.75, 1.76, 1.77]);
    let mut simulated = free_run("A", 9, 200.0, 1.76, 0.2);
    simulated.origin = Origin::Simulation;
    all.push(simulated);
    let mut loaded = free_run("A", 5, 200.0, 1.5, 0.2);
    loaded.condition.load_kg = Some(1.0);
    all.push(loaded);
    let summary = summarise(&all);
    assert_eq!(summary.rows.len(), 2);
    assert_eq!(summary.rows[0].runs, 3);
    assert_eq!(summary.rows[1].condition.load_kg, Some(1.0));
    assert!(!comparable(
        &summary.rows[0].condition,
        &summary.rows[1].condition
    ));
}

#[test]
fn fits_are_averaged_over_the_runs_that_have_one() {
    let mut all = runs("A", 200.0, &[1.75, 1.76, 1.77]);
    all[0].fitted = Some(Fitted {
        k_s_n_m: Some(190.0),
        c_s_n_s_m: Some(7.0),
        f_c_s_n: Some(0.3),
    });
    all[2].fitted = Some(Fitted {
        k_s_n_m: Some(210.0),
        ..Fitted::default()
    });
    let row = &summarise(&all).rows[0];
    let k = row.fitted_k_s_n_m.unwrap();
    assert_eq!((k.n, k.mean), (2, 200.0));
    assert_eq!(row.fitted_f_c_s_n.unwrap().n, 1);
}
