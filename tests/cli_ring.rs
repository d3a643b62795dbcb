//! The `ring` and `simulate` subcommands, through the binary.
#![cfg(feature = "cli")]

mod common;
use common::oracle;

#[test]
fn ring_prints_the_exact_fraction() {
    // DESIGN.md 2.4: parallel, L = 10, N = 5, p = 1/2 has J = 535/3340 = 107/668.
    let (code, out, _) = oracle(&[
        "ring", "--model", "parallel", "--L", "10", "--N", "5", "--p", "1/2",
    ]);
    assert_eq!(code, 0);
    let mut lines = out.lines();
    assert_eq!(
        lines.next(),
        Some("model,L,N,p,flow_exact,flow_decimal,flow_limit,difference")
    );
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        row[..6],
        [
            "parallel",
            "10",
            "5",
            "0.5",
            "107/668",
            "0.16017964071856287"
        ]
    );
    // J_inf = (1 - sqrt(1/2))/2 = 0.146446609406726237799...; difference = J - J_inf.
    assert_eq!(row[6], "0.14644660940672624");
    assert_eq!(row[7], "0.013733031311836636");
}

#[test]
fn ring_takes_every_rule() {
    for model in [
        "random-sequential",
        "parallel",
        "backward-ordered",
        "forward-ordered",
        "sublattice-parallel",
        "backward-sweep",
        "forward-sweep",
        "shuffled",
    ] {
        let (code, out, err) = oracle(&[
            "ring", "--model", model, "--L", "6", "--N", "3", "--p", "2/5",
        ]);
        assert_eq!(code, 0, "{model}: {err}");
        assert_eq!(out.lines().count(), 2, "{model}");
    }
    // The sweep of DESIGN.md 2.4: backward sweep, L = 6, N = 3, p = 2/5 gives
    // p N (L-N) / ((L-1)(L - p N)) = (18/5) / (5 * 24/5) = 3/20.
    let (_, out, _) = oracle(&[
        "ring",
        "--model",
        "backward-sweep",
        "--L",
        "6",
        "--N",
        "3",
        "--p",
        "2/5",
    ]);
    assert!(out.contains(",0.15,0.15,"), "{out}");
}

