//! Configuration errors name the key and what would be valid.

use cellsim_sim::{Config, ConfigError};

fn err(text: &str) -> String {
    Config::from_toml(text, "my.toml").unwrap_err().to_string()
}

#[test]
fn default_configuration_round_trips_through_toml() {
    let c = Config::default();
    let back = Config::from_toml(&c.to_toml(), "default").unwrap();
    assert_eq!(back, c);
    c.validate("default").unwrap();
}

#[test]
fn unknown_key_is_rejected_with_a_suggestion() {
    let e = err("[contact]\nattraction_stifness = 10.0\n");
    assert!(e.starts_with("my.toml: "), "{e}");
    assert!(e.contains("unknown field `attraction_stifness`"), "{e}");
    assert!(e.contains("line 2"), "{e}");
    assert!(
        e.contains("did you mean `contact.attraction_stiffness`?"),
        "{e}"
    );
    let e = err("[contacts]\n");
    assert!(
        e.contains("unknown field `contacts`") && e.contains("did you mean `contact`?"),
        "{e}"
    );
}

#[test]
fn wrong_type_names_the_key_and_line() {
    let e = err("[run]\nsteps = \"many\"\n");
    assert!(e.contains("line 2") && e.contains("steps"), "{e}");
    assert!(e.contains("invalid type") || e.contains("expected"), "{e}");
}

#[test]
fn negative_stiffness_is_rejected() {
    let e = Config::from_toml("[mechanics]\nbond_stiffness = -5.0\n", "my.toml").unwrap_err();
    assert_eq!(
        e,
        ConfigError::Invalid {
            source_name: "my.toml".into(),
            key: "mechanics.bond_stiffness".into(),
            value: "-5".into(),
            expected: "must be a finite number greater than 0".into(),
        }
    );
    let e = err("[contact]\nrepulsion_stiffness = -1.0\n");
    assert!(
        e.contains("`contact.repulsion_stiffness` = -1: must be a finite number of at least 0"),
        "{e}"
    );
}

#[test]
fn too_large_time_step_is_rejected_with_the_limit() {
    let e = err("[run]\ndt = 5e-4\n");
    assert!(
        e.contains("`run.dt` = 0.0005: too large for stable integration"),
        "{e}"
    );
    assert!(e.contains("dt <"), "{e}");
    // The paper's dt passes.
    Config::from_toml("[run]\ndt = 1e-4\n", "ok.toml").unwrap();
}

#[test]
fn bad_choices_list_the_valid_ones() {
    let e = err("[domain.x]\nboundary = \"bouncy\"\n");
    assert!(
        e.contains("domain.x.boundary")
            && e.contains("line 2")
            && e.contains("expected one of `open`, `wall`, `periodic`"),
        "{e}"
    );
    let e = err("[domain.y]\nboundary = \"periodic\"\nlo = 0.0\nhi = -1.0\n");
    assert!(
        e.contains("domain.y.hi") && e.contains("greater than domain.y.lo"),
        "{e}"
    );
    let e = err("[growth]\npressure_model = \"magic\"\n");
    assert!(
        e.contains("`growth.pressure_model`")
            && e.contains("expected one of `radial`, `surface`, `radial-balanced`"),
        "{e}"
    );
    let e = err("[layout]\nkind = \"line\"\ncount = 0\n");
    assert!(e.contains("layout.count"), "{e}");
    let e = err("[run]\noutput_every = 0\n");
    assert!(e.contains("run.output_every"), "{e}");
    let e = err("[layout]\norigin = [0.0, nan, 0.9]\n");
    assert!(
        e.contains("layout.origin") && e.contains("component 1"),
        "{e}"
    );
}

#[test]
fn integers_that_toml_cannot_hold_are_refused_before_anything_is_written() {
    // Set from the command line or an import, then validated: 2^63 and above cannot be
    // written back to config.toml.
    for key in ["steps", "seed", "output_every"] {
        let mut c = Config::default();
        let big = 1u64 << 63;
        match key {
            "steps" => c.run.steps = big,
            "seed" => c.run.seed = big,
            _ => c.run.output_every = big,
        }
        let e = c.validate("cli").unwrap_err().to_string();
        assert!(
            e.contains(&format!("run.{key}")) && e.contains("9223372036854775807"),
            "{e}"
        );
        match key {
            "steps" => c.run.steps = big - 1,
            "seed" => c.run.seed = big - 1,
            _ => c.run.output_every = big - 1,
        }
        c.validate("cli").unwrap();
        assert!(Config::from_toml(&c.to_toml(), "back").is_ok());
    }
}

