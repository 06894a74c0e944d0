//! The example robots: nominal postures away from singularity, and the synthesis accepts them in both
//! arrangements.
use isocomp::classify::ClassifyParams;
use isocomp::examples;
use isocomp::mapping::{jacobian_cond, JointStiffness};
use isocomp::synthesis::{synthesize, Arrangement, SynthesisParams, Target};
use nalgebra::Point3;

#[test]
fn nominal_postures_are_well_conditioned_and_synthesize() {
    for ex in examples::all() {
        let j = ex.arm.jacobian(&ex.q, &Point3::origin()).unwrap();
        let cond = jacobian_cond(&j);
        assert!(cond < 50.0, "{}: cond(J) = {cond}", ex.name);
        let kp = JointStiffness::diagonal(&ex.kp).unwrap();
        for arrangement in [Arrangement::Parallel, Arrangement::Serial] {
            let s = synthesize(
                &ex.arm,
                &ex.q,
                &kp,
                &Target::local(ex.cd, ex.cr),
                arrangement,
                &SynthesisParams::default(),
            )
            .unwrap_or_else(|e| panic!("{} {arrangement:?}: {e}", ex.name));
            assert!(
                s.report(&ClassifyParams::default()).unwrap().stable,
                "{} {arrangement:?}",
                ex.name
            );
            let err = (s.realise().unwrap().c.matrix - s.target.compliance.matrix).norm()
                / s.target.compliance.matrix.norm();
            assert!(err < 1e-12, "{} {arrangement:?}: {err}", ex.name);
        }
    }
}

#[test]
fn by_name_matches_the_constructors() {
    assert_eq!(
        examples::by_name("puma"),
        Some(examples::puma_verotti2016())
    );
    assert_eq!(examples::by_name("panda"), Some(examples::panda()));
    assert_eq!(examples::by_name("xarm7"), Some(examples::xarm7()));
    assert_eq!(examples::by_name("PUMA"), None);
}