#[test]
fn bad_input_exits_2_with_nothing_on_stdout() {
    for (args, needle) in [
        (
            vec!["ring", "--model", "parallel", "--L", "5", "--N", "6"],
            "N = 6",
        ),
        (
            vec!["ring", "--model", "parallel", "--L", "0", "--N", "0"],
            "L = 0",
        ),
        (
            vec![
                "ring", "--model", "parallel", "--L", "5", "--N", "2", "--p", "0",
            ],
            "p = 0",
        ),
        (
            vec![
                "ring", "--model", "parallel", "--L", "5", "--N", "2", "--p", "1.5",
            ],
            "p = 1.5",
        ),
        (
            vec![
                "ring",
                "--model",
                "sublattice-parallel",
                "--L",
                "5",
                "--N",
                "2",
            ],
            "L = 5",
        ),
        (
            vec!["ring", "--model", "shuffled", "--L", "11", "--N", "2"],
            "L = 11",
        ),
        (
            vec!["ring", "--model", "nope", "--L", "5", "--N", "2"],
            "nope",
        ),
        (
            vec![
                "simulate", "--model", "parallel", "--L", "5", "--N", "6", "--steps", "3",
            ],
            "N = 6",
        ),
        (
            vec![
                "simulate", "--model", "parallel", "--L", "0", "--N", "0", "--steps", "3",
            ],
            "L = 0",
        ),
        (
            vec![
                "simulate", "--model", "parallel", "--L", "5", "--N", "2", "--steps", "0",
            ],
            "steps = 0",
        ),
        (
            vec![
                "simulate",
                "--model",
                "parallel",
                "--L",
                "5",
                "--N",
                "2",
                "--steps",
                "3",
                "--replicas",
                "0",
            ],
            "replicas = 0",
        ),
        (
            vec![
                "simulate", "--model", "parallel", "--L", "5", "--N", "2", "--p", "2", "--steps",
                "3",
            ],
            "p = 2",
        ),
        (
            vec![
                "simulate",
                "--model",
                "sublattice-parallel",
                "--L",
                "7",
                "--N",
                "2",
                "--steps",
                "3",
            ],
            "L = 7",
        ),
        (
            vec![
                "simulate",
                "--model",
                "parallel",
                "--L",
                "100000000000",
                "--N",
                "2",
                "--steps",
                "3",
            ],
            "L = 100000000000",
        ),
    ] {
        let (code, out, err) = oracle(&args);
        assert_eq!(code, 2, "{args:?}");
        assert!(out.is_empty(), "{args:?}: {out}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn simulate_is_byte_identical_for_the_same_arguments() {
    let args = [
        "simulate",
        "--model",
        "parallel",
        "--L",
        "200",
        "--N",
        "60",
        "--p",
        "0.9",
        "--steps",
        "200",
        "--replicas",
        "3",
        "--seed",
        "7",
    ];
    let (code, a, _) = oracle(&args);
    assert_eq!(code, 0);
    let (_, b, _) = oracle(&args);
    assert_eq!(a, b);
    assert_eq!(a.lines().next(), Some("replica,seed,steps,hops,flow"));
    assert_eq!(a.lines().count(), 4);
    // Another seed gives another run.
    let mut other = args;
    other[14] = "8";
    assert_ne!(oracle(&other).1, a);
}

#[test]
fn simulate_shuffled_is_near_its_exact_flow() {
    // Exact: `asep-oracle ring --model shuffled --L 10 --N 3 --p 1/2` gives
    // 88956909955/683522645136 = 0.1301454... A two-sided t-test on the 20 replica means
    // at the false-alarm rate ALPHA (fixed seed, so deterministic).
    const ALPHA: f64 = 1e-4;
    let (code, out, _) = oracle(&[
        "simulate",
        "--model",
        "shuffled",
        "--L",
        "10",
        "--N",
        "3",
        "--p",
        "0.5",
        "--steps",
        "20000",
        "--replicas",
        "20",
        "--seed",
        "3",
    ]);
    assert_eq!(code, 0);
    let flows: Vec<f64> = out
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    let r = flows.len() as f64;
    let mean = flows.iter().sum::<f64>() / r;
    let var = flows.iter().map(|f| (f - mean) * (f - mean)).sum::<f64>() / (r - 1.0);
    let t = (mean - 88956909955.0 / 683522645136.0) / (var / r).sqrt();
    use statrs::distribution::{ContinuousCDF, StudentsT};
    let t_crit = StudentsT::new(0.0, 1.0, r - 1.0)
        .unwrap()
        .inverse_cdf(1.0 - ALPHA / 2.0);
    assert!(t.abs() < t_crit, "mean {mean}, t = {t}, critical {t_crit}");
}

#[test]
fn road_follows_design_2_7() {
    // l = 993 m, c = 7.5 m, nu = 1: L = 67 (plain rounding of 66.45 would give 66 and a
    // cell of 15.05 m > 2c); the one vehicle at p = 0.9 on 67 cells has J = 0.9 / 67.
    let (code, out, _) = oracle(&["road", "--length", "993", "--vehicles", "1", "--p", "0.9"]);
    assert_eq!(code, 0);
    let row: Vec<&str> = out.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[4], "67");
    assert_eq!(row[5], (993.0f64 / 67.0).to_string());
    assert_eq!(row[12], (0.9f64 / 67.0).to_string());
    let (code, out, err) = oracle(&["road", "--length", "750", "--vehicles", "100"]);
    assert_eq!((code, out.as_str()), (2, ""));
    assert!(err.contains("nu = 100"), "{err}");
}
