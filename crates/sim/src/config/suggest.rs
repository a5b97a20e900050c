//! Parser messages made helpful: a suggestion for an unknown key, the dotted key of a value the
//! parser rejected.

/// The keys of every section, for suggestions.
const SECTIONS: &[(&str, &[&str])] = &[
    ("run", &["steps", "dt", "seed", "output_every", "max_cells"]),
    (
        "mechanics",
        &[
            "bond_stiffness",
            "angle_stiffness",
            "angle_epsilon",
            "angle_clamp",
            "internal_damping",
            "node_mass",
            "cellsim3d_mesh",
        ],
    ),
    (
        "growth",
        &[
            "pressure_model",
            "pressure_factor",
            "min_pressure",
            "max_pressure",
            "pressure_growth",
        ],
    ),
    (
        "contact",
        &[
            "attraction_stiffness",
            "attraction_range",
            "repulsion_stiffness",
            "repulsion_range",
            "membrane_friction",
        ],
    ),
    ("medium", &["drag", "noise", "noise_sigma", "temperature"]),
    (
        "division",
        &[
            "enabled",
            "volume_threshold",
            "sphericity_tolerance",
            "half_gap",
            "plane",
            "plane_vector",
            "asymmetric",
        ],
    ),
    (
        "domain",
        &[
            "x",
            "y",
            "z",
            "wall_stiffness",
            "wall_threshold",
            "shear_rate",
        ],
    ),
    (
        "layout",
        &[
            "kind", "origin", "count", "axis", "spacing", "nx", "ny", "scale",
        ],
    ),
    (
        "disorder",
        &[
            "placement",
            "count",
            "density",
            "density_end",
            "axis",
            "min_distance",
            "wall_margin",
            "flat",
            "seed_offset",
        ],
    ),
    (
        "apoptosis",
        &[
            "enabled",
            "start_population",
            "rate",
            "squeeze_rate",
            "death_volume",
        ],
    ),
    ("corrections", &["recentre", "remove_mean_velocity"]),
    (
        "counting",
        &["enabled", "interval", "internal_only", "radius_cutoff"],
    ),
    (
        "cell_types",
        &[
            "name",
            "placement",
            "fraction",
            "count",
            "radius",
            "y_below",
            "size",
            "bond_stiffness",
            "pressure_growth",
            "pressure_off_from_step",
            "division_volume",
            "divides",
            "medium_drag",
            "membrane_friction",
            "apoptosis_rate",
            "squeeze_rate",
            "daughters_keep_type",
        ],
    ),
];

fn suggest(unknown: &str) -> Option<String> {
    let mut best: Option<(f64, String)> = None;
    let mut consider = |name: String| {
        let score = strsim::jaro_winkler(unknown, name.rsplit('.').next().unwrap_or(&name));
        if best.as_ref().is_none_or(|(s, _)| score > *s) {
            best = Some((score, name));
        }
    };
    for (section, keys) in SECTIONS {
        consider((*section).to_string());
        for k in *keys {
            consider(format!("{section}.{k}"));
        }
    }
    for k in ["boundary", "lo", "hi"] {
        consider(format!("domain.x.{k}"));
    }
    best.filter(|(s, _)| *s > 0.7).map(|(_, n)| n)
}

pub(super) fn with_suggestion(message: String) -> String {
    // serde's wording: "unknown field `name`, expected one of ..."
    let Some(start) = message.find("unknown field `") else {
        return message;
    };
    let rest = &message[start + "unknown field `".len()..];
    let Some(end) = rest.find('`') else {
        return message;
    };
    let unknown = &rest[..end];
    match suggest(unknown) {
        Some(s) => format!("{}\n  did you mean `{s}`?", message.trim_end()),
        None => message,
    }
}

/// Names the dotted key of a value the parser rejected (an unknown choice, a wrong type):
/// the section header above the value's line and the key before its `=`.
pub(super) fn with_key(
    message: String,
    text: &str,
    span: Option<std::ops::Range<usize>>,
) -> String {
    let Some(span) = span else {
        return message;
    };
    if message.contains("unknown field") || span.start > text.len() {
        return message;
    }
    let before = &text[..span.start];
    let line = before.rsplit('\n').next().unwrap_or("");
    let Some((key, _)) = line.split_once('=') else {
        return message;
    };
    let key = key.trim().trim_matches('"');
    let section = before
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && !l.starts_with("[["))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let dotted = match section {
        Some(s) if !s.is_empty() => format!("{s}.{key}"),
        _ => key.to_string(),
    };
    format!("{}\n  (key `{dotted}`)", message.trim_end())
}
