//! The 13-digit oracles of `shared/docs/virtual-muscle.md`, from the equations, to 1e-9.

use recruit::muscle::virtual_muscle::activation::{af, inverse_af, nf};
use recruit::muscle::virtual_muscle::elements::{
    Pennation, SeriesElastic, force_length, force_velocity, pe1, pe2,
};
use recruit::muscle::virtual_muscle::{FibreSet, VirtualMuscleError};

fn close(got: f64, want: f64, what: &str) {
    assert!((got - want).abs() < 1e-9, "{what}: {got:.13} vs {want:.13}");
}

#[test]
fn af_oracles_for_every_set_at_optimal_length() {
    for set in [
        FibreSet::HumanSlow,
        FibreSet::HumanFast,
        FibreSet::HumanSuperSlow,
        FibreSet::Seed,
    ] {
        let p = set.parameters();
        close(af(&p, 1.0, 1.0, 1.0, 1.0), 0.5050079781666, set.name());
        close(af(&p, 2.0, 1.0, 1.0, 1.0), 0.9519595560547, set.name());
        close(af(&p, 0.5, 1.0, 1.0, 1.0), 0.1503215877096, set.name());
    }
    // Off L0 the types differ (doc: slow 0.113 / 0.785, fast 0.207 / 0.710 at L = 0.8 / 1.2).
    let s = FibreSet::HumanSlow.parameters();
    let f = FibreSet::HumanFast.parameters();
    assert!((af(&s, 1.0, 0.8, 1.0, 1.0) - 0.113).abs() < 5e-4);
    assert!((af(&s, 1.0, 1.2, 1.0, 1.0) - 0.785).abs() < 5e-4);
    assert!((af(&f, 1.0, 0.8, 1.0, 1.0) - 0.207).abs() < 5e-4);
    assert!((af(&f, 1.0, 1.2, 1.0, 1.0) - 0.710).abs() < 5e-4);
    assert_eq!(af(&s, 0.0, 1.0, 1.0, 1.0), 0.0);
    // n_f(1) = n_f0 for every set.
    close(nf(&s, 1.0), 2.11, "nf");
}

#[test]
fn inverse_af_inverts_af() {
    let p = FibreSet::HumanFast.parameters();
    for f in [0.05, 0.3, 1.0, 2.5] {
        for l in [0.8, 1.0, 1.15] {
            let a = af(&p, f, l, 1.0, 1.0);
            let (g, dg) = inverse_af(&p, a, l);
            assert!((g - f).abs() < 1e-10 * (1.0 + f), "{f} {l}: {g}");
            let h = 1e-6 * a;
            let fd = (inverse_af(&p, a + h, l).0 - inverse_af(&p, a - h, l).0) / (2.0 * h);
            assert!((dg - fd).abs() < 1e-6 * dg.abs(), "{dg} {fd}");
        }
    }
}

#[test]
fn force_length_and_velocity_oracles() {
    let s = FibreSet::HumanSlow.parameters();
    let f = FibreSet::HumanFast.parameters();
    close(force_length(&s, 0.8), 0.8281774694364, "FL(0.8)");
    close(force_length(&s, 1.2), 0.7500923148454, "FL(1.2)");
    close(force_length(&s, 1.0), 1.0, "FL(1)");
    close(force_velocity(&s, -1.0, 1.0), 0.5, "FV slow");
    close(force_velocity(&f, -1.0, 1.0), 0.6453339244435, "FV fast");
    assert!((force_velocity(&s, 0.5, 1.0) - 1.353).abs() < 5e-4);
    assert!((force_velocity(&f, 0.5, 1.0) - 1.223).abs() < 5e-4);
    // Both branches meet at V = 0 and FV vanishes at V_max.
    for p in [s, f] {
        assert_eq!(force_velocity(&p, 0.0, 1.0), 1.0);
        assert!((force_velocity(&p, 1e-12, 1.0) - 1.0).abs() < 1e-10);
        assert_eq!(force_velocity(&p, p.curves.v_max, 1.0), 0.0);
    }
}

