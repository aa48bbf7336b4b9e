//! What each command prints: the library's typed reports as text (or JSON), and nothing else.

use std::path::Path;

use protocell::cell::stages::StageTime;
use protocell::dispersion::Dispersion;
use protocell::scenario::table_one::{significant, TABLE_ONE};
use protocell::study::bench::{BenchReport, OutputBench, RunCost};
use protocell::study::reproduce::{Report, Verdict};
use protocell::study::request::{BenchOutcome, Checked, StatsReport, SweepReport};
use protocell::study::run::RunSummary;
use protocell::{Error, Scenario};
use serde_json::json;

/// `protocell check`.
pub fn check(checked: &Checked) {
    match checked {
        Checked::Scenario(s) => scenario_check(s),
        Checked::Sweep(sw) => {
            match sw.min_ended_cycles {
                None => println!(
                    "sweep {}: {} points × {} replicates, every point valid",
                    sw.name,
                    sw.points(),
                    sw.replicates
                ),
                Some(n) => println!(
                    "sweep {}: {} points × {} to {} replicates (more while a point has fewer than {n} ended cycles), every point valid",
                    sw.name,
                    sw.points(),
                    sw.replicates,
                    sw.max_replicates
                ),
            }
            for a in &sw.axes {
                println!("  {} = [{}]", a.key, a.values.join(", "));
            }
        }
    }
}

/// `protocell sweep`.
pub fn sweep(r: &SweepReport) {
    let (sw, s) = (&r.sweep, &r.summary);
    match sw.min_ended_cycles {
        None => println!(
            "{}: {} points × {} replicates = {} tasks; this share {}: {} run, {} resumed, {} already complete; output in {}",
            sw.name, sw.points(), sw.replicates, s.total, s.mine, s.ran, s.resumed, s.skipped, r.out.display()
        ),
        Some(n) => {
            println!(
                "{}: {} points × {} to {} replicates, until {n} ended cycles per point; this share: {} run, {} resumed, {} already complete, {} not needed; output in {}",
                sw.name, sw.points(), sw.replicates, sw.max_replicates, s.ran, s.resumed, s.skipped, s.not_needed, r.out.display()
            );
            for (point, ended) in &s.short {
                let at: Vec<String> = point.iter().map(|(k, v)| format!("{k}={v}")).collect();
                println!("  {}: {ended} ended cycles in {} replicates, short of {n}", at.join(", "), sw.max_replicates);
            }
        }
    }
}

/// `protocell stats`.
pub fn stats(report: &StatsReport, json: bool) -> anyhow::Result<()> {
    match report {
        StatsReport::Run(st) if json => println!("{}", serde_json::to_string_pretty(st)?),
        StatsReport::Run(st) => print!("{}", st.text()),
        StatsReport::Sweep { points: Some(points), .. } if json => {
            // One report per point, its `point` the axis values (numbers where they are), as
            // protocell_analysis.stats gives them.
            let mut reports = Vec::new();
            for (point, stats) in points {
                let axis = |v: &String| match v.parse::<f64>() {
                    Ok(x) if x.is_finite() => json!(x),
                    _ => json!(v),
                };
                let point: serde_json::Map<_, _> =
                    point.iter().map(|(k, v)| (k.clone(), axis(v))).collect();
                let mut report = serde_json::to_value(stats)?;
                report["point"] = serde_json::Value::Object(point);
                reports.push(report);
            }
            println!("{}", serde_json::to_string_pretty(&reports)?);
        }
        StatsReport::Sweep { reliability, written_to, .. } => println!(
            "{reliability}\nwritten to {}: reliability.parquet, survival.parquet, measures.parquet (every figure per point)",
            written_to.display()
        ),
    }
    Ok(())
}

/// `protocell bench`.
pub fn bench(outcome: &BenchOutcome, json: bool) -> anyhow::Result<()> {
    match outcome {
        BenchOutcome::Reference(path) => println!("reference case written to {}", path.display()),
        BenchOutcome::Outputs(r) if json => println!("{}", serde_json::to_string(r)?),
        BenchOutcome::Outputs(r) => outputs(r),
        BenchOutcome::Cycle(c) if json => println!("{}", serde_json::to_string(c)?),
        BenchOutcome::Cycle(c) => cycle(c.wall_s, c.model_s, &c.stages),
        BenchOutcome::Cost(c) if json => println!("{}", serde_json::to_string(c)?),
        BenchOutcome::Cost(c) => cost(c),
        BenchOutcome::All(r) if json => println!("{}", serde_json::to_string(r)?),
        BenchOutcome::All(r) => throughput(r),
    }
    Ok(())
}

