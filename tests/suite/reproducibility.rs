//! Same seed, same output; another seed, another initial perturbation.

use protocell::study::run::{run, RunOptions};

use crate::common::{fig3, founder};

#[test]
fn initial_noise_is_a_function_of_seed_and_cell() {
    let s = fig3();
    assert_eq!(founder(&s, 1).fields(), founder(&s, 1).fields());
    assert_ne!(founder(&s, 1).fields(), founder(&s, 2).fields());
    let physics = std::sync::Arc::new(protocell::cell::pipeline::Physics::from_scenario(&s));
    let other_cell = protocell::Protocell::founder(&physics, 1, 5);
    assert_ne!(founder(&s, 1).fields(), other_cell.fields());
}

fn timeseries(dir: &std::path::Path) -> polars::prelude::DataFrame {
    use polars::prelude::*;
    ParquetReader::new(std::fs::File::open(dir.join("timeseries.parquet")).unwrap())
        .finish()
        .unwrap()
}

#[test]
fn same_seed_same_timeseries_other_seed_differs() {
    let mut s = fig3();
    s.meta.t_end_s = 100.0;
    let tmp = tempfile::tempdir().unwrap();
    let go = |name: &str, seed| {
        let out = tmp.path().join(name);
        run(&s, &RunOptions { out_dir: Some(out.clone()), seed: Some(seed), ..Default::default() })
            .unwrap();
        timeseries(&out)
    };
    let (a, b, c) = (go("a", 3), go("b", 3), go("c", 4));
    assert!(a.equals(&b), "same seed, same table");
    assert!(!a.equals(&c), "another seed, another table");
}