#[test]
fn elements_agree_with_the_static_strength_curves() {
    for set in FibreSet::ALL {
        let p = set.parameters();
        let c = p.static_curves();
        for l in [0.6, 0.85, 1.0, 1.1, 1.4] {
            assert!((force_length(&p, l) - c.force_length(l)).abs() < 1e-15);
            for v in [-3.0, -0.5, 0.0, 0.4, 2.0] {
                assert!((force_velocity(&p, v, l) - c.force_velocity(v, l)).abs() < 1e-14);
            }
        }
    }
}

#[test]
fn tendon_and_passive_elements() {
    let se = SeriesElastic::default();
    close(se.force(1.0), 1.0008615927170, "F_SE(1)");
    assert!((se.force(1.03) - 1.83).abs() < 0.01);
    assert!((se.force(0.964) - 27.8 * 0.0047 * 2f64.ln()).abs() < 1e-15);
    // slope by central differences
    let h = 1e-7;
    let fd = (se.force(1.0 + h) - se.force(1.0 - h)) / (2.0 * h);
    assert!((se.stiffness(1.0) - fd).abs() < 1e-5 * fd);
    // stiffened: the same force at 1, 100 times the slope
    let stiff = SeriesElastic {
        stiffening: 100.0,
        ..se
    };
    assert_eq!(stiff.force(1.0), se.force(1.0));
    assert!((stiff.stiffness(1.0) - 100.0 * se.stiffness(1.0)).abs() < 1e-9);

    let p = FibreSet::HumanSlow.parameters();
    // PE1: tiny at L0, linear asymptote c1/L_max, viscous term η V.
    assert!(pe1(&p, 1.0, 0.0, 1.2) < 1e-3);
    let d = pe1(&p, 2.1, 0.0, 1.0) - pe1(&p, 2.0, 0.0, 1.0);
    assert!((d - 2.3).abs() < 1e-6);
    assert!((pe1(&p, 1.0, 1.0, 1.2) - pe1(&p, 1.0, 0.0, 1.2) - 0.01).abs() < 1e-15);
    // PE2: zero at and above L_r2, compressive (negative) below it, growing without bound.
    assert_eq!(pe2(&p, 0.7022), 0.0);
    assert_eq!(pe2(&p, 1.0), 0.0);
    assert!(pe2(&p, 0.6) < 0.0 && pe2(&p, 0.5) < pe2(&p, 0.6));
    close(
        pe2(&p, 0.5),
        -0.02 * ((-21.0375f64 * (0.5 - 0.7022)).exp() - 1.0),
        "PE2(0.5)",
    );
    assert_eq!(pe2(&FibreSet::Seed.parameters(), 0.3), 0.0);
}

#[test]
fn pennation_at_constant_thickness() {
    let a0 = 0.4f64;
    let p = Pennation::ConstantThickness;
    close(p.cos(a0, 1.0), a0.cos(), "cos α0 at L0");
    // thickness L sin α is constant
    for l in [0.6, 0.9, 1.3] {
        let c = p.cos(a0, l);
        close(l * (1.0 - c * c).sqrt(), a0.sin(), "thickness");
        let x = l * c;
        close(p.fibre_length(a0, x), l, "inverse");
    }
    assert!(p.cos(a0, 0.6) < p.cos(a0, 1.0) && p.cos(a0, 1.3) > p.cos(a0, 1.0));
    assert_eq!(Pennation::ConstantAngle.cos(a0, 0.6), a0.cos());
    // fibre speed against a finite difference of the fibre length
    let (x, xd, h) = (0.9, 0.3, 1e-6);
    let fd = (p.fibre_length(a0, x + h * xd) - p.fibre_length(a0, x - h * xd)) / (2.0 * h);
    assert!((p.fibre_speed(a0, x, xd) - fd).abs() < 1e-8);
}

#[test]
fn set_names_round_trip_and_unknown_names_are_errors() {
    for s in FibreSet::ALL {
        assert_eq!(FibreSet::from_name(s.name()).unwrap(), s);
        s.parameters().validate("m").unwrap();
    }
    let e = FibreSet::from_name("human-medium").unwrap_err();
    assert!(matches!(e, VirtualMuscleError::UnknownFibreSet { .. }));
    assert!(e.to_string().contains("human-slow"));
}
