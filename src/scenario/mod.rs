//! Scenario files: TOML parsed once into typed, validated parameters.
//!
//! Unknown keys are errors; every key has a documented default ([`sections`]); values are checked
//! against their ranges and against each other (the explicit stability limit of the time step, the
//! initial radius against the lattice spacing). Every error names the file, the key and the value.

pub mod param;
pub mod reference;
pub mod sections;
pub mod table_one;

use serde::Deserialize;

use crate::dispersion::steady_state;
use crate::error::{Invalid, ScenarioError};
use crate::physics::diffusion::explicit_dt_limit;
use crate::physics::osmosis::OsmoticSampling;
use crate::physics::species::PerSpecies;
use param::{Entry, Param, RawSpecies, Rule};
pub use sections::*;

/// The embedded default scenario, identical to `scenarios/default.toml`.
pub const DEFAULT_TOML: &str = include_str!("../../scenarios/default.toml");
/// The name under which the embedded default is reported.
pub const DEFAULT_FILE: &str = "<embedded scenarios/default.toml>";

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    #[serde(default)]
    scenario: RawScenarioMeta,
    #[serde(default)]
    lattice: RawLattice,
    #[serde(default)]
    chemistry: RawChemistry,
    #[serde(default)]
    membrane: RawMembrane,
    #[serde(default)]
    bath: RawSpecies,
    #[serde(default)]
    initial: RawSpecies,
    #[serde(default)]
    division: RawDivision,
    #[serde(default)]
    noise: RawNoise,
    #[serde(default)]
    heredity: RawHeredity,
    #[serde(default)]
    population: RawPopulation,
    #[serde(default)]
    output: RawOutput,
}

/// Where a scenario came from: its file name and exact text (hashed into the manifest).
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    pub file: String,
    pub text: String,
}

/// A complete, validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub meta: ScenarioMeta,
    pub lattice: LatticeParams,
    pub chemistry: ChemistryParams,
    pub membrane: MembraneParams,
    /// `[bath]`: fixed concentrations of the well-mixed exterior, M.
    pub bath: PerSpecies<f64>,
    /// `[initial]`: interior concentrations at t = 0 before noise, M. Default: the homogeneous
    /// steady state of the chemistry (g0 = 0).
    pub initial: PerSpecies<f64>,
    pub division: DivisionParams,
    pub noise: NoiseParams,
    pub heredity: HeredityParams,
    pub population: PopulationParams,
    pub output: OutputParams,
    pub source: Source,
}

impl Scenario {
    /// The embedded default scenario.
    pub fn embedded_default() -> Scenario {
        Scenario::from_toml(DEFAULT_TOML, DEFAULT_FILE)
            .expect("the embedded default scenario is valid")
    }

