//! Every bad-input path gives an error naming the file, line and column.

use cellsim_roughness::io::{CsvInput, CsvOptions, Layout, read_csv, read_csv_path};
use cellsim_roughness::*;

fn err(text: &str) -> String {
    read_csv(text.as_bytes(), "in.csv", &CsvOptions::default())
        .unwrap_err()
        .to_string()
}

fn profile(runs: &[&str], times: &[f64], n: usize) -> String {
    let mut s = String::from("run,t,x,h\n");
    for r in runs {
        for t in times {
            for x in 0..n {
                s.push_str(&format!("{r},{t},{x},{}\n", (x * 7 % 5) as f64));
            }
        }
    }
    s
}

#[test]
fn empty_file() {
    let e = err("");
    assert!(
        e.contains("in.csv") && e.contains("empty") && e.contains("run,t,x,h"),
        "{e}"
    );
    let e = err("\n# only a comment\n\n");
    assert!(e.contains("empty"), "{e}");
}

#[test]
fn header_without_rows() {
    let e = err("run,t,x,h\n");
    assert!(e.contains("in.csv") && e.contains("no data rows"), "{e}");
}

#[test]
fn missing_columns() {
    let e = err("run,time,x,h\n0,1,2,3\n");
    assert!(
        e.starts_with("in.csv:1") && e.contains("missing column(s) t") && e.contains("run,t,x,h"),
        "{e}"
    );
    let e = err("run,t,a,b\n0,1,2,3\n");
    assert!(
        e.contains("(x,h), (theta,r), (x,y)") && e.contains("[run,t,a,b]"),
        "{e}"
    );
    let e = read_csv(
        "run,t,x,y\n0,1,2,3\n".as_bytes(),
        "in.csv",
        &CsvOptions {
            layout: Some(Layout::Radial),
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("theta, r") && e.contains("run,t,theta,r"), "{e}");
}

#[test]
fn duplicate_column() {
    let e = err("run,t,x,h,x\n");
    assert!(
        e.contains("in.csv:1:5") && e.contains("more than once"),
        "{e}"
    );
}

#[test]
fn non_numeric_field() {
    let mut s = profile(&["a", "b"], &[1.0], 8);
    s.push_str("a,2,0,abc\n");
    let e = err(&s);
    assert!(
        e.contains("in.csv:18:4 (column 'h')") && e.contains("'abc' is not a number"),
        "{e}"
    );
}

#[test]
fn nan_and_inf() {
    let e = err("run,t,x,h\n0,1,0,NaN\n");
    assert!(
        e.contains("in.csv:2:4 (column 'h')") && e.contains("not finite"),
        "{e}"
    );
    let e = err("h,x,t,run\n1,0,inf,0\n");
    assert!(
        e.contains("in.csv:2:3 (column 't')") && e.contains("not finite"),
        "{e}"
    );
}

#[test]
fn wrong_field_count() {
    let e = err("run,t,x,h\n0,1,0\n");
    assert!(
        e.contains("in.csv:2") && e.contains("3 field(s)") && e.contains("has 4"),
        "{e}"
    );
}

#[test]
fn ragged_runs_and_grids() {
    // run b lacks t = 2
    let mut s = profile(&["a", "b"], &[1.0], 8);
    for x in 0..8 {
        s.push_str(&format!("a,2,{x},1\n"));
    }
    let e = err(&s);
    assert!(
        e.contains("in.csv:18") && e.contains("ragged") && e.contains("run 'b' has none"),
        "{e}"
    );
    // run b has 9 points
    let mut s = profile(&["a", "b"], &[1.0], 8);
    s.push_str("b,1,8,0\n");
    let e = err(&s);
    assert!(
        e.contains("ragged grid at t = 1") && e.contains("in.csv:10"),
        "{e}"
    );
    // non-uniform x
    let s = "run,t,x,h\n".to_string()
        + &(0..8)
            .map(|x| format!("0,1,{},1\n", if x == 7 { 7.5 } else { x as f64 }))
            .collect::<String>();
    let e = err(&s);
    assert!(
        e.contains("not uniformly spaced") && e.contains("(column 'x')"),
        "{e}"
    );
    // duplicate x
    let s = "run,t,x,h\n".to_string()
        + &(0..8)
            .map(|x| format!("0,1,{},1\n", x.min(6)))
            .collect::<String>();
    let e = err(&s);
    assert!(
        e.contains("duplicate x = 6") && e.contains("single-valued"),
        "{e}"
    );
}

#[test]
fn too_few_points() {
    let e = err(&profile(&["a"], &[1.0], 3));
    assert!(
        e.contains("in.csv:2") && e.contains("3 point(s)") && e.contains("at least 8"),
        "{e}"
    );
    // a fit with two times is undefined, not an error
    let CsvInput::Fronts(f) = read_csv(
        profile(&["a", "b"], &[1.0, 2.0], 8).as_bytes(),
        "x",
        &CsvOptions::default(),
    )
    .unwrap() else {
        panic!()
    };
    let a = analyze(&f, None, &AnalysisOptions::default()).unwrap();
    match &a.exponents.velocity {
        Estimate::Undefined { reason } => assert!(reason.contains("at least 3"), "{reason}"),
        e => panic!("{e:?}"),
    }
}

#[test]
fn radial_grid_must_cover_circle() {
    let s = "run,t,theta,r\n".to_string()
        + &(0..8)
            .map(|i| format!("0,1,{},5\n", i as f64 * 0.1))
            .collect::<String>();
    let e = err(&s);
    assert!(
        e.contains("full circle") && e.contains("(column 'theta')"),
        "{e}"
    );
    let s = "run,t,theta,r\n".to_string()
        + &(0..8)
            .map(|i| {
                format!(
                    "0,1,{},{}\n",
                    i as f64 * std::f64::consts::TAU / 8.0,
                    if i == 3 { -1 } else { 5 }
                )
            })
            .collect::<String>();
    let e = err(&s);
    assert!(
        e.contains("negative radius") && e.contains("in.csv:5:4"),
        "{e}"
    );
}

#[test]
fn empty_run_and_invalid_utf8() {
    let e = err("run,t,x,y\n,1,0,0\n");
    assert!(
        e.contains("in.csv:2:1 (column 'run')") && e.contains("empty"),
        "{e}"
    );
    let e = read_csv(
        &b"run,t,x,h\n0,1,\xff,0\n"[..],
        "in.csv",
        &CsvOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("in.csv:2") && e.contains("UTF-8"), "{e}");
}

#[test]
fn missing_file() {
    let e = read_csv_path("/nonexistent/dir/f.csv", &CsvOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("/nonexistent/dir/f.csv"), "{e}");
}

#[test]
fn too_many_empty_bins() {
    // points only in the left half of the domain [0, 16)
    let mut s = String::from("run,t,x,y\n");
    for x in 0..8 {
        s.push_str(&format!("0,1,{x},1\n"));
    }
    let CsvInput::Points(p) = read_csv(s.as_bytes(), "p.csv", &CsvOptions::default()).unwrap()
    else {
        panic!()
    };
    let o = ExtractOptions {
        dx: Some(1.0),
        x_range: Some((0.0, 16.0)),
        ..Default::default()
    };
    let e = extract_fronts(&p, Geometry::Linear, &o)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("8 of 16 columns are empty") && e.contains("0.1"),
        "{e}"
    );
    let e = extract_fronts(&p, Geometry::Linear, &ExtractOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("--dx"), "{e}");
}

