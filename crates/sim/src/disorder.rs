//! The `[disorder]` section turned into pins: validation, the placement region, the placement
//! rule and the pin set attached to the force field.

use std::sync::Arc;

use cellsim_disorder::{Gradient, PinSet, Placement, Region, UniformHardCore};

use crate::config::{BYTES_PER_PIN, Boundary, Config, ConfigError, MAX_PINS, PinPlacement};

/// Area fraction of hard-core disks above which random sequential addition is refused (its
/// jamming limit is 0.547).
pub const MAX_AREA_FRACTION: f64 = 0.5;

impl Config {
    /// Whether the configuration has pinned cells.
    pub fn has_disorder(&self) -> bool {
        self.disorder.placement != PinPlacement::None
    }

    /// Area of the box's x–y extent that densities refer to (0 when an axis is open).
    pub fn disorder_area(&self) -> f64 {
        let ext = |a: &crate::config::AxisSection| {
            if a.boundary == Boundary::Open {
                0.0
            } else {
                a.hi - a.lo
            }
        };
        ext(&self.domain.x) * ext(&self.domain.y)
    }

    /// Whether the number of pins comes from the densities (rather than `disorder.count`).
    fn pins_from_density(&self) -> bool {
        let d = &self.disorder;
        d.density > 0.0 || (d.placement == PinPlacement::Gradient && d.density_end > 0.0)
    }

    /// Number of pins the `[disorder]` section asks for (saturating: a density over a huge box
    /// may ask for more than memory holds, which validation refuses).
    pub fn pin_count(&self) -> usize {
        let d = &self.disorder;
        if !self.has_disorder() {
            return 0;
        }
        if self.pins_from_density() {
            let mean = if d.placement == PinPlacement::Gradient {
                0.5 * (d.density + d.density_end)
            } else {
                d.density
            };
            (mean * self.disorder_area()).round() as usize
        } else {
            d.count
        }
    }

    /// The region in which pin centres may lie: inside the walls by `wall_margin`, the whole
    /// period on periodic axes, and the mid-plane of the z walls when `flat`.
    pub fn pin_region(&self) -> Region {
        let m = self.disorder.wall_margin;
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        let mut periodic = [false; 3];
        for (k, a) in [&self.domain.x, &self.domain.y, &self.domain.z]
            .into_iter()
            .enumerate()
        {
            match a.boundary {
                Boundary::Periodic => {
                    lo[k] = a.lo;
                    hi[k] = a.hi;
                    periodic[k] = true;
                }
                _ if k == 2 && self.disorder.flat => {
                    let mid = if a.boundary == Boundary::Wall {
                        0.5 * (a.lo + a.hi)
                    } else {
                        self.layout.origin[2]
                    };
                    lo[k] = mid;
                    hi[k] = mid;
                }
                _ => {
                    lo[k] = a.lo + m;
                    hi[k] = a.hi - m;
                }
            }
        }
        Region::new(lo, hi, periodic)
    }

    /// The placement rule of the `[disorder]` section (`None` for "none").
    pub fn pin_placement(&self) -> Option<Box<dyn Placement>> {
        let d = &self.disorder;
        let count = self.pin_count();
        match d.placement {
            PinPlacement::Uniform => Some(Box::new(UniformHardCore {
                count,
                min_distance: d.min_distance,
            })),
            PinPlacement::Gradient => Some(Box::new(Gradient {
                count,
                min_distance: d.min_distance,
                axis: d.axis.index(),
                start_weight: d.density,
                end_weight: d.density_end,
            })),
            PinPlacement::None => None,
        }
    }

    /// Seed of the placement stream: `run.seed + disorder.seed_offset`.
    pub fn pin_seed(&self) -> u64 {
        self.run.seed.wrapping_add(self.disorder.seed_offset)
    }