    /// Reads and validates a scenario file.
    pub fn from_file(path: &std::path::Path) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|source| ScenarioError::Read { file: file.clone(), source })?;
        Scenario::from_toml(&text, &file)
    }

    /// Parses and validates scenario text; `file` names it in error messages.
    pub fn from_toml(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        let raw = parse(text, file)?;
        Scenario::resolve(raw, Source { file: file.to_owned(), text: text.to_owned() })
            .map_err(|e| e.in_file(file))
    }

    fn resolve(raw: RawScenario, source: Source) -> Result<Scenario, Invalid> {
        let chemistry = ChemistryParams::resolve(raw.chemistry)?;
        let homogeneous = steady_state(&chemistry.kinetics())
            .map_or(PerSpecies::default(), |s| PerSpecies { g0: 0.0, ..s });
        let s = Scenario {
            meta: ScenarioMeta::resolve(raw.scenario)?,
            lattice: LatticeParams::resolve(raw.lattice)?,
            membrane: MembraneParams::resolve(raw.membrane)?,
            bath: Param::resolve(Some(raw.bath), PerSpecies::default(), "bath", Rule::NonNegative)?,
            initial: Param::resolve(Some(raw.initial), homogeneous, "initial", Rule::NonNegative)?,
            division: DivisionParams::resolve(raw.division)?,
            noise: NoiseParams::resolve(raw.noise)?,
            heredity: HeredityParams::resolve(raw.heredity)?,
            population: PopulationParams::resolve(raw.population)?,
            output: OutputParams::resolve(raw.output)?,
            chemistry,
            source,
        };
        s.check_consistency()?;
        Ok(s)
    }

    /// The explicit stability limit of the chemistry step, s.
    pub fn dt_limit_s(&self) -> f64 {
        explicit_dt_limit(
            self.lattice.dx_um,
            &self.chemistry.d_um2_s,
            &self.membrane.permeability_um_s,
        )
    }

    fn check_consistency(&self) -> Result<(), Invalid> {
        let dt = self.lattice.dt_s;
        let dx = self.lattice.dx_um;
        let limit = self.dt_limit_s();
        if dt >= limit {
            let why =
                format!("exceeds the explicit stability limit dx²/(4 max(D, h·dx)) = {limit:.6} s");
            return Err(Invalid::new("lattice.dt_s", dt, why));
        }
        let r = self.membrane.initial_radius_um;
        if r < 2.0 * dx {
            return Err(Invalid::new(
                "membrane.initial_radius_um",
                r,
                format!("must be at least 2 dx = {} µm", 2.0 * dx),
            ));
        }
        if self.lattice.margin_um < dx {
            return Err(Invalid::new(
                "lattice.margin_um",
                self.lattice.margin_um,
                format!("must be at least dx = {dx} µm"),
            ));
        }
        let smoothing = self.membrane.pressure_smoothing_um;
        if self.membrane.osmotic_sampling == OsmoticSampling::Band && smoothing <= 0.0 {
            return Err(Invalid::new(
                "membrane.pressure_smoothing_um",
                smoothing,
                "must be positive for the band reading (membrane.osmotic_sampling = \"band\")",
            ));
        }
        let sites = ((2.0 * (r + self.lattice.margin_um)) / dx).powi(2);
        let max = f64::from(self.lattice.max_sites);
        if sites > max {
            return Err(Invalid::new(
                "membrane.initial_radius_um",
                r,
                format!("needs a lattice of {sites:.1e} sites (lattice.max_sites = {max:.1e})"),
            ));
        }
        for (key, v) in [
            ("scenario.t_end_s", self.meta.t_end_s),
            ("output.sample_interval_s", self.output.sample_interval_s),
            ("output.snapshot_interval_s", self.output.snapshot_interval_s),
        ] {
            if v < dt {
                return Err(Invalid::new(
                    key,
                    v,
                    format!("must be at least the time step dt = {dt} s"),
                ));
            }
        }
        Ok(())
    }

    /// Every resolved key with its unit and documentation, in file order.
    pub fn entries(&self) -> Vec<Entry> {
        let species = |key: &'static str, v: &PerSpecies<f64>, doc: &'static str| Entry {
            key,
            value: v.show(),
            unit: "M",
            domain: <PerSpecies<f64> as Param>::domain(Rule::NonNegative),
            doc,
        };
        let mut out = self.meta.entries();
        out.extend(self.lattice.entries());
        out.extend(self.chemistry.entries());
        out.extend(self.membrane.entries());
        out.push(species("bath", &self.bath, "Concentrations of the well-mixed exterior."));
        out.push(species("initial", &self.initial, "Interior concentrations at t = 0, before noise; by default the homogeneous steady state of the scenario's chemistry (g0 = 0)."));
        out.extend(self.division.entries());
        out.extend(self.noise.entries());
        out.extend(self.heredity.entries());
        out.extend(self.population.entries());
        out.extend(self.output.entries());
        out
    }
}

/// Parses the TOML text, naming the offending key path and line on failure.
fn parse(text: &str, file: &str) -> Result<RawScenario, ScenarioError> {
    let line_of = |span: Option<std::ops::Range<usize>>| {
        span.map_or(0, |s| text[..s.start.min(text.len())].lines().count().max(1))
    };
    let de = toml::Deserializer::parse(text).map_err(|e| ScenarioError::Syntax {
        file: file.to_owned(),
        line: line_of(e.span()),
        message: e.message().trim().to_owned(),
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let line = locate_key(text, &path).unwrap_or_else(|| line_of(inner.span()));
        let source_line = text.lines().nth(line.saturating_sub(1)).unwrap_or("").trim();
        ScenarioError::Syntax {
            file: file.to_owned(),
            line,
            message: format!("key `{path}` (`{source_line}`): {}", inner.message().trim()),
        }
    })
}

/// The line (1-based) that defines the last segment of the dotted `path`, searched from the header
/// of its table on.
fn locate_key(text: &str, path: &str) -> Option<usize> {
    let mut segments = path.split('.');
    let table = segments.next()?;
    let key = segments.next_back().unwrap_or(table);
    let from = if key == table {
        0
    } else {
        text.lines().position(|l| l.trim() == format!("[{table}]")).unwrap_or(0)
    };
    let defines = |l: &str| {
        let l = l.trim_start().trim_start_matches('[').trim_start();
        let rest = l.strip_prefix(key)?;
        rest.trim_start().starts_with(['=', ']', '.']).then_some(())
    };
    let inline = |l: &str| l.contains(&format!("{{ {key} =")) || l.contains(&format!(", {key} ="));
    text.lines().skip(from).position(|l| defines(l).is_some() || inline(l)).map(|k| from + k + 1)
}