#[test]
fn overhangs_take_the_outermost_point_and_gaps_are_filled() {
    // column 2 has an overhang (points at y = 1 and y = 5), column 5 is empty
    let mut s = String::from("run,t,x,y,extra\n");
    for x in 0..10 {
        if x == 5 {
            continue;
        }
        s.push_str(&format!("r,0,{}.5,1,z\n", x));
        if x == 2 {
            s.push_str("r,0,2.5,5,z\nr,0,2.2,3,z\n");
        }
    }
    let CsvInput::Points(p) = read_csv(s.as_bytes(), "p.csv", &CsvOptions::default()).unwrap()
    else {
        panic!()
    };
    let o = ExtractOptions {
        dx: Some(1.0),
        x_range: Some((0.0, 10.0)),
        max_empty_fraction: 0.2,
        ..Default::default()
    };
    let f = extract_fronts(&p, Geometry::Linear, &o).unwrap();
    assert_eq!(
        f.snapshots()[0].fronts[0],
        vec![1.0, 1.0, 5.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    );
    let r = f.extraction().unwrap();
    assert_eq!((r.filled_bins, r.total_bins), (1, 10));
}

mod no_panic {
    use cellsim_roughness::io::{CsvInput, CsvOptions, Layout, read_csv};
    use cellsim_roughness::{AnalysisOptions, ExtractOptions, Geometry, analyze, extract_fronts};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        /// CSV-like random text never makes a reader (or the analysis of what it accepts) panic.
        #[test]
        fn readers_never_panic(body in "(run|t|x|h|y|theta|r|,|[0-9]|\\.|-|e|nan|inf|\"|#|\n| ){0,400}", layout in 0usize..4, open in any::<bool>()) {
            let layout = [None, Some(Layout::Profiles), Some(Layout::Radial), Some(Layout::Points)][layout];
            for text in [body.clone(), format!("run,t,x,h\n{body}"), format!("run,t,x,y\n{body}")] {
                match read_csv(text.as_bytes(), "p.csv", &CsvOptions { layout, open, ..Default::default() }) {
                    Ok(CsvInput::Fronts(f)) => { let _ = analyze(&f, None, &AnalysisOptions::default()); }
                    Ok(CsvInput::Points(p)) => {
                        let _ = extract_fronts(&p, Geometry::Radial, &ExtractOptions::default());
                        let _ = extract_fronts(&p, Geometry::Linear, &ExtractOptions { dx: Some(1.0), x_range: Some((0.0, 32.0)), ..Default::default() });
                    }
                    Err(e) => prop_assert!(!e.to_string().is_empty()),
                }
            }
        }
    }
}

