//! The composite protocol reports its setup before the first iteration (on a fine mesh each
//! setup step takes seconds to minutes).

use minimize::{relax_composite, Progress, Protocol};

/// Every setup step is reported, in order, before the first iteration and stage record.
#[test]
fn setup_steps_are_reported_before_the_first_iteration() {
    let spec = mesh::CompositeSpec::new(1.0, 0.08, 600);
    let protocol = Protocol::new(spec, 1e-1, 0.4, 0.99);
    let mut events: Vec<String> = Vec::new();
    let r = relax_composite(&protocol, &mut |p| {
        let event = match p {
            Progress::Setup(what) => what.to_string(),
            Progress::Iteration(..) => "iteration".to_string(),
            Progress::Stage(_) => "stage".to_string(),
        };
        if events.last() != Some(&event) {
            events.push(event);
        }
    })
    .unwrap();
    assert!(r.outcome.state.step < 1e-9);
    let setup = [
        "meshing",
        "start shape",
        "energy terms and constraints",
        "Hessian pattern and symbolic factorisation",
    ];
    assert_eq!(&events[..4], &setup, "{events:?}");
    assert_eq!(events[4], "iteration", "{events:?}");
    assert!(events.iter().any(|e| e == "stage"), "{events:?}");
}