    /// Places the pins (away from the initial cells) and indexes them; `None` without disorder.
    pub fn place_pins(
        &self,
        mesh: &cellsim_mesh::CellMesh,
        source_name: &str,
    ) -> Result<Option<Arc<PinSet>>, ConfigError> {
        let Some(rule) = self.pin_placement() else {
            return Ok(None);
        };
        let centres = rule
            .place(&self.pin_region(), &self.initial_centres(), self.pin_seed())
            .map_err(|e| ConfigError::Invalid {
                source_name: source_name.to_string(),
                key: "disorder".into(),
                value: format!("{} pins", self.pin_count()),
                expected: e.to_string(),
            })?;
        Ok(Some(Arc::new(PinSet::new(
            mesh,
            centres,
            self.domain(),
            self.contact.attraction_range,
        ))))
    }

    pub(crate) fn validate_disorder(&self, source_name: &str) -> Result<(), ConfigError> {
        let bad = |key: &str, value: String, expected: String| {
            crate::config::invalid(source_name, key, value, expected)
        };
        let d = &self.disorder;
        for (k, v) in [
            ("disorder.density", d.density),
            ("disorder.density_end", d.density_end),
            ("disorder.min_distance", d.min_distance),
            ("disorder.wall_margin", d.wall_margin),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(
                    k,
                    v.to_string(),
                    "must be a finite number of at least 0".into(),
                );
            }
        }
        if !self.has_disorder() {
            return Ok(());
        }
        if d.placement == PinPlacement::Gradient && d.density + d.density_end <= 0.0 {
            return bad(
                "disorder.density_end",
                d.density_end.to_string(),
                "a gradient is given by its densities: density (lower end) and density_end (upper end), not both 0".into(),
            );
        }
        for (name, a) in [("domain.x", &self.domain.x), ("domain.y", &self.domain.y)] {
            if a.boundary == Boundary::Open {
                return bad(
                    &format!("{name}.boundary"),
                    "\"open\"".into(),
                    "pins need a bounded substrate: \"wall\" or \"periodic\" on x and y".into(),
                );
            }
        }
        if self.domain.z.boundary == Boundary::Open && !d.flat {
            return bad(
                "disorder.flat",
                "false".into(),
                "pins at random z need walls or a period on z; set flat = true".into(),
            );
        }
        let count = self.pin_count();
        if count == 0 {
            return bad(
                "disorder.density",
                d.density.to_string(),
                "a placement other than \"none\" needs density > 0 (or count > 0)".into(),
            );
        }
        // The key the count comes from: the densities, or `count` when they are 0.
        let (key, value) = if self.pins_from_density() {
            let key = if d.density > 0.0 {
                "disorder.density"
            } else {
                "disorder.density_end"
            };
            let v = if d.density > 0.0 {
                d.density
            } else {
                d.density_end
            };
            (key, format!("{v} ({count} pins)"))
        } else {
            ("disorder.count", count.to_string())
        };
        if count > MAX_PINS {
            return bad(
                key,
                value,
                format!(
                    "at most {MAX_PINS} pins (about {:.1} GB while they are placed); the box's \
                     x-y extent is {} x {}",
                    (MAX_PINS as u64 * BYTES_PER_PIN) as f64 / 1e9,
                    self.domain.x.hi - self.domain.x.lo,
                    self.domain.y.hi - self.domain.y.lo
                ),
            );
        }
        let r = self.pin_region();
        let mut area = 1.0;
        for k in 0..2 {
            let e = r.hi[k] - r.lo[k];
            if e <= 0.0 {
                return bad(
                    "disorder.wall_margin",
                    d.wall_margin.to_string(),
                    format!(
                        "leaves no room for pins along {}; the box must be wider than 2 x wall_margin",
                        ["x", "y"][k]
                    ),
                );
            }
            area *= e;
        }
        let fraction = count as f64 * std::f64::consts::PI * (0.5 * d.min_distance).powi(2) / area;
        if fraction > MAX_AREA_FRACTION {
            return bad(
                key,
                value,
                format!(
                    "hard-core disks of diameter {} would cover {fraction:.2} of the {area:.0} available area; at most {MAX_AREA_FRACTION} can be placed at random",
                    d.min_distance
                ),
            );
        }
        Ok(())
    }
}
