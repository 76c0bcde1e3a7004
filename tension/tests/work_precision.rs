//! The work-precision report (issue item 10): every case runs, nothing is NaN, no case needs more
//! than 1e5 steps, every property check holds, and the errors fall with the tolerance.

use tension::work_precision::{WorkPrecisionRow, MAX_STEPS};
use tension::*;

fn rows<'a>(r: &'a WorkPrecisionReport, case: &str, method: &str) -> Vec<&'a WorkPrecisionRow> {
    r.rows
        .iter()
        .filter(|x| x.case.starts_with(case) && x.method == method)
        .collect()
}

#[test]
fn work_precision_report_runs_every_case_and_checks_hold() {
    let r = work_precision_report(&WorkPrecisionConfig {
        min_timing_s: 0.0,
        ..Default::default()
    })
    .unwrap();
    // 10 cases × 3 methods × 10 tolerances
    assert_eq!(r.rows.len(), 300);
    for row in &r.rows {
        assert!(row.steps <= MAX_STEPS, "{row:?}");
        match row.error {
            Some(e) => assert!(e.is_finite() && e < 1.0, "{row:?}"),
            // only the explicit method on the stiff 0.1 µm case is skipped
            None => assert!(row.method == "dopri5" && row.case.starts_with("D = 0.1")),
        }
    }
    assert!(r.all_checks_passed(), "{}", r.to_markdown());
    // the quasi-steady limit is checked for the fast-relaxing cases
    for case in ["D = 0.1 µm", "D = 1 µm", "0.003 °C/min"] {
        assert!(
            r.checks
                .iter()
                .any(|c| c.case.starts_with(case) && c.property.contains("quasi-steady")),
            "{case}"
        );
    }

    // (a) closed form of eq 5 with φs = 0, tightest tolerance: 1e-10 relative for every method
    for m in ["convolution", "rodas4", "dopri5"] {
        let last = rows(&r, "(a)", m).last().unwrap().error.unwrap();
        assert!(last < 1e-10, "{m}: {last:e}");
    }
    // the general integrator's error falls as the tolerance falls over the whole ladder, down to
    // the ~1e-12 floor of the reference comparison; at the loosest tolerances the output stops
    // (every 1 K) cap the step, so the error there may stay flat (allow 10%)
    for case in ["(a)", "(b)"] {
        let e: Vec<f64> = rows(&r, case, "rodas4")
            .iter()
            .map(|x| x.error.unwrap())
            .collect();
        for w in e.windows(2) {
            assert!(w[1] <= 1.1 * w[0] || w[1] < 1e-11, "{case}: {e:?}");
        }
        assert!(e[e.len() - 1] < 1e-5 * e[0], "{case}: {e:?}");
    }
    let md = r.to_markdown();
    assert!(md.contains("| case | method | rtol |"));
    let csv = r.to_csv();
    assert_eq!(csv.lines().count(), 301);
    assert!(csv.starts_with("case,method,rtol,error,steps,rhs_evaluations,seconds,note"));
}