fn outputs(r: &OutputBench) {
    let mb =
        |b: Option<u64>| b.map_or("unknown".to_owned(), |b| format!("{:.0} MB", b as f64 / 1e6));
    println!(
        "{} cells recorded: outputs written in {:.1} s ({:.0} MB from a {:.0} MB journal); resident memory {} before, {} at the peak",
        r.recorded,
        r.write_s,
        r.output_bytes as f64 / 1e6,
        r.journal_bytes as f64 / 1e6,
        mb(r.rss_before_bytes),
        mb(r.rss_peak_bytes)
    );
}

fn throughput(r: &BenchReport) {
    println!(
        "rd_site_updates_per_s      {:.3e}  (rigid, 64x64 interior sites, one core)",
        r.rd_site_updates_per_s
    );
    println!(
        "rd_128_site_updates_per_s  {:.3e}  (rigid, 128x128 interior sites, one core)",
        r.rd_128_site_updates_per_s
    );
    println!(
        "step_site_updates_per_s    {:.3e}  (first founder, moving membrane, one core)",
        r.step_site_updates_per_s
    );
    println!(
        "rd_cell_site_updates_per_s {:.3e}  (the kernel alone on the same lattices: the step is {:.2} of it)",
        r.rd_cell_site_updates_per_s,
        r.step_site_updates_per_s / r.rd_cell_site_updates_per_s
    );
    cycle(r.cycle_wall_s, r.cycle_model_s, &r.cycle_stages);
    let (one, two) = (r.population_cycles_per_min_1_thread, r.population_cycles_per_min_2_threads);
    println!(
        "population_cycles_per_min  {one:.0} (1 thread), {two:.0} (2 threads): {:.2}x",
        two / one
    );
    cost(&r.run_cost);
}

fn cost(c: &RunCost) {
    let duration =
        |s: f64| humantime::format_duration(std::time::Duration::from_secs(s.round() as u64));
    println!(
        "pilot                      {} of {} founders on 1 thread: {} ended cycles ({} divisions, {} failures) in {:.1} s",
        c.pilot_founders, c.founders, c.ended_cycles, c.divisions, c.failures, c.pilot_cpu_s
    );
    println!("ended_cycles_per_cpu_min   {:.0}", c.ended_cycles_per_cpu_min);
    println!(
        "failed_work_share          {:.3}  (of the lattice work, spent on cells that never divided)",
        c.failed_work_share
    );
    println!(
        "run estimate               {} CPU, at least {} on {} threads",
        duration(c.run_cpu_s),
        duration(c.run_wall_s),
        c.threads
    );
}

fn cycle(wall_s: f64, model_s: f64, stages: &[StageTime]) {
    println!("cycle_wall_s               {wall_s:.3}  (first founder's first cycle, {model_s:.1} s of model time)");
    for st in stages {
        let share = 100.0 * st.seconds / wall_s;
        println!("  stage {:<20} {:.3} s  {share:4.1}%  ({} runs)", st.stage, st.seconds, st.calls);
    }
}

fn scenario_check(s: &Scenario) {
    println!("# {}: valid", s.source.file);
    for e in s.entries() {
        println!("{:<42} = {:<48} [{}]  {}", e.key, e.value, e.unit, e.doc);
    }
    let limit = s.dt_limit_s();
    println!(
        "\ntime step: dt = {} s; explicit stability limit {:.6} s (dx²/(4 max(D, h·dx))); margin {:.2}× ({:.0}% of the limit)",
        s.lattice.dt_s,
        limit,
        limit / s.lattice.dt_s,
        100.0 * s.lattice.dt_s / limit
    );
    println!("\nTable I of the paper, converted (docs/model.md §1), against this scenario:");
    for r in TABLE_ONE {
        let verdict = if r.agrees(s) {
            "Table I".to_owned()
        } else {
            format!("departs: {}× Table I", significant(r.ratio(s)))
        };
        let paper = format!("{} {}", significant(r.paper), r.paper_unit);
        let ours = format!("{} {}", significant(r.converted()), r.unit);
        let value = significant((r.value)(s));
        println!(
            "  {:<5} {paper:<20} = {ours:<22} {:<40} = {value:<10} {verdict}",
            r.symbol, r.key
        );
    }
}