fn fronts(text: &str, opts: &CsvOptions) -> FrontEnsemble {
    match read_csv(text.as_bytes(), "in.csv", opts).unwrap() {
        CsvInput::Fronts(f) => f,
        CsvInput::Points(_) => panic!("expected fronts"),
    }
}

#[test]
fn spreadsheet_and_pandas_dialects_read_the_same_numbers() {
    let plain = profile(&["a", "b"], &[1.0, 2.0], 8);
    let reference = fronts(&plain, &CsvOptions::default());
    // quoted fields (with a doubled quote inside a run label), CRLF line ends, a byte-order
    // mark, spaces around fields
    let mut quoted = String::from("\u{feff}\"run\", \"t\" ,\"x\",\"h\"\r\n");
    for l in plain.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        quoted.push_str(&format!(
            "\"{}\", \"{}\" , {},\"{}\"\r\n",
            f[0], f[1], f[2], f[3]
        ));
    }
    assert_eq!(fronts(&quoted, &CsvOptions::default()), reference);
    // tab-separated (detected from the header, or given)
    let tabs = plain.replace(',', "\t");
    assert_eq!(fronts(&tabs, &CsvOptions::default()), reference);
    let given = CsvOptions {
        delimiter: Some(b'\t'),
        ..Default::default()
    };
    assert_eq!(fronts(&tabs, &given), reference);
    // semicolons with decimal commas, as a spreadsheet in many locales writes them
    let semi: String = plain
        .lines()
        .map(|l| {
            let f: Vec<String> = l.split(',').map(|v| v.replace('.', ",")).collect();
            f.join(";") + "\n"
        })
        .collect();
    let comma = CsvOptions {
        decimal_comma: true,
        ..Default::default()
    };
    assert_eq!(fronts(&semi, &comma), reference);
    // a quoted label holding the delimiter and a doubled quote is one field
    let odd: String = plain
        .lines()
        .map(|l| match l.strip_prefix("a,") {
            Some(rest) => format!("\"a,\"\"x\"\"\",{rest}\n"),
            None => format!("{l}\n"),
        })
        .collect();
    let e = fronts(&odd, &CsvOptions::default());
    assert!(e.runs().iter().any(|r| r == "a,\"x\""), "{:?}", e.runs());
}

