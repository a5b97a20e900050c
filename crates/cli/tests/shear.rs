//! Lees–Edwards shear from the command line: a sheared configuration runs, exports as
//! CellSim3D's `useLEbc` and imports back under `--strict`; CellSim3D's refused combinations
//! are refused with the key.

mod common;
use common::{cellsim, input_error, run_ok, temp_dir};

#[test]
fn a_sheared_run_exports_and_imports_back_under_strict() {
    let dir = temp_dir("shear");
    // The example, shortened.
    let example = include_str!("../../../examples/shear.toml");
    let cfg = dir.join("shear.toml");
    std::fs::write(
        &cfg,
        example.replace(
            "steps = 20000\noutput_every = 1000",
            "steps = 200\noutput_every = 100",
        ),
    )
    .unwrap();
    run_ok(
        cellsim()
            .arg("run")
            .arg(&cfg)
            .args(["-q", "--out"])
            .arg(dir.join("out")),
    );
    assert!(dir.join("out").join("snapshot.csv").exists());
    let written = std::fs::read_to_string(dir.join("out").join("config.toml")).unwrap();
    assert!(written.contains("shear_rate = 0.05"), "{written}");

    // With division on: CellSim3D has no run without division but a final phase of it, which
    // cellsim does not simulate (and --strict refuses on import).
    let dividing = dir.join("dividing.toml");
    std::fs::write(
        &dividing,
        std::fs::read_to_string(&cfg)
            .unwrap()
            .replace("[division]\nenabled = false", "[division]\nenabled = true"),
    )
    .unwrap();
    let inp = dir.join("inp.json");
    run_ok(
        cellsim()
            .arg("export-cellsim3d")
            .arg(&dividing)
            .arg("-o")
            .arg(&inp),
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&inp).unwrap()).unwrap();
    assert_eq!(json["boxParams"]["useLEbc"], 1);
    assert_eq!(json["boxParams"]["usePBCs"], 0);
    assert_eq!(json["boxParams"]["shear_rate"], 0.05);
    let text = common::import_strict_file(&inp, &dir.join("back.toml"));
    assert!(text.contains("shear_rate = 0.05"), "{text}");

    // CellSim3D stops on its sheared boundaries beside its periodic ones: refused, with the key.
    let both = dir.join("both.json");
    std::fs::write(
        &both,
        std::fs::read_to_string(&inp)
            .unwrap()
            .replace("\"usePBCs\": 0", "\"usePBCs\": 1"),
    )
    .unwrap();
    let o = cellsim()
        .arg("import-cellsim3d")
        .arg(&both)
        .output()
        .unwrap();
    let e = input_error(&o);
    assert!(
        e.contains("boxParams.usePBCs") && e.contains("useLEbc = 1"),
        "{e}"
    );

    // A shear without periodic y is refused with the key and what is valid.
    let walled = dir.join("walled.toml");
    std::fs::write(
        &walled,
        example.replace(
            "[domain.y]\nboundary = \"periodic\"",
            "[domain.y]\nboundary = \"wall\"",
        ),
    )
    .unwrap();
    let o = cellsim()
        .arg("run")
        .arg(&walled)
        .args(["-q", "--out"])
        .arg(dir.join("walled"))
        .output()
        .unwrap();
    let e = input_error(&o);
    assert!(
        e.contains("domain.shear_rate") && e.contains("domain.y.boundary is \"wall\""),
        "{e}"
    );
}