pub fn dispersion(d: &Dispersion) {
    let ss = d.steady_state;
    println!(
        "homogeneous steady state (M): R1 = {:.4}, R2 = {:.4}, g1 = {:.4}, g2 = {:.4}, g0 = {:.4}",
        ss.r1, ss.r2, ss.g1, ss.g2, ss.g0
    );
    println!("growth rate of the homogeneous mode: {:.4} s⁻¹", d.homogeneous_rate_per_s);
    match d.band_um {
        Some([a, b]) => println!("unstable band: wavelengths {a:.2} to {b:.2} µm"),
        None => println!("unstable band: none (no Turing instability)"),
    }
    println!(
        "fastest-growing wavelength {:.2} µm at {:.4} s⁻¹",
        d.fastest_wavelength_um, d.fastest_rate_per_s
    );
    println!("zero-flux disc of radius {} µm, modes J_n(q r) cos(nθ):", d.disc_radius_um);
    let mut modes = d.disc_modes.clone();
    modes.sort_by(|a, b| b.rate_per_s.total_cmp(&a.rate_per_s));
    for m in modes.iter().take(6) {
        println!(
            "  n = {}, m = {}: q = {:.4} µm⁻¹, wavelength {:.2} µm, rate {:+.4} s⁻¹",
            m.n,
            m.m,
            m.q_per_um,
            std::f64::consts::TAU / m.q_per_um,
            m.rate_per_s
        );
    }
    println!("fastest disc mode: n = {}, m = {}", d.disc_fastest.n, d.disc_fastest.m);
}

pub fn run_summary(name: &str, s: &RunSummary) -> Result<(), Error> {
    let mut fates: std::collections::BTreeMap<&str, usize> = Default::default();
    let cells = s.archive.entries();
    for c in cells {
        *fates.entry(c.fate.name()).or_default() += 1;
    }
    let generations = cells.iter().map(|c| c.generation).max().unwrap_or(0);
    let divisions = cells.iter().filter(|c| c.divided()).count();
    let fates: Vec<String> = fates.iter().map(|(f, n)| format!("{n} {f}")).collect();
    // The model time the run reached: the scenario's end, or the last end of a simulated life
    // when no followed cell was left before it.
    let mut last = 0.0f64;
    for (k, c) in cells.iter().enumerate() {
        if c.fate.is_simulated() {
            last = last.max(s.archive.record(k)?.end.time_s);
        }
    }
    let reached = if last < s.t_end_s - 1.0 {
        format!("t = {last:.0} s (no followed cell left; the scenario ends at {:.0} s)", s.t_end_s)
    } else {
        format!("t = {:.0} s", s.t_end_s)
    };
    println!(
        "{name}: {reached} in {:.2} s wall; {} cells over {} generations, {} divisions ({}); output in {}",
        s.wall_s,
        cells.len(),
        generations + 1,
        divisions,
        fates.join(", "),
        s.out_dir.display()
    );
    let mut first = s.divisions()?;
    first.sort_by(|a, b| a.time_s.total_cmp(&b.time_s).then(a.parent_id.cmp(&b.parent_id)));
    for d in first.iter().take(20) {
        println!(
            "  t = {:7.1} s: cell {} -> {} ({}) + {} ({}), area fraction {:.3}, neck {:.2} µm, mass balance {:.1e}",
            d.time_s,
            d.parent_id,
            d.daughter_a_id,
            d.dominant_a,
            d.daughter_b_id,
            d.dominant_b,
            d.area_fraction_a,
            d.neck_width_um,
            d.mass_balance_rel_error
        );
    }
    if divisions > 20 {
        println!("  ... {} more in divisions.parquet", divisions - 20);
    }
    Ok(())
}

pub fn reproduction(dir: &Path, report: &Report) {
    let version = env!("CARGO_PKG_VERSION");
    if report.recorded_version != version {
        println!(
            "note: {} was written by version {}, re-run with {version}",
            dir.display(),
            report.recorded_version
        );
    }
    for (name, verdict) in &report.files {
        match verdict {
            Verdict::Identical => println!("{name}: identical"),
            Verdict::Differs(how) => println!("{name}: DIFFERS: {how} (recorded against re-run)"),
            Verdict::OnlyRecorded => println!("{name}: MISSING from the re-run"),
            Verdict::OnlyRerun => println!("{name}: MISSING from {}", dir.display()),
        }
    }
    let same = report.files.iter().filter(|(_, v)| *v == Verdict::Identical).count();
    println!("{same} of {} files identical", report.files.len());
}
