//! Table I of the paper, in its own units (cm, Pa, M, s), each row converted to ours (docs/model.md
//! §1) and compared with a scenario, so that `protocell check` shows where a scenario departs from
//! it.

use super::Scenario;

/// One parameter of Table I.
#[derive(Debug, Clone, Copy)]
pub struct TableOneRow {
    /// The paper's symbol.
    pub symbol: &'static str,
    /// The value as Table I gives it.
    pub paper: f64,
    /// Table I's unit.
    pub paper_unit: &'static str,
    /// Factor from Table I's unit to ours.
    pub to_ours: f64,
    /// Our unit.
    pub unit: &'static str,
    /// The scenario key that holds it.
    pub key: &'static str,
    /// The scenario's value, in our unit.
    pub value: fn(&Scenario) -> f64,
}

impl TableOneRow {
    /// Table I's value in our unit.
    pub fn converted(&self) -> f64 {
        self.paper * self.to_ours
    }

    /// The scenario's value over Table I's (1 where they agree).
    pub fn ratio(&self, s: &Scenario) -> f64 {
        (self.value)(s) / self.converted()
    }

    /// Whether the scenario holds Table I's value (to the four significant digits the table gives).
    pub fn agrees(&self, s: &Scenario) -> bool {
        (self.ratio(s) - 1.0).abs() < 1e-4
    }
}

/// `x` to four significant digits, trailing zeros dropped: plain between 1e-3 and 1e5, else as
/// mantissa and exponent (1.98e4, 1.34e-7).
pub fn significant(x: f64) -> String {
    let trim = |t: String| {
        if t.contains('.') {
            t.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            t
        }
    };
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if (-3..5).contains(&e) {
        trim(format!("{:.*}", (3 - e).max(0) as usize, x))
    } else {
        let text = format!("{x:.3e}");
        let (m, exp) = text.split_once('e').unwrap_or((&text, "0"));
        format!("{}e{exp}", trim(m.to_owned()))
    }
}

/// cm²/s → µm²/s.
const CM2: f64 = 1e8;
/// cm → µm (also cm/s → µm/s and cm Pa⁻¹ s⁻¹ → µm Pa⁻¹ s⁻¹).
const CM: f64 = 1e4;
/// cm³ → µm³.
const CM3: f64 = 1e12;

macro_rules! row {
    ($symbol:expr, $paper:expr, $paper_unit:expr, $to:expr, $unit:expr, $key:expr, |$s:ident| $value:expr) => {
        TableOneRow {
            symbol: $symbol,
            paper: $paper,
            paper_unit: $paper_unit,
            to_ours: $to,
            unit: $unit,
            key: $key,
            value: |$s: &Scenario| $value,
        }
    };
}