#[test]
fn layouts_that_cannot_run_are_refused_before_a_cell_is_built() {
    // 1e12 cells: refused by count, not by an allocation that aborts.
    let e = err("[layout]\nkind = \"grid\"\nnx = 1000000\nny = 1000000\n");
    assert!(
        e.contains("my.toml") && e.contains("layout.nx") && e.contains("at most 10000000"),
        "{e}"
    );
    // Overlapping cells: the spacing is named with the smallest that works.
    let e = err("[layout]\nkind = \"line\"\ncount = 3\nspacing = 0.5\n");
    assert!(
        e.contains("layout.spacing") && e.contains("at least 1.047") && e.contains("overlap"),
        "{e}"
    );
    // A cell outside the slab's walls.
    let e = err("[layout]\norigin = [0.0, 0.0, 5.0]\n");
    assert!(
        e.contains("layout.origin") && e.contains("inside the walls of z, (0, 1.8)"),
        "{e}"
    );
    // A line along x that is longer than the period wraps onto itself.
    let e = err(concat!(
        "[domain.x]\nboundary = \"periodic\"\nlo = 0.0\nhi = 50.0\n",
        "[layout]\nkind = \"line\"\naxis = \"x\"\ncount = 30\nspacing = 2.5\norigin = [1.25, 1.25, 0.9]\n"
    ));
    assert!(
        e.contains("layout.spacing") && e.contains("at most 20 cells fit along x"),
        "{e}"
    );
    // The presets' layouts are valid, the 20-cell line in a period of 50 included.
    for p in cellsim_sim::presets::all() {
        p.config.validate(&p.name).unwrap();
    }
}

#[test]
fn every_paper_preset_says_which_noise_it_uses() {
    // The paper does not state its noise amplitude: each preset's description says the one
    // its configuration runs with, the default 0.1.
    for p in cellsim_sim::presets::all()
        .into_iter()
        .filter(|p| p.paper.is_some())
    {
        let sigma = p.config.medium.noise_sigma;
        assert_eq!(sigma, 0.1, "{}", p.name);
        assert!(
            p.reproduces.ends_with(&format!(", noise sigma {sigma}"))
                || p.reproduces.contains(&format!(", noise sigma {sigma} (")),
            "{}: {}",
            p.name,
            p.reproduces
        );
    }
}

#[test]
fn pins_beyond_the_largest_placement_are_refused_naming_the_key_they_come_from() {
    let walls = |half: f64| {
        format!(
            "[domain.x]\nboundary = \"wall\"\nlo = -{half}\nhi = {half}\n\
             [domain.y]\nboundary = \"wall\"\nlo = -{half}\nhi = {half}\n"
        )
    };
    for (half, placement) in [(1e9, "uniform"), (5e4, "uniform"), (5e4, "gradient")] {
        let e = err(&format!(
            "{}[disorder]\nplacement = \"{placement}\"\ndensity = 0.1\ndensity_end = 0.1\n",
            walls(half)
        ));
        assert!(
            e.contains("`disorder.density` = 0.1") && e.contains("at most 10000000 pins"),
            "{e}"
        );
    }
    // Pins by count: the count is named, not the density it was not given by.
    let e = err(&format!(
        "{}[disorder]\nplacement = \"uniform\"\ncount = 100000\n",
        walls(10.0)
    ));
    assert!(
        e.contains("`disorder.count` = 100000") && !e.contains("disorder.density"),
        "{e}"
    );
}

#[test]
fn a_grid_too_large_names_both_of_its_sides() {
    let e = err("[layout]\nkind = \"grid\"\nnx = 100000\nny = 100000\n");
    assert!(
        e.contains("`layout.nx x layout.ny` = 100000 x 100000 = 10000000000 initial cells"),
        "{e}"
    );
}

