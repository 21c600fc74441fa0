//! Fixture paths and readers shared by the test modules.

pub use daylight_testkit::{fixture, Fixtures::Bsdf};

/// Every shipped XML file name (without .xml).
pub fn all_xml() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(Bsdf.dir())
        .unwrap()
        .filter_map(|e| {
            let n = e.unwrap().file_name().into_string().unwrap();
            n.strip_suffix(".xml").map(str::to_string)
        })
        .collect();
    v.sort();
    v
}

/// Rows of whitespace-separated numbers, skipping # comments.
/// (Large tables are kept as NAME.gz: `read_text` reads either.)
pub fn read_table(name: &str) -> Vec<Vec<f64>> {
    daylight_testkit::read_text(fixture(Bsdf, name))
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
        .collect()
}

/// Deterministic hashed random numbers in [0, 1) (splitmix64).
pub fn hash01(seed: u64, k: u64) -> f64 {
    let mut z = seed.wrapping_add(k.wrapping_mul(0x9E3779B97F4A7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}