/// Every Table I parameter that a scenario key holds.
pub const TABLE_ONE: &[TableOneRow] = &[
    row!("k1", 1.9, "M⁻¹ s⁻¹", 1.0, "M⁻¹ s⁻¹", "chemistry.k1", |s| s.chemistry.k1),
    row!("k2", 1.9, "M⁻¹ s⁻¹", 1.0, "M⁻¹ s⁻¹", "chemistry.k2", |s| s.chemistry.k2),
    row!("k3", 0.5, "M⁻¹ s⁻¹", 1.0, "M⁻¹ s⁻¹", "chemistry.k3", |s| s.chemistry.k3),
    row!("ρ1", 0.1, "s⁻¹", 1.0, "s⁻¹", "chemistry.rho1", |s| s.chemistry.rho1),
    row!("ρ2", 0.1, "s⁻¹", 1.0, "s⁻¹", "chemistry.rho2", |s| s.chemistry.rho2),
    row!("ρ3", 0.1, "s⁻¹", 1.0, "s⁻¹", "chemistry.rho3", |s| s.chemistry.rho3),
    row!("R10", 0.2, "M s⁻¹", 1.0, "M s⁻¹", "chemistry.r1_supply", |s| s.chemistry.r1_supply),
    row!("R20", 0.2, "M s⁻¹", 1.0, "M s⁻¹", "chemistry.r2_supply", |s| s.chemistry.r2_supply),
    row!("D_R1", 6e-8, "cm² s⁻¹", CM2, "µm² s⁻¹", "chemistry.d_um2_s.r1", |s| s
        .chemistry
        .d_um2_s
        .r1),
    row!("D_R2", 6e-8, "cm² s⁻¹", CM2, "µm² s⁻¹", "chemistry.d_um2_s.r2", |s| s
        .chemistry
        .d_um2_s
        .r2),
    row!("D_g1", 1e-9, "cm² s⁻¹", CM2, "µm² s⁻¹", "chemistry.d_um2_s.g1", |s| s
        .chemistry
        .d_um2_s
        .g1),
    row!("D_g2", 1e-9, "cm² s⁻¹", CM2, "µm² s⁻¹", "chemistry.d_um2_s.g2", |s| s
        .chemistry
        .d_um2_s
        .g2),
    row!("D_g0", 6e-8, "cm² s⁻¹", CM2, "µm² s⁻¹", "chemistry.d_um2_s.g0", |s| s
        .chemistry
        .d_um2_s
        .g0),
    row!("h_R1", 5e-6, "cm s⁻¹", CM, "µm s⁻¹", "membrane.permeability_um_s.r1", |s| s
        .membrane
        .permeability_um_s
        .r1),
    row!("h_R2", 5e-6, "cm s⁻¹", CM, "µm s⁻¹", "membrane.permeability_um_s.r2", |s| s
        .membrane
        .permeability_um_s
        .r2),
    row!("h_g1", 2e-9, "cm s⁻¹", CM, "µm s⁻¹", "membrane.permeability_um_s.g1", |s| s
        .membrane
        .permeability_um_s
        .g1),
    row!("h_g2", 2e-9, "cm s⁻¹", CM, "µm s⁻¹", "membrane.permeability_um_s.g2", |s| s
        .membrane
        .permeability_um_s
        .g2),
    row!("h_g0", 1e-4, "cm s⁻¹", CM, "µm s⁻¹", "membrane.permeability_um_s.g0", |s| s
        .membrane
        .permeability_um_s
        .g0),
    row!(
        "Lp",
        4.1e-13,
        "cm Pa⁻¹ s⁻¹",
        CM,
        "µm Pa⁻¹ s⁻¹",
        "membrane.hydraulic_conductivity_um_pa_s",
        |s| s.membrane.hydraulic_conductivity_um_pa_s
    ),
    row!("b", 1.57e-13, "cm Pa⁻¹", CM, "µm Pa⁻¹", "membrane.b_um_pa", |s| s
        .membrane
        .b_um_pa),
    row!("γ0", 1.98, "Pa cm", CM, "Pa µm", "membrane.surface_tension_pa_um", |s| s
        .membrane
        .surface_tension_pa_um),
    row!("κ", 1.34e-19, "Pa cm³", CM3, "Pa µm³", "membrane.bending_pa_um3", |s| s
        .membrane
        .bending_pa_um3),
    row!("r0", 6e-4, "cm", CM, "µm", "membrane.spontaneous_radius_um", |s| s
        .membrane
        .spontaneous_radius_um),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_scenario_is_table_one() {
        let s = Scenario::embedded_default();
        let departures: Vec<String> = TABLE_ONE
            .iter()
            .filter(|r| !r.agrees(&s))
            .map(|r| {
                format!(
                    "{} = {} {} against Table I's {} {}",
                    r.key,
                    (r.value)(&s),
                    r.unit,
                    r.converted(),
                    r.unit
                )
            })
            .collect();
        assert!(departures.is_empty(), "{departures:?}");
    }

    #[test]
    fn values_print_to_four_significant_digits() {
        let cases = [
            (1.98e4, "19800"),
            (1.98e5, "1.98e5"),
            (1.34e-7, "1.34e-7"),
            (5.999999999999999, "6"),
            (0.05, "0.05"),
        ];
        for (x, text) in cases {
            assert_eq!(significant(x), text);
        }
        assert_eq!(significant(1.5700000000000002e-9), "1.57e-9");
        assert_eq!(significant(-4.1e-13), "-4.1e-13");
    }

    #[test]
    fn a_departure_is_seen_with_its_ratio() {
        let text = "[membrane]\nsurface_tension_pa_um = 10.0\n";
        let s = Scenario::from_toml(text, "t.toml").unwrap();
        let row = TABLE_ONE.iter().find(|r| r.symbol == "γ0").unwrap();
        assert!(!row.agrees(&s));
        assert!((row.ratio(&s) - 10.0 / 1.98e4).abs() < 1e-12);
    }
}