#[test]
fn a_plane_vector_needs_a_length_double_precision_can_hold() {
    for v in ["[1e308, 1e308, 1e308]", "[1e-320, 0.0, 0.0]"] {
        let e = err(&format!(
            "[division]\nplane = \"containing\"\nplane_vector = {v}\n"
        ));
        assert!(e.contains("`division.plane_vector`"), "{e}");
    }
    Config::from_toml(
        "[division]\nplane = \"containing\"\nplane_vector = [1e-150, 0.0, 1e-150]\n",
        "small",
    )
    .unwrap();
}

#[test]
fn differences_name_every_changed_key_with_both_values() {
    let a = Config::default();
    let mut b = a.clone();
    b.run.steps = 1234;
    b.contact.attraction_stiffness = 20.0;
    assert_eq!(a.differences(&a), Vec::<(String, String, String)>::new());
    assert_eq!(
        a.differences(&b),
        [
            (
                "contact.attraction_stiffness".to_string(),
                "10.0".to_string(),
                "20.0".to_string()
            ),
            (
                "run.steps".to_string(),
                "40000".to_string(),
                "1234".to_string()
            ),
        ]
    );
    // A byte-order mark before the text is not part of it.
    let bom = format!("\u{feff}{}", a.to_toml());
    assert_eq!(Config::from_toml(&bom, "bom").unwrap(), a);
}

/// The three optional keys: none is written as the file has always held it (`max_cells = 0`,
/// the mesh key left out) or as a word (`sphericity_tolerance = "off"`), and the spellings of
/// earlier files (an empty mesh folder, a negative tolerance) read as none.
#[test]
fn optional_keys_read_old_spellings_and_write_their_own() {
    let c = Config::default();
    assert_eq!(c.run.max_cells, None);
    assert_eq!(c.mechanics.cellsim3d_mesh, None);
    assert_eq!(c.division.sphericity_tolerance, Some(0.05));
    let text = c.to_toml();
    assert!(text.contains("max_cells = 0\n"), "{text}");
    assert!(!text.contains("cellsim3d_mesh"), "{text}");
    assert!(text.contains("sphericity_tolerance = 0.05\n"), "{text}");

    let old = Config::from_toml(
        "[run]\nmax_cells = 0\n[mechanics]\ncellsim3d_mesh = \"\"\n\
         [division]\nsphericity_tolerance = -1.0\n",
        "old.toml",
    )
    .unwrap();
    assert_eq!(old.run.max_cells, None);
    assert_eq!(old.mechanics.cellsim3d_mesh, None);
    assert_eq!(old.division.sphericity_tolerance, None);
    assert_eq!(old.division_params().sphericity_tolerance, None);

    let new = Config::from_toml(
        "[run]\nmax_cells = 300\n[mechanics]\ncellsim3d_mesh = \"mesh\"\n\
         [division]\nsphericity_tolerance = \"off\"\n",
        "new.toml",
    )
    .unwrap();
    assert_eq!(new.run.max_cells.map(|n| n.get()), Some(300));
    assert_eq!(new.mechanics.cellsim3d_mesh.as_deref(), Some("mesh"));
    assert_eq!(new.division.sphericity_tolerance, None);
    let text = new.to_toml();
    assert!(text.contains("sphericity_tolerance = \"off\"\n"), "{text}");
    assert!(text.contains("max_cells = 300\n"), "{text}");
    assert_eq!(Config::from_toml(&text, "written").unwrap(), new);
    // An integer tolerance is a number like any other.
    let whole = Config::from_toml("[division]\nsphericity_tolerance = 1\n", "t").unwrap();
    assert_eq!(whole.division.sphericity_tolerance, Some(1.0));

    let e = err("[division]\nsphericity_tolerance = \"none\"\n");
    assert!(
        e.contains("\"off\"") && e.contains("sphericity_tolerance"),
        "{e}"
    );
    // Set in code, a negative tolerance is refused with what to write instead.
    let mut c = Config::default();
    c.division.sphericity_tolerance = Some(-1.0);
    let e = c.validate("code").unwrap_err().to_string();
    assert!(
        e.contains("division.sphericity_tolerance") && e.contains("\"off\""),
        "{e}"
    );
}