#[test]
fn dialect_errors_name_the_line() {
    // an empty field
    let e = err("run,t,x,h\n0,1,,3\n");
    assert!(
        e.starts_with("in.csv:2:3 (column 'x')") && e.contains("empty"),
        "{e}"
    );
    // NaN in a tab-separated file
    let e = err("run\tt\tx\th\n0\t1\t2\tNaN\n");
    assert!(
        e.starts_with("in.csv:2:4 (column 'h')") && e.contains("not finite"),
        "{e}"
    );
    // a tab file read with a comma delimiter: the message says the file looks tab-separated
    let e = read_csv(
        "run\tt\tx\th\n0\t1\t2\t3\n".as_bytes(),
        "in.csv",
        &CsvOptions {
            delimiter: Some(b','),
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("in.csv:1")
            && e.contains("looks tab-separated")
            && e.contains("--delimiter tab"),
        "{e}"
    );
    // an unterminated quote: the line where the record starts
    let e = err("run,t,x,h\n0,1,2,3\n0,\"1,2,3\n");
    assert!(e.starts_with("in.csv:3"), "{e}");
    // a row with too few fields after CRLF lines
    let e = err("run,t,x,h\r\n0,1,2,3\r\n0,1,2\r\n");
    assert!(e.starts_with("in.csv:3") && e.contains("3 field(s)"), "{e}");
    // decimal comma with comma-separated fields is refused
    let e = read_csv(
        "run,t,x,h\n0,1,2,3\n".as_bytes(),
        "in.csv",
        &CsvOptions {
            decimal_comma: true,
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("decimal comma"), "{e}");
    assert!(cellsim_roughness::io::parse_delimiter("tab") == Ok(b'\t'));
    assert!(cellsim_roughness::io::parse_delimiter("ab").is_err());
}

#[test]
fn a_fit_window_is_two_finite_numbers_in_order() {
    use cellsim_roughness::io::parse_window;
    assert_eq!(parse_window(" 50 : 2000"), Ok((50.0, 2000.0)));
    for (bad, says) in [
        ("50", "expected A:B"),
        ("a:2", "'a' in 'a:2' is not a number"),
        ("1:b", "'b' in '1:b' is not a number"),
        ("3:2", "needs finite A < B"),
        ("1:inf", "needs finite A < B"),
    ] {
        let e = parse_window(bad).unwrap_err();
        assert!(e.contains(says), "{bad}: {e}");
    }
}

#[test]
fn heights_that_would_overflow_are_refused_with_their_place() {
    // 1e300 squared is infinite: before the bound, the width was infinite and every exponent
    // came out "zero (a flat front)".
    let mut s = profile(&["a"], &[1.0, 2.0], 8);
    s.push_str("a,3,0,1e300\n");
    let e = err(&s);
    assert!(
        e.contains("in.csv:18:4 (column 'h')") && e.contains("1e300") && e.contains("rescale"),
        "{e}"
    );
    // Large but safe heights are read.
    let ok = profile(&["a"], &[1.0], 8).replace(",0\n", ",1e90\n");
    read_csv(ok.as_bytes(), "in.csv", &CsvOptions::default()).unwrap();
    // The library refuses them too, for fronts built without the CSV reader.
    let snap = Snapshot {
        t: 1.0,
        origin: 0.0,
        step: 1.0,
        fronts: vec![vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, -2e100]],
    };
    let e = FrontEnsemble::new(Geometry::Linear, true, vec!["a".into()], vec![snap])
        .unwrap_err()
        .to_string();
    assert!(e.contains("-2e100") && e.contains("run 'a'"), "{e}");
}
