//! The five scene files of the original tiSPHi convert (`tisphi import-tisphi`) to TOML scenes
//! that hold the original's numbers and run; what is not mapped is listed.

use std::process::Command;

fn tisphi(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tisphi"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_original_scenes_convert_and_run() {
    let fixtures = format!(
        "{}/tests/fixtures/tisphi-scenes",
        env!("CARGO_MANIFEST_DIR")
    );
    let dir = std::env::temp_dir().join(format!("tisphi-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // (file, [text the converted scene must hold])
    let cases: [(&str, &[&str]); 5] = [
        (
            "test1_db_water",
            &[
                "spacing = 0.02",
                "model = \"water\"",
                "sound_speed = 59.16",
                "viscosity = 0.01",
                "end_time = 2.4",
                "condition = \"free_slip\"",
            ],
        ),
        (
            "test2_cc_sand",
            &[
                "spacing = 0.002",
                "friction_angle = 21.9",
                "youngs_modulus = 5840000.0",
                "end_time = 0.8",
                "max = [0.2, 0.1]",
            ],
        ),
        (
            "test3_ht",
            &[
                "model = \"water\"",
                "sound_speed = 18.70",
                "end_time = 2.0",
                "interval = 0.01",
            ],
        ),
        (
            "test4_in_ver",
            &[
                "spacing = 0.0005",
                "velocity = [0.0, -0.25]",
                "motion = \"prescribed\"",
                "density = 7000.0",
                "min = [0.092, 0.1]",
            ],
        ),
        (
            "test5_in_hor",
            &[
                "velocity = [0.64, 0.0]",
                "max = [0.044, 0.066]",
                "Motions[0]: drives object 1",
            ],
        ),
    ];
    for (name, needles) in cases {
        let json = format!("{fixtures}/{name}.json");
        let toml = dir.join(format!("{name}.toml"));
        let o = tisphi(&["import-tisphi", &json, "--out", toml.to_str().unwrap()]);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let listed = String::from_utf8_lossy(&o.stdout);
        assert!(
            listed.contains("not mapped: timeStepSizeMin"),
            "{name}: {listed}"
        );
        let text = std::fs::read_to_string(&toml).unwrap();
        for n in needles {
            assert!(text.contains(n), "{name}: no `{n}` in\n{text}");
        }
        let out = dir.join(format!("out-{name}"));
        let o = tisphi(&[
            "run",
            toml.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--set",
            "simulation.max_steps=5",
            "--set",
            "output.vtk=false",
            "--set",
            "output.png=false",
        ]);
        assert!(
            o.status.success(),
            "{name} does not run: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let summary = String::from_utf8_lossy(&o.stdout);
        assert!(summary.contains("5 steps"), "{name}: {summary}");
    }
    let bad = dir.join("bad.json");
    std::fs::write(
        &bad,
        "{\"Configuration\": {\"is2D\": true, \"simulationMethod\": 2, \"particleRadius\": 0.01}}",
    )
    .unwrap();
    let o = tisphi(&["import-tisphi", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("(mu(I) rheology) has no tisphi equivalent")
    );
    std::fs::remove_dir_all(&dir).ok();
}
