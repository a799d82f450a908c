//! The Rust scene builder against the scene file it mirrors: `plate_drag.toml` assembled by
//! `Scene::builder` is the same scene key for key and steps to the same particles bit for bit;
//! a builder scene with a mistake is refused with the key named, never a panic.

use tisphi::boundaries::{Side, WallCondition};
use tisphi::materials::soil::DruckerPragerParameters;
use tisphi::scenes::load_scene;
use tisphi::scenes::schema::{
    ArtificialViscositySection, BlockSection, BodySection, GlobalQuantity, OutputSection,
    ProbeSection, Scene, StabilisationSection,
};
use tisphi::{World, WorldError};

fn sand() -> DruckerPragerParameters {
    DruckerPragerParameters {
        density: 900.0,
        youngs_modulus: 2.0e6,
        poisson_ratio: 0.3,
        friction_angle: 30.0,
        cohesion: 0.0,
        dilatancy_angle: 0.0,
    }
}

/// `scenes/plate_drag.toml`, key for key.
fn plate_drag() -> tisphi::scenes::SceneBuilder {
    let stabilisation = StabilisationSection {
        artificial_viscosity: ArtificialViscositySection {
            enabled: true,
            alpha: 0.1,
            beta: 0.1,
        },
        ..StabilisationSection::default()
    };
    Scene::builder(2, 0.001, 0.1)
        .name("plate_drag")
        .domain(&[0.0, 0.0], &[0.24, 0.16])
        .walls(
            &[Side::Left, Side::Right, Side::Bottom],
            WallCondition::NoSlip,
        )
        .soil("sand", sand())
        .block(BlockSection::new("sand", &[0.0, 0.0], &[0.24, 0.08]).geostatic())
        .body(
            BodySection::cuboid("plate", &[0.040, 0.050], &[0.044, 0.066], 7000.0)
                .velocity_schedule(&[vec![0.0, 0.0, 0.0], vec![0.005, 0.2, 0.0]]),
        )
        .stabilisation(stabilisation)
        .output(OutputSection {
            interval: 0.01,
            probe_interval: Some(0.0005),
            ..OutputSection::default()
        })
        .probe(ProbeSection::Global {
            name: "kinetic_energy".into(),
            quantity: GlobalQuantity::KineticEnergy,
        })
}

fn file_scene() -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/plate_drag.toml");
    load_scene(&path, &["simulation.spacing=0.004".into()]).unwrap()
}

#[test]
fn the_builder_makes_the_scene_of_the_file() {
    let mut built = plate_drag().build().unwrap();
    built.simulation.spacing = 0.004;
    let file = file_scene();
    assert_eq!(
        serde_json::to_value(&built).unwrap(),
        serde_json::to_value(&file).unwrap(),
        "the builder's scene differs from scenes/plate_drag.toml"
    );
    let mut a = World::from_scene(&built).unwrap();
    let mut b = World::from_scene(&file).unwrap();
    assert!(a.len() > 1000);
    for _ in 0..40 {
        a.advance(2e-5).unwrap();
        b.advance(2e-5).unwrap();
    }
    assert_eq!(a.steps(), b.steps());
    assert!(
        a.positions()
            .iter()
            .zip(b.positions())
            .all(|(p, q)| p.to_bits() == q.to_bits()),
        "the two worlds part"
    );
}

/// Each mistake is refused by `build` with the key named, and by `World::from_scene` for a
/// scene edited after building.
#[test]
fn a_builder_scene_with_a_mistake_is_refused_with_the_key() {
    let cases: Vec<(&str, tisphi::scenes::SceneBuilder, &str)> = vec![
        ("no domain", Scene::builder(2, 0.004, 0.1), "domain.min"),
        (
            "NaN spacing",
            plate_drag().domain(&[0.0, 0.0], &[0.24, 0.16]),
            "simulation.spacing",
        ),
        (
            "unknown material",
            plate_drag().block(BlockSection::new("clay", &[0.0, 0.0], &[0.1, 0.05])),
            "blocks[1].material",
        ),
        (
            "body outside the domain",
            plate_drag().body(BodySection::ball("ball", &[0.3, 0.1], 0.02, 2000.0)),
            "bodies[1]",
        ),
        (
            "a free dof that does not exist",
            plate_drag()
                .body(BodySection::ball("ball", &[0.1, 0.12], 0.02, 2000.0).free_dofs(&["q"])),
            "bodies[1].free",
        ),
        (
            "a 3D vector in 2D",
            plate_drag().gravity(&[0.0, -9.81, 0.0]),
            "simulation.gravity",
        ),
    ];
    for (what, builder, key) in cases {
        let builder = if what == "NaN spacing" {
            let mut scene = builder.build().unwrap();
            scene.simulation.spacing = f64::NAN;
            match World::from_scene(&scene) {
                Err(WorldError::Scene(m)) => {
                    assert!(m.contains(key), "{what}: `{m}` does not name `{key}`");
                    continue;
                }
                other => panic!("{what}: accepted ({:?})", other.err()),
            }
        } else {
            builder
        };
        let e = builder.build().expect_err(what);
        assert!(
            e.to_string().contains(key),
            "{what}: `{e}` does not name `{key}`"
        );
    }
}
